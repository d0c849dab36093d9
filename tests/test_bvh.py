"""The mesh BVH: its structure, and hits that equal a brute-force loop over the faces."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import pyrt
from pyrt import bvh
from pyrt import reference as ref


def icosphere(subdivisions: int):
    """An icosphere built here (unit radius, outward faces), independent of trimesh."""
    t = (1 + 5 ** 0.5) / 2
    v = [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t],
         [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]]
    f = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
         [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
         [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]]
    v = [np.array(p, float) / np.linalg.norm(p) for p in v]
    for _ in range(subdivisions):
        cache, faces = {}, []

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in cache:
                m = v[a] + v[b]
                v.append(m / np.linalg.norm(m))
                cache[key] = len(v) - 1
            return cache[key]
        for a, b, c in f:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            faces += [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
        f = faces
    v = np.array(v)
    f = np.array(f)
    # outward: (b − a) × (c − a) along the centroid
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    flip = np.einsum("ij,ij->i", n, v[f].mean(axis=1)) < 0
    f[flip] = f[flip][:, ::-1]
    return v, f


def check_structure(tree, tri):
    """Every triangle in one leaf of at most LEAF_SIZE, boxes nested, the kernels' layout."""
    leaf = tree.node[:, 1] <= 0
    counts = -tree.node[leaf, 1]
    assert counts.sum() == len(tri) and counts.max() <= bvh.LEAF_SIZE and counts.min() >= 1
    assert sorted(tree.order) == list(range(len(tri)))
    # every leaf's box holds its triangles; every inner box holds its children's boxes
    reordered = tri[tree.order]
    for k in np.flatnonzero(leaf)[:500]:
        a, c = tree.node[k, 0], -tree.node[k, 1]
        pts = reordered[a:a + c].reshape(-1, 3)
        assert np.all(pts >= tree.box[k, :3]) and np.all(pts <= tree.box[k, 3:])
    inner = np.flatnonzero(~leaf)
    for side in (0, 1):
        ch = tree.node[inner, side]
        assert np.all(tree.box[ch, :3] >= tree.box[inner, :3])
        assert np.all(tree.box[ch, 3:] <= tree.box[inner, 3:])
    assert tree.depth <= bvh.MAX_DEPTH
    # a tree whose children come in adjacent pairs (one cache line in the kernels), laid out
    # depth first: an inner left child's pair follows its parent's pair
    np.testing.assert_array_equal(tree.node[inner, 1], tree.node[inner, 0] + 1)
    children = np.sort(np.concatenate([tree.node[inner, 0], tree.node[inner, 1]]))
    np.testing.assert_array_equal(children, np.arange(1, len(tree.node)))
    left = tree.node[inner, 0]
    inner_left = ~leaf[left]
    np.testing.assert_array_equal(tree.node[left[inner_left], 0], left[inner_left] + 2)


@pytest.mark.parametrize("method", bvh.METHODS)
def test_structure(method, rng):
    tri = rng.normal(size=(5000, 3, 3))
    tree = bvh.build(tri, method=method)
    check_structure(tree, tri)
    again = bvh.build(tri, method=method)
    np.testing.assert_array_equal(again.node, tree.node)  # deterministic
    np.testing.assert_array_equal(again.order, tree.order)


def sah_cost(tree) -> float:
    """The tree's surface area heuristic cost (a node visit SAH_NODE_COST, a face 1), relative
    to the root's area, summed independently of the builder."""
    e = tree.box[:, 3:] - tree.box[:, :3]
    area = e[:, 0] * e[:, 1] + e[:, 1] * e[:, 2] + e[:, 2] * e[:, 0]
    leaf = tree.node[:, 1] <= 0
    return float((bvh.SAH_NODE_COST * area[~leaf].sum()
                  + (area[leaf] * -tree.node[leaf, 1]).sum()) / area[0])


def test_sah_trees_cost_less_than_morton_trees():
    """The SAH build's splits lower the heuristic's cost well below the Morton curve's (on
    icospheres of 82k and 1.3M faces: 0.91 and 0.90 of it, and closest hits 3-4 % faster)."""
    v, f = icosphere(4)
    tri = v[f]
    sah, morton = bvh.build(tri, method="sah"), bvh.build(tri, method="morton")
    check_structure(sah, tri)
    assert sah_cost(sah) < 0.95 * sah_cost(morton)
    assert sah.depth < morton.depth


def test_large_sah_trees_leave_small_nodes_unsplit():
    """Above bvh.SMALL_SPLITS_MAX items, every node of up to LEAF_SIZE items is a leaf and
    every inner node holds more (the two far clusters below, repeated across a big soup, stay
    one leaf each); the same clusters in a small mesh are split."""
    small = np.array([[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0.1]], float)
    pair = np.concatenate([np.broadcast_to(small, (4, 3, 3)),
                           np.broadcast_to(small + [5, 0, 0], (4, 3, 3))])
    n = 8193
    assert 8 * n > bvh.SMALL_SPLITS_MAX
    places = np.random.default_rng(4).uniform(-1e4, 1e4, (n, 3))
    tri = (pair[None] + places[:, None, None, :]).reshape(-1, 3, 3)
    tree = bvh.build(tri)
    check_structure(tree, tri)
    inner = tree.node[:, 1] > 0
    size = np.zeros(len(tree.node), np.int64)  # items under each node, leaves up
    size[~inner] = -tree.node[~inner, 1]
    for _ in range(tree.depth):
        size[inner] = size[tree.node[inner, 0]] + size[tree.node[inner, 1]]
    assert size[inner].min() > bvh.LEAF_SIZE
    few = bvh.build(tri[:8 * 64])
    leaf = few.node[:, 1] <= 0
    assert np.median(-few.node[leaf, 1]) == 4  # the small mesh's pairs split in two


def test_sah_splits_a_small_node_only_where_it_pays():
    """A node of at most LEAF_SIZE faces becomes two leaves when its faces form two far
    clusters (split cost 4 + about 0, against 8 face tests), and stays one leaf when they
    overlap; the Morton build keeps both as one leaf."""
    small = np.array([[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0.1]], float)
    far = np.concatenate([np.broadcast_to(small, (4, 3, 3)),
                          np.broadcast_to(small + [100, 0, 0], (4, 3, 3))]) \
        + np.arange(8)[:, None, None] * 1e-3
    tree = bvh.build(far, method="sah")
    assert len(tree.node) == 3 and sorted(-tree.node[1:, 1]) == [4, 4]
    first = tree.order[tree.node[1, 0]:tree.node[1, 0] - tree.node[1, 1]]
    assert len(set(first // 4)) == 1  # one leaf per cluster
    near = np.broadcast_to(small, (8, 3, 3)) + np.arange(8)[:, None, None] * 1e-3
    assert len(bvh.build(near, method="sah").node) == 1
    assert len(bvh.build(far, method="morton").node) == 1


def test_sah_depth_is_bounded(monkeypatch):
    """Faces at x = 40^k: each binned SAH split can only peel off the farthest face (the
    others share the first of 32 bins), so the tree is as deep as there are faces. Below
    SAH_MAX_DEPTH levels the build splits at the middle instead, which bounds any tree's
    depth by SAH_MAX_DEPTH + log2(faces) whatever the mesh."""
    x = 40.0 ** np.arange(22)
    zero = np.zeros_like(x)
    tri = np.stack([np.stack([x, zero, zero], 1), np.stack([x * 1.001, zero, x * 1e-3], 1),
                    np.stack([x, x * 1e-3, zero], 1)], 1)
    tree = bvh.build(tri, method="sah")
    check_structure(tree, tri)
    assert tree.depth >= 18
    monkeypatch.setattr(bvh, "SAH_MAX_DEPTH", 4)
    bounded = bvh.build(tri, method="sah")
    check_structure(bounded, tri)
    assert bounded.depth <= 4 + int(np.ceil(np.log2(len(tri)))) + 1


@pytest.mark.parametrize("scale", [1e200, 1e-200])
def test_sah_splits_meshes_far_outside_float32s_range(scale):
    from pyrt import pack

    """The kernel chooses splits in float32: a mesh 1e200 across (which overflowed to inf)
    or 1e-200 (which flushed to 0; both then split only at the middle, 511 nodes against
    455) is shifted and scaled first, so it gets the tree of the same mesh at unit size."""
    v, f = icosphere(3)
    unit = bvh.build(v[f])
    tri = (v * scale + [3 * scale, 0, 0])[f]
    tree = bvh.build(tri)
    check_structure(tree, tri)
    np.testing.assert_array_equal(tree.node, unit.node)
    np.testing.assert_array_equal(tree.order, unit.order)
    # and its bounding sphere (centre (3, 0, 0)·scale, radius 1·scale: the icosphere's
    # vertices lie on the unit sphere) without squares that overflow
    scene = pyrt.Scene()
    scene.add_mesh(v * scale + [3 * scale, 0, 0], f)
    centre, radius = pack._object_bound(scene.objects[0])
    np.testing.assert_allclose(centre / scale, [3, 0, 0], atol=1e-12)
    assert radius / scale == pytest.approx(1.0, rel=1e-12)


def test_morton_build_without_a_cpu_device(monkeypatch, rng):
    tri = rng.normal(size=(500, 3, 3))
    monkeypatch.setattr(bvh, "_builder_device", lambda: None)
    tree = bvh.build(tri)
    morton = bvh.build(tri, method="morton")
    np.testing.assert_array_equal(tree.node, morton.node)
    np.testing.assert_array_equal(tree.order, morton.order)
    with pytest.raises(ValueError, match="method must be one of"):
        bvh.build(tri, method="binned")


def test_duplicates_stay_shallow():
    tri = np.broadcast_to(np.eye(3), (4000, 3, 3))
    tree = bvh.build(tri)
    assert tree.depth <= 2 + int(np.ceil(np.log2(4000)))


@pytest.mark.parametrize("kind", ["soup", "closed"])
def test_hits_equal_a_brute_force_loop(kind, dtype, rng):
    if kind == "soup":
        v = rng.normal(size=(3000, 3))
        f = rng.integers(0, len(v), (1000, 3))
        f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])]
    else:
        v, f = icosphere(3)
    scene = pyrt.Scene()
    m = pyrt.math.povray_transform([{"scale": [1.2, 0.8, 1]}, {"rotate": [10, 20, 30]}])
    scene.add_mesh(v, f, transform=m)
    o = rng.normal(size=(4000, 3)) * 4
    d = rng.normal(size=(4000, 3)) * 0.4 - o * 0.25
    hits = scene.cast_rays(origins=o.astype(dtype), directions=d.astype(dtype), dtype=dtype)
    o64, d64 = o.astype(dtype).astype(float), d.astype(dtype).astype(float)
    # rays within rounding of an edge may go either way in another formulation: leave out
    # those whose answer a relative nudge of the direction changes
    stable, (t_ref, g_ref, p_ref, _) = ref.stable_rays(
        scene.objects, o64, d64, 1e-5 if dtype == np.float32 else 1e-12, same_count=True)
    assert stable.mean() > 0.97
    np.testing.assert_array_equal(hits.hit[stable], np.isfinite(t_ref[stable]))
    np.testing.assert_array_equal(hits.primitive_ids[stable], p_ref[stable])
    ok = np.isfinite(t_ref) & stable
    # the error of t is a few ulps of the origin's distance, in units of |d|
    scale = np.linalg.norm(o64, axis=1) / np.linalg.norm(d64, axis=1) + t_ref
    eps = np.finfo(dtype).eps
    assert np.all(np.abs(hits.t_hit[ok] - t_ref[ok]) <= 64 * eps * scale[ok])
    counts = scene.count_intersections(origins=o.astype(dtype), directions=d.astype(dtype),
                                       dtype=dtype)
    want = ref.count(ref.crossings(scene.objects, o64, d64), len(o))
    np.testing.assert_array_equal(counts[stable], want[stable])


def test_camera_packets_equal_a_brute_force_loop(dtype, rng):
    """Packets whose lanes share one origin (a camera's) are walked with scalar interval
    tests of the packet's direction span (kernels/triangle.cl, pyrt_box_hit_interval) instead
    of a per-lane box test: the same faces, t and ids as the float64 loop, also where each
    lane has its own window and in 4x4 tiles of an image-shaped batch."""
    v, f = icosphere(3)
    scene = pyrt.Scene()
    m = pyrt.math.povray_transform([{"scale": [1.2, 0.8, 1]}, {"rotate": [10, 20, 30]}])
    scene.add_mesh(v, f, transform=m)
    soup_v = rng.normal(size=(600, 3)) * 0.8 + [0.5, 0.2, -0.3]
    scene.add_mesh(soup_v, rng.integers(0, len(soup_v), (200, 3)))
    origin = np.array([0.4, -0.3, -4.0])
    # a 48x64 image of directions spanning the meshes, some rays past their silhouettes
    y, x = np.mgrid[-0.4:0.4:48j, -0.4:0.4:64j]
    d = np.stack([x, y, np.ones_like(x)], axis=-1) + rng.normal(scale=1e-3, size=(48, 64, 3))
    tmin = rng.uniform(0, 3.5, size=(48, 64))
    tmax = tmin + rng.uniform(0.2, 4, size=(48, 64))
    tmax[::5] = np.inf
    d = d.astype(dtype)
    hits = scene.cast_rays(origins=origin.astype(dtype), directions=d, tmin=tmin, tmax=tmax,
                           dtype=dtype)
    o64 = np.broadcast_to(origin.astype(dtype).astype(float), (d.size // 3, 3))
    d64 = d.reshape(-1, 3).astype(float)
    stable, _ = ref.stable_rays(scene.objects, o64, d64,
                                1e-5 if dtype == np.float32 else 1e-12, same_count=True)
    t_ref, g_ref, p_ref, _ = ref.closest(ref.crossings(scene.objects, o64, d64), len(d64),
                                         tmin.reshape(-1), tmax.reshape(-1))
    # rays whose crossing lies within rounding of the window's ends may go either way
    c = ref.crossings(scene.objects, o64, d64)
    lo, hi = tmin.reshape(-1)[c.ray], tmax.reshape(-1)[c.ray]
    eps = np.finfo(dtype).eps
    edge = (np.abs(c.t - lo) <= 64 * eps * (c.t + 4)) | (np.abs(c.t - hi) <= 64 * eps * (c.t + 4))
    stable[c.ray[edge]] = False
    assert stable.mean() > 0.95
    got_hit = hits.hit.reshape(-1)
    assert 0.2 < got_hit[stable].mean() < 0.9
    np.testing.assert_array_equal(got_hit[stable], np.isfinite(t_ref[stable]))
    np.testing.assert_array_equal(hits.geometry_ids.reshape(-1)[stable], g_ref[stable])
    np.testing.assert_array_equal(hits.primitive_ids.reshape(-1)[stable], p_ref[stable])
    ok = stable & np.isfinite(t_ref)
    t_got = hits.t_hit.reshape(-1)
    assert np.all(np.abs(t_got[ok] - t_ref[ok]) <= 64 * eps * (t_ref[ok] + 4))


def test_shared_edges_vertices_and_inside_never_miss(dtype):
    v, f = icosphere(3)
    scene = pyrt.Scene()
    scene.add_mesh(v, f)
    origin = np.array([0.3, 2.9, -3.7])
    # aim at every vertex and edge midpoint whose faces all face the origin (the silhouette's
    # own edges are grazing: a hit there is not well posed)
    normal = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    facing = np.einsum("ij,ij->i", normal, origin - v[f[:, 0]]) > 0
    edge_faces: dict = {}
    vertex_faces: dict = {}
    for k, face in enumerate(f):
        for a, b in ((face[0], face[1]), (face[1], face[2]), (face[2], face[0])):
            edge_faces.setdefault((min(a, b), max(a, b)), []).append(k)
        for a in face:
            vertex_faces.setdefault(a, []).append(k)
    targets = [v[a] for a, ks in vertex_faces.items() if facing[ks].all()]
    targets += [(v[a] + v[b]) / 2 for (a, b), ks in edge_faces.items() if facing[ks].all()]
    targets = np.array(targets)
    assert len(targets) > 500
    hits = scene.cast_rays(origins=origin, directions=targets - origin, dtype=dtype)
    assert hits.hit.all()
    # from inside: through every vertex and edge the ray crosses (each face that shares the
    # point counts it), and in a random direction exactly once
    inner = np.array([0.01, -0.02, 0.03])
    dirs = np.concatenate([v, (v[f[:, 0]] + v[f[:, 1]]) / 2]) - inner
    assert np.all(scene.count_intersections(origins=inner, directions=dirs, dtype=dtype) >= 1)
    assert scene.test_occlusions(origins=inner, directions=dirs, dtype=dtype).all()
    assert scene.cast_rays(origins=inner, directions=dirs, dtype=dtype).hit.all()
    rand = np.random.default_rng(5).normal(size=(2000, 3))
    assert np.all(scene.count_intersections(origins=inner, directions=rand, dtype=dtype) == 1)


def test_exact_ties_go_to_the_lower_face():
    tri = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    v = np.concatenate([tri + [5 * k, 0, 0] for k in range(40)] + [tri])  # face 40 = face 0
    f = np.arange(len(v)).reshape(-1, 3)
    scene = pyrt.Scene()
    scene.add_mesh(v, f[::-1].copy())  # the duplicate pair is faces 0 and 40, reversed
    h = scene.cast_rays(origins=[0.2, 0.2, -1], directions=[0, 0, 1])
    assert h.primitive_ids[()] == 0


def test_exact_ties_in_camera_packets_go_to_the_lower_face_and_object(dtype):
    """A camera's image of a mesh whose every face is there twice (faces k and k + n), in two
    copies of the mesh: each ray meets four crossings at exactly one t, and the lower face
    index of the lower geometry id wins, in 4x4 tiles of rays that share their origin (the
    walk's shared-origin box tests and face set-up) as for single rays; the faces are about a
    pixel each, so that a tile's lanes reach different leaves."""
    v, f = icosphere(3)
    twice = np.concatenate([f, f])  # face k of f is faces k and k + n
    scene = pyrt.Scene()
    scene.add_mesh(v, twice)
    scene.add_mesh(v, twice)
    once = pyrt.Scene()
    once.add_mesh(v, f)
    y, x = np.mgrid[-0.45:0.45:64j, -0.45:0.45:64j]
    d = np.stack([x, y, np.ones_like(x)], axis=-1).astype(dtype)
    origin = np.array([0.1, -0.2, -3.0], dtype)
    got = scene.cast_rays(origins=origin, directions=d, dtype=dtype)
    want = once.cast_rays(origins=origin, directions=d, dtype=dtype)
    assert 0.3 < want.hit.mean() < 0.9
    np.testing.assert_array_equal(got.hit, want.hit)
    np.testing.assert_array_equal(got.t_hit, want.t_hit)
    np.testing.assert_array_equal(got.geometry_ids[got.hit], 0)
    np.testing.assert_array_equal(got.primitive_ids, want.primitive_ids)


def test_empty_and_tiny_meshes():
    scene = pyrt.Scene()
    scene.add_mesh(np.zeros((3, 3)), np.zeros((0, 3), int))
    scene.add_triangle([0, 0, 1], [1, 0, 1], [0, 1, 1])
    h = scene.cast_rays(origins=[0.2, 0.2, 0], directions=[[0, 0, 1], [0, 0, -1]])
    np.testing.assert_array_equal(h.geometry_ids, [1, -1])
    stats = scene.stats()
    assert stats["triangles"] == 1 and stats["bvh_nodes"] == 2 and stats["bvh_bytes"] > 0


def many_objects(rng, n=120):
    """Spheres, boxes, tori, cylinders, a mesh and two planes: a scene big enough for the
    top-level BVH, with transformed objects and two exact duplicates (ties)."""
    scene = pyrt.Scene()
    scene.add_plane([0, 1, 0], -30)
    for k in range(n):
        c = rng.uniform(-20, 20, 3)
        kind = k % 4
        m = pyrt.math.povray_transform([{"rotate": list(rng.uniform(-90, 90, 3))},
                                        {"translate": list(c)}])
        if kind == 0:
            scene.add_sphere(c, rng.uniform(0.3, 2))
        elif kind == 1:
            scene.add_box([-1, -0.5, -0.3], [1, 0.5, 0.3], transform=m)
        elif kind == 2:
            scene.add_torus(1.0, 0.3, transform=m)
        else:
            scene.add_cylinder([0, -1, 0], [0, 1, 0], 0.4, transform=m)
    scene.add_sphere([5, 5, 5], 1.5)
    scene.add_sphere([5, 5, 5], 1.5)  # the same sphere again: exact ties, lower id wins
    v, f = icosphere(1)
    scene.add_mesh(v * 2, f, transform=pyrt.math.translate([-5, 3, 0]))
    scene.add_plane([0, 0, 1], 60)
    return scene


def test_top_level_bvh_gives_the_same_hits_as_the_loop(dtype, rng, monkeypatch):
    from pyrt import coherence, pack

    monkeypatch.setattr(pack, "TOP_LEVEL_MIN", 16)
    monkeypatch.setattr(coherence, "LOOP_TRY_OBJECTS", 0)  # the walk, never the loop, here
    scene = many_objects(rng)
    packed = pack.pack(scene.objects, np.dtype(dtype), np.dtype(np.float64))
    assert packed.top[0] >= 0 and packed.top[1] == 2  # a top level; the two planes apart
    o = rng.normal(size=(20000, 3)) * 30
    d = rng.normal(size=(20000, 3))
    d[:200] = [5, 5, 5] - o[:200]  # at the duplicated sphere
    got = scene.cast_rays(origins=o, directions=d, dtype=dtype)
    occ = scene.test_occlusions(origins=o, directions=d, tmax=20.0, dtype=dtype)
    cnt = scene.count_intersections(origins=o, directions=d, dtype=dtype)
    monkeypatch.setattr(pack, "TOP_LEVEL_MIN", 10**9)  # the plain loop over the objects
    loop = many_objects(np.random.default_rng(20261213))
    ref_hits = loop.cast_rays(origins=o, directions=d, dtype=dtype)
    for key in ("t_hit", "geometry_ids", "primitive_ids", "primitive_normals"):
        np.testing.assert_array_equal(got[key], ref_hits[key], err_msg=key)
    np.testing.assert_array_equal(occ, loop.test_occlusions(origins=o, directions=d, tmax=20.0,
                                                            dtype=dtype))
    np.testing.assert_array_equal(cnt, loop.count_intersections(origins=o, directions=d,
                                                                dtype=dtype))
    dup = len(loop) - 4
    assert (got.geometry_ids[:200] == dup).sum() > 50
    assert not np.any(got.geometry_ids == dup + 1)  # the first of the two, never the second


def test_plain_spheres_are_packed_like_any_object(rng):
    """Spheres without a transform are packed all at once (pack._pack_plain_spheres): their
    records must be those of the per-object path, here taken by spheres with an identity
    transform (which differ in the transform flag alone), mixed with other objects."""
    from pyrt import pack

    a, b = pyrt.Scene(), pyrt.Scene()
    for i, (c, r) in enumerate(zip(rng.uniform(-1e3, 1e3, (300, 3)), rng.uniform(1e-3, 9, 300))):
        a.add_sphere(c, r)
        b.add_sphere(c, r, transform=np.eye(4))
        if i % 50 == 0:  # other kinds between them
            for s in (a, b):
                s.add_box(c, c + 1)
    pa = a._pack(np.dtype(np.float32), np.dtype(np.float64))
    pb = b._pack(np.dtype(np.float32), np.dtype(np.float64))
    np.testing.assert_array_equal(pa.obj_r, pb.obj_r)
    np.testing.assert_array_equal(pa.obj_i[:, 0], pb.obj_i[:, 0])
    is_sphere = pa.obj_i[:, 0] == pack.TYPE_IDS["sphere"]
    assert is_sphere.sum() == 300
    np.testing.assert_array_equal(pb.obj_i[is_sphere, 1], pack.FLAG_TRANSFORM)
    np.testing.assert_array_equal(pa.obj_i[:, 1:], 0)


def test_instances_share_the_mesh_and_hit_like_a_copy(dtype, rng):
    v, f = icosphere(2)
    m = pyrt.math.povray_transform([{"scale": [1, 2, 1]}, {"rotate": [0, 30, 40]},
                                    {"translate": [4, 0, 1]}])
    inst = pyrt.Scene()
    src = inst.add_mesh(v, f, transform=pyrt.math.translate([-3, 0, 0]))
    k = inst.add_instance(src, m)
    inst.add_instance(k, pyrt.math.translate([0, 5, 0]))  # an instance of an instance
    copy = pyrt.Scene()
    copy.add_mesh(v, f, transform=pyrt.math.translate([-3, 0, 0]))
    copy.add_mesh(v, f, transform=m)
    copy.add_mesh(v, f, transform=pyrt.math.translate([0, 5, 0]))
    o = rng.normal(size=(5000, 3)) * 8
    d = rng.normal(size=(5000, 3))
    a = inst.cast_rays(origins=o, directions=d, dtype=dtype)
    b = copy.cast_rays(origins=o, directions=d, dtype=dtype)
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    assert (a.geometry_ids == 1).sum() > 10 and (a.geometry_ids == 2).sum() > 10
    s_inst, s_copy = inst.stats(dtype), copy.stats(dtype)
    assert s_inst["instances"] == 2 and s_inst["triangles"] == len(f)
    assert s_inst["bvh_nodes"] * 3 == s_copy["bvh_nodes"]  # one BVH, not three


def test_instance_errors():
    scene = pyrt.Scene()
    scene.add_sphere([0, 0, 0], 1)
    with pytest.raises(ValueError, match="only meshes and triangles"):
        scene.add_instance(0, None)
    with pytest.raises(ValueError, match="not in this scene"):
        scene.add_instance(5, None)
    with pytest.raises(TypeError, match="integer"):
        scene.add_instance("0", None)
    with pytest.raises(ValueError, match=r"not in this scene \(it holds no objects yet\)"):
        pyrt.Scene().add_instance(0, None)


def test_a_change_rebuilds_only_what_changed(monkeypatch):
    from pyrt import pack

    v, f = icosphere(2)
    scene = pyrt.Scene()
    scene.add_mesh(v, f)
    scene.cast_rays(origins=[0, 0, -5], directions=[0, 0, 1])
    calls = []
    real_build = pack.bvh_build.build
    monkeypatch.setattr(pack.bvh_build, "build", lambda t: calls.append(len(t)) or real_build(t))
    scene.add_sphere([3, 0, 0], 1)
    scene.add_mesh(v[:, ::-1].copy(), f)
    h = scene.cast_rays(origins=[0, 0, -5], directions=[[0, 0, 1], [3, 0, 5]])
    assert calls == [len(f)]  # the new mesh only
    np.testing.assert_array_equal(h.geometry_ids, [0, 1])


def test_scene_buffers_are_made_once_per_scene_version(cd):
    """The scene's device buffers are made by its first query and reused by the next ones
    (on a GPU each query uploaded the whole scene again); a change makes new ones."""
    from pyrt import queries
    scene = pyrt.Scene()
    v, f = icosphere(1)
    scene.add_mesh(v, f)
    dt = np.dtype(np.float32)
    _, first = queries.scene_arguments(scene, dt, cd)
    _, again = queries.scene_arguments(scene, dt, cd)
    assert again is first
    scene.add_sphere([3, 0, 0], 1)
    _, changed = queries.scene_arguments(scene, dt, cd)
    assert changed is not first and int(changed[2]) == 2  # n_obj
    hits = scene.cast_rays(origins=[[-5, 0, 0], [6, 0, 0]], directions=[[1, 0, 0], [-1, 0, 0]])
    np.testing.assert_array_equal(hits.geometry_ids, [0, 1])


@pytest.mark.parametrize("n_lanes", [8, 16], ids=["4x2-tiles", "4x4-tiles"])
def test_image_shaped_batches_give_the_same_results_in_tiles(dtype, rng, n_lanes, monkeypatch):
    """An (H, W) batch with W a multiple of 4 and H of the tile's rows runs its packets as
    tiles when the scene walks a BVH (queries._tile_width): 4x4 on 16 lanes, 4x2 on 8 (the
    lane count a device gets depends on its SIMD width: both are run here); every ray's answer
    must equal the flat batch's."""
    from pyrt import queries

    monkeypatch.setattr(queries, "lanes", lambda cd, precision="float32": n_lanes)
    v, f = icosphere(3)
    scene = pyrt.Scene()
    scene.add_mesh(v, f)
    scene.add_sphere([2, 0, 0], 0.7)
    dirs = rng.normal(size=(12, 20, 3)) * [0.4, 0.4, 1] + [0, 0, 1]
    job = queries._Launch(scene, None, [0, 0, -4], dirs, 0.0, np.inf, dtype, None, None)
    assert job.tile_w == 20
    launched = []  # the tile width every launch passes its kernel
    ray_args = queries._Launch.ray_args
    monkeypatch.setattr(queries._Launch, "ray_args", lambda self, a, b, tile_w=0: (
        launched.append(tile_w), ray_args(self, a, b, tile_w))[1])
    flat = dirs.reshape(-1, 3)
    for chunk in (None, 80):  # 80 rays: one 4-row band per chunk
        a = scene.cast_rays(origins=[0, 0, -4], directions=dirs, dtype=dtype, chunk_size=chunk)
        b = scene.cast_rays(origins=[0, 0, -4], directions=flat, dtype=dtype)
        for key in a:
            np.testing.assert_array_equal(a[key].reshape(b[key].shape), b[key], err_msg=key)
    occ = scene.test_occlusions(origins=[0, 0, -4], directions=dirs, tmax=4.5, dtype=dtype)
    np.testing.assert_array_equal(occ.reshape(-1), scene.test_occlusions(
        origins=[0, 0, -4], directions=flat, tmax=4.5, dtype=dtype))
    cnt = scene.count_intersections(origins=[0, 0, -4], directions=dirs, dtype=dtype)
    np.testing.assert_array_equal(cnt.reshape(-1), scene.count_intersections(
        origins=[0, 0, -4], directions=flat, dtype=dtype))
    assert a.hit.mean() > 0.15
    assert launched.count(20) >= 5 and set(launched) == {0, 20}  # tiles, and flat rows for b
    # per-pixel origins and windows: the tiles' row loads of every input
    origins = rng.normal(scale=0.05, size=dirs.shape) + [0, 0, -4]
    tmin = rng.uniform(0, 2, size=dirs.shape[:2])
    tmax = rng.uniform(3, 6, size=dirs.shape[:2])
    a = scene.cast_rays(origins=origins, directions=dirs, tmin=tmin, tmax=tmax, dtype=dtype)
    b = scene.cast_rays(origins=origins.reshape(-1, 3), directions=flat, tmin=tmin.reshape(-1),
                        tmax=tmax.reshape(-1), dtype=dtype)
    for key in a:
        np.testing.assert_array_equal(a[key].reshape(b[key].shape), b[key], err_msg=key)
    assert 0.05 < a.hit.mean() < 0.95


def test_incoherent_batches_are_traced_sorted_with_the_same_results(dtype, rng, monkeypatch):
    """Random rays in a scene with a BVH are traced one ray per work-item, and when slow in a
    sorted order (pyrt/coherence.py), and put back: every query's per-ray output must equal
    that of the packets of an unsorted trace, for (N, 6) rays and per-ray windows too; a
    camera's rays are left in their order, in packets."""
    from pyrt import coherence, queries

    v, f = icosphere(3)
    scene = pyrt.Scene()
    scene.add_mesh(v * 2, f)
    for c in rng.uniform(-4, 4, (20, 3)):
        scene.add_sphere(c, 0.5)
    n = 6000
    rays = np.concatenate([rng.uniform(-6, 6, (n, 3)), rng.normal(size=(n, 3))], axis=1)
    tmin = rng.uniform(0, 0.5, n)
    tmax = rng.uniform(2, 12, n)
    kw = dict(rays=rays, tmin=tmin, tmax=tmax, dtype=dtype)
    monkeypatch.setattr(coherence, "MIN_MESH_NODES", 10**9)
    job = queries._Launch(scene, rays, None, None, tmin, tmax, dtype, None, None, reorder=True)
    assert not job.may_reorder  # a BVH too small to pay for single rays: packets
    monkeypatch.setattr(coherence, "MIN_MESH_NODES", 96)  # this one's (~480 nodes) is not
    monkeypatch.setattr(coherence, "PROBE_RAYS", 1000)
    monkeypatch.setattr(coherence, "SLOW_RAY_SECONDS", 1e9)  # the probe says: a fast walk
    job = queries._Launch(scene, rays, None, None, tmin, tmax, dtype, None, None, reorder=True)
    launched = []
    job.trace(lambda s, e: launched.append((s, e)))
    assert job.may_reorder and job.order is None
    assert launched[:coherence.PROBES] == [(1000 * i, 1000 * (i + 1))
                                           for i in range(coherence.PROBES)]  # the probes
    assert job.lanes == 1  # single rays
    single_hits = scene.cast_rays(**kw)
    single_occ = scene.test_occlusions(**kw)
    monkeypatch.setattr(coherence, "SLOW_RAY_SECONDS", 0.0)  # every walk is slow: sort the rest
    job = queries._Launch(scene, rays, None, None, tmin, tmax, dtype, None, None, reorder=True)
    job.trace(lambda s, e: None)
    assert job.order is not None and sorted(job.order) == list(range(n))
    probed = 1000 * coherence.PROBES
    np.testing.assert_array_equal(job.order[:probed], np.arange(probed))  # probes, in place
    assert not np.array_equal(job.order[probed:], np.arange(probed, n))
    assert not np.array_equal(job.order, np.arange(n))
    sorted_hits = scene.cast_rays(**kw)
    sorted_lean = scene.cast_rays(**kw, surface=False)
    sorted_occ = scene.test_occlusions(**kw)
    sorted_cnt = scene.count_intersections(**kw)
    monkeypatch.setattr(coherence, "MIN_RAYS", 10**12)  # never sorted, in packets
    job = queries._Launch(scene, rays, None, None, tmin, tmax, dtype, None, None, reorder=True)
    assert job.order is None and job.lanes == queries.lanes(job.cd, job.precision)
    plain = scene.cast_rays(**kw)
    for key in plain:
        np.testing.assert_array_equal(sorted_hits[key], plain[key], err_msg=key)
        np.testing.assert_array_equal(single_hits[key], plain[key], err_msg=key)
        if key in sorted_lean:
            np.testing.assert_array_equal(sorted_lean[key], plain[key], err_msg=key)
    np.testing.assert_array_equal(sorted_occ, scene.test_occlusions(**kw))
    np.testing.assert_array_equal(single_occ, scene.test_occlusions(**kw))
    np.testing.assert_array_equal(sorted_cnt, scene.count_intersections(**kw))
    assert plain.hit.mean() > 0.05
    # a pinhole camera's rays (one origin, neighbouring pixels in order) stay as they are
    monkeypatch.setattr(coherence, "MIN_RAYS", 4096)
    jj, ii = np.mgrid[0:64, 0:100]
    cam = np.stack([(ii - 50) / 100, (jj - 32) / 100, np.ones_like(ii, float)], -1)
    job = queries._Launch(scene, None, [0, 0, -8], cam.reshape(-1, 3), 0.0, np.inf, dtype,
                          None, None, reorder=True)
    assert job.order is None and job.lanes == queries.lanes(job.cd, job.precision)
    assert coherence.packet_spread(np.zeros((6400, 3)), cam.reshape(-1, 3)) < 1e-3
    assert coherence.packet_spread(rays[:, :3], rays[:, 3:]) > 0.5


def test_masked_rays_do_not_change_how_a_batch_is_judged(rng):
    """Rays a caller masks out (NaN, zero direction) are left out of packet_spread: random rays
    with 40 % of them masked are still scattered, a camera's still coherent (the NaN lanes
    made nearly every sampled packet's spread NaN, and the batch was judged by the few left,
    or by none)."""
    from pyrt import coherence

    n = 20000
    o, d = rng.uniform(-3, 3, (n, 3)), rng.normal(size=(n, 3))  # most reach the box
    jj, ii = np.divmod(np.arange(n), 200)
    cam = np.stack([(ii - 100) / 200, (jj - 50) / 200, np.ones(n)], -1)
    masked = rng.random(n) < 0.4
    for origins, directions, scattered in ((o, d, True), (np.zeros((n, 3)), cam, False)):
        for how in ("nan origin", "nan direction", "zero direction"):
            oo, dd = origins.copy(), directions.copy()
            if how == "nan origin":
                oo[masked] = np.nan
            elif how == "nan direction":
                dd[masked, 1] = np.nan
            else:
                dd[masked] = 0.0
            spread = coherence.packet_spread(oo, dd)
            assert (spread > 0.5) if scattered else (spread < 1e-3), (how, spread)
    assert coherence.packet_spread(np.full((n, 3), np.nan), d) == 0.0  # nothing to judge


@pytest.mark.parametrize("far", [False, True])
def test_scattered_directions_from_a_cluster_inside_the_scene_stay_in_packets(far, rng,
                                                                            monkeypatch):
    """Random directions from origins clustered inside the scene's box (a sensor among the
    objects), or from far away (few of them meet the box), are traced in packets; from
    origins spread over the scene, or clustered just outside its box, in single rays; the
    answers are the same either way. ``far``: the scene 1e7 out (a world shift, which
    float64 origins of a float32 query meet already moved on the host)."""
    from pyrt import coherence, queries

    v, f = icosphere(3)
    at = np.array([1e7, -2e7, 3e7]) if far else np.zeros(3)
    scene = pyrt.Scene()
    scene.add_mesh(v * 2 + at, f)
    assert (scene.world_shift() is not None) == far
    n = 6000
    d = rng.normal(size=(n, 3))
    cases = {"inside": (rng.normal(scale=0.05, size=(n, 3)) + [0.3, -0.2, 0.1], False),
             "one point": (np.broadcast_to([0.5, 0.4, -0.3], (n, 3)), False),
             "spread": (rng.uniform(-3, 3, (n, 3)), True),
             "outside": (rng.normal(scale=0.05, size=(n, 3)) + [0, 0, -2.6], True),
             "far away": (rng.normal(scale=0.05, size=(n, 3)) + [0, 0, -40.0], False)}
    box = coherence.scene_box(scene._world_bounds().rows)
    assert coherence.box_reach(cases["outside"][0] + at, d, box) > 1.5 * coherence.FEW_REACH
    assert coherence.box_reach(cases["far away"][0] + at, d, box) < coherence.FEW_REACH / 10
    # float64 origins of a float32 query are moved on the host, a float64 query's by the
    # kernels: the box is compared in either frame
    for (name, (o, single)), dtype in itertools.product(cases.items(),
                                                        (np.float32, np.float64)):
        o = o + at
        job = queries._Launch(scene, None, o, d, 0.0, np.inf, dtype, None, None,
                              reorder=True)
        assert job.may_reorder == single, (name, dtype)
        assert coherence.packet_spread(o, d) > coherence.INCOHERENT
        hits = scene.cast_rays(origins=o, directions=d, dtype=dtype)
        with monkeypatch.context() as m:
            m.setattr(coherence, "MIN_RAYS", 10**12)  # never single rays
            packets = scene.cast_rays(origins=o, directions=d, dtype=dtype)
        for key in hits:
            np.testing.assert_array_equal(hits[key], packets[key], err_msg=f"{name} {key}")
        assert hits.hit.any()


def test_scene_box_and_clusters():
    """coherence.scene_box: the bounded objects' world spheres' box (a plane left out, None
    with no bounded object); clustered_inside: inside that box and within CLUSTERED of its
    diagonal, NaN origins (masked rays) left out."""
    from pyrt import coherence

    s = pyrt.Scene()
    s.add_plane([0, 1, 0], -1.0)
    assert coherence.scene_box(s._world_bounds().rows) is None
    s.add_sphere([1, 2, 3], 0.5)
    s.add_sphere([-1, 0, 0], 1.0)
    lo, hi = coherence.scene_box(s._world_bounds().rows)
    # pack widens each radius a little: the box may only be larger, and barely
    np.testing.assert_allclose(lo, [-2, -1, -1], rtol=0, atol=1e-6)
    np.testing.assert_allclose(hi, [1.5, 2.5, 3.5], rtol=0, atol=1e-6)
    assert np.all(lo <= [-2, -1, -1])
    assert np.all(hi >= [1.5, 2.5, 3.5])
    box = (lo, hi)
    diagonal = np.linalg.norm(hi - lo)
    near = np.array([[0.0, 0.5, 0.5], [0.0, 0.5, 0.5 + 0.24 * diagonal]])
    assert coherence.clustered_inside(near, box)
    assert not coherence.clustered_inside(
        np.array([[0.0, 0.5, 0.5], [0.0, 0.5, 0.5 + 0.26 * diagonal]]), box)
    assert not coherence.clustered_inside(np.array([[5.0, 0.0, 0.0]]), box)  # outside
    assert coherence.clustered_inside(np.array([[0.0, 0.0, 0.0], [np.nan, 9.0, 9.0]]), box)
    assert not coherence.clustered_inside(np.full((3, 3), np.nan), box)
    # box_reach: half-lines meeting the box, from outside (toward it or away), from inside,
    # parallel to two faces, and non-finite or zero directions (which miss)
    o = np.array([[5.0, 0.5, 0.5], [5.0, 0.5, 0.5], [0.0, 0.0, 0.0], [0.0, -1.0, 0.0],
                  [5.0, 0.5, 0.5], [5.0, 0.5, 0.5], [0.0, 0.0, 0.0], [9.0, 9.0, 9.0]])
    d = np.array([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.3, -0.2, 0.9], [1.0, 0.0, 0.0],
                  [np.nan, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 1.0]])
    assert coherence.box_reach(o, d, box) == 4 / 8  # rows 0, 2, 3 and 6


def test_the_fastest_probe_decides(rng, monkeypatch):
    """The walk is judged by the fastest of the probes: one slow probe (a spike of the host's,
    here a sleep in the first) leaves the batch in its order; every probe slow sorts the rest,
    the probed rays staying in place."""
    import time

    from pyrt import coherence, queries

    v, f = icosphere(3)
    scene = pyrt.Scene()
    scene.add_mesh(v * 2, f)
    n = 6000
    o, d = rng.uniform(-3, 3, (n, 3)), rng.normal(size=(n, 3))  # most reach the box
    monkeypatch.setattr(coherence, "MIN_MESH_NODES", 16)
    monkeypatch.setattr(coherence, "PROBE_RAYS", 1000)
    monkeypatch.setattr(coherence, "SLOW_RAY_SECONDS", 1e-5)  # a sleep of 0.05 s: 5e-5 a ray

    def traced(slow_starts):
        job = queries._Launch(scene, None, o, d, 0.0, np.inf, None, None, None, reorder=True)
        assert job.may_reorder
        launched = []

        def launch(s, e):
            launched.append((s, e))
            if s in slow_starts:
                time.sleep(0.05)
        job.trace(launch)
        assert launched[0] == (0, 1000)
        return job, launched

    job, launched = traced({0})
    assert job.order is None
    assert launched[1] == (1000, 2000)
    job, launched = traced({1000 * i for i in range(coherence.PROBES)})
    assert job.order is not None
    probed = 1000 * coherence.PROBES
    np.testing.assert_array_equal(job.order[:probed], np.arange(probed))
    assert sorted(job.order) == list(range(n))


def test_a_slow_batch_no_longer_than_the_probe_is_traced_whole(rng, monkeypatch):
    """An incoherent batch of at most PROBE_RAYS rays is all probe: a slow walk leaves nothing
    to sort (this crashed, sorting an empty rest, when the probe of such a batch was slow)."""
    from pyrt import coherence, queries

    v, f = icosphere(3)
    scene = pyrt.Scene()
    scene.add_mesh(v * 2, f)
    n = 5000
    o, d = rng.uniform(-3, 3, (n, 3)), rng.normal(size=(n, 3))  # most reach the box
    fast = scene.cast_rays(origins=o, directions=d)
    monkeypatch.setattr(coherence, "MIN_MESH_NODES", 16)  # single rays, probed
    job = queries._Launch(scene, None, o, d, 0.0, np.inf, None, None, None, reorder=True)
    assert job.may_reorder
    monkeypatch.setattr(coherence, "SLOW_RAY_SECONDS", 0.0)  # every walk is slow
    monkeypatch.setattr(coherence, "PROBE_RAYS", n)
    slow = scene.cast_rays(origins=o, directions=d)
    for key in fast:
        np.testing.assert_array_equal(slow[key], fast[key], err_msg=key)
    assert fast.hit.mean() > 0.05


def test_few_objects_time_the_loop_against_the_walk(rng, monkeypatch):
    """A scattered batch in a scene of few objects with a top level probes the walk, then the
    plain loop in packets, on the rays as they come, and traces the rest with the faster (here
    whichever a sleep does not slow); a camera's rays, and scenes of more objects, never try
    the loop."""
    import time

    from pyrt import coherence, pack, queries

    monkeypatch.setattr(pack, "TOP_LEVEL_MIN", 16)
    monkeypatch.setattr(coherence, "PROBE_RAYS", 1000)
    scene = many_objects(rng)
    n = 6000
    o, d = rng.normal(size=(n, 3)) * 30, rng.normal(size=(n, 3))

    def traced(slow_loop):
        job = queries._Launch(scene, None, o, d, 0.0, np.inf, None, None, None, reorder=True)
        assert job.loop_args is not None
        assert job.may_reorder
        assert job.lanes == 1
        launched = []

        def launch(s, e):
            on_loop = job.scene_args is job.loop_args
            launched.append((s, e, on_loop, job.lanes))
            if on_loop == slow_loop:
                time.sleep(0.02)
        job.trace(launch)
        probes = 2 * coherence.PROBES
        assert [x[:2] for x in launched[:probes]] == [(1000 * i, 1000 * (i + 1))
                                                       for i in range(probes)]
        on_loop = [x[2] for x in launched[:probes]]
        assert on_loop == [False] * (probes // 2) + [True] * (probes // 2)  # the walk's first
        assert launched[probes][0] == 1000 * probes
        assert launched[-1][1] == n
        return job, launched[probes:]

    job, rest = traced(slow_loop=False)  # the walk slow: the loop, in packets, unsorted
    assert job.order is None
    assert all(on and lanes == job.packet_lanes for _, _, on, lanes in rest)
    assert job.packet_lanes > 1
    job, rest = traced(slow_loop=True)  # the loop slow: the walk, single rays, as before
    assert all(not on and lanes == 1 for _, _, on, lanes in rest)
    ii, jj = np.meshgrid(np.arange(96), np.arange(64))  # a pinhole camera's rays, in order
    cam = np.stack([(ii - 48) / 96, (jj - 32) / 96, np.ones_like(ii, float)], -1)
    job = queries._Launch(scene, None, [0, 0, -40], cam.reshape(-1, 3), 0.0, np.inf, None,
                          None, None, reorder=True)
    assert job.loop_args is None
    monkeypatch.setattr(coherence, "LOOP_TRY_OBJECTS", len(scene) - 1)
    job = queries._Launch(scene, None, o, d, 0.0, np.inf, None, None, None, reorder=True)
    assert job.loop_args is None
    assert job.may_reorder


def test_the_loop_when_faster_gives_the_walks_answers(dtype, rng, monkeypatch):
    """Whichever of the loop and the top-level walk a batch is traced with, every query's
    answers are the same bit for bit: here the probes are made to favour the loop."""
    from pyrt import coherence, pack, queries

    monkeypatch.setattr(pack, "TOP_LEVEL_MIN", 16)
    monkeypatch.setattr(coherence, "PROBE_RAYS", 1000)
    scene = many_objects(rng)
    n = 9000
    o, d = rng.normal(size=(n, 3)) * 30, rng.normal(size=(n, 3))
    tmax = rng.uniform(10, 80, n)

    def queried():
        return (scene.cast_rays(origins=o, directions=d, tmax=tmax, dtype=dtype),
                scene.test_occlusions(origins=o, directions=d, tmax=tmax, dtype=dtype),
                scene.count_intersections(origins=o, directions=d, tmax=tmax, dtype=dtype))

    monkeypatch.setattr(coherence, "LOOP_TRY_OBJECTS", 0)
    walk = queried()
    monkeypatch.setattr(coherence, "LOOP_TRY_OBJECTS", 2048)
    probe, kept = queries._Launch._probe, []

    def loop_looks_faster(self, launch, surface, start):
        _, start = probe(self, launch, surface, start)
        return (0.0 if self.scene_args is self.loop_args else 1.0), start

    def trace(self, launch, surface=True, query="closest"):
        real_trace(self, launch, surface, query)
        kept.append(self.scene_args is self.loop_args)

    real_trace = queries._Launch.trace
    monkeypatch.setattr(queries._Launch, "_probe", loop_looks_faster)
    monkeypatch.setattr(queries._Launch, "trace", trace)
    loop = queried()
    assert kept == [True, True, True]
    for key in ("t_hit", "geometry_ids", "primitive_ids", "primitive_uvs", "primitive_normals",
                "front_face"):
        np.testing.assert_array_equal(loop[0][key], walk[0][key], err_msg=key)
    np.testing.assert_array_equal(loop[1], walk[1])
    np.testing.assert_array_equal(loop[2], walk[2])
    assert walk[0].hit.mean() > 0.2
    assert walk[2].max() >= 2


def test_settled_walk_or_loop_is_remembered_per_query(rng, monkeypatch):
    """After coherence.LOOP_MEMO_CALLS calls that timed both, a query takes the faster of the
    walk and the loop in their recent probes without timing them, and times both again on
    every LOOP_MEMO_RECHECK-th call; each query (closest, any hit, count) keeps its own memory;
    a changed scene starts over. Timings here are made with sleeps in the launches."""
    import itertools
    import time

    from pyrt import coherence, pack, queries

    monkeypatch.setattr(pack, "TOP_LEVEL_MIN", 16)
    monkeypatch.setattr(coherence, "PROBE_RAYS", 1000)
    monkeypatch.setattr(coherence, "LOOP_MEMO_RECHECK", 5)
    scene = many_objects(rng)
    n = 6000
    o, d = rng.normal(size=(n, 3)) * 30, rng.normal(size=(n, 3))

    def traced(slow_loop, query="closest"):
        """(rays probed, the set of "on the loop" over the launches after the probes)"""
        job = queries._Launch(scene, None, o, d, 0.0, np.inf, None, None, None, reorder=True)
        assert job.loop_args is not None
        launched = []

        def launch(s, e):
            on_loop = job.scene_args is job.loop_args
            launched.append((s, e, on_loop))
            if on_loop == slow_loop:
                time.sleep(0.02 * (e - s) / 1000)
        job.trace(launch, query=query)
        assert launched[0][0] == 0 and launched[-1][1] == n
        assert all(a[1] == b[0] for a, b in itertools.pairwise(launched))
        probes = sum(e - s == 1000 for s, e, _ in launched[:2 * coherence.PROBES])
        return probes * 1000, {on for _, _, on in launched[probes:]}

    both = 2 * coherence.PROBES * 1000
    # the walk slow: both timed twice, then the loop straight away ...
    assert traced(slow_loop=False) == (both, {True})
    assert traced(slow_loop=False) == (both, {True})
    assert traced(slow_loop=False) == (0, {True})
    # ... even where the walk has become the faster, until the recheck
    for _ in range(coherence.LOOP_MEMO_RECHECK - 2):
        assert traced(slow_loop=True) == (0, {True})
    assert traced(slow_loop=True) == (both, {False})  # the recheck, by its own probes
    # another query times both afresh; settled for the walk, it skips the loop's probes and,
    # the walk being single rays here (a reordering batch), times the walk alone for its sort
    assert traced(slow_loop=True, query="any") == (both, {False})
    assert traced(slow_loop=True, query="any") == (both, {False})
    assert traced(slow_loop=True, query="any") == (coherence.PROBES * 1000, {False})
    # a new scene version forgets
    scene.add_sphere([0, 0, 0], 1.0)
    assert traced(slow_loop=False) == (both, {True})


def test_kernel_boxes_equal_the_hosts_reductions(monkeypatch, rng):
    """For float32 triangles the SAH kernel hands back every child's box; they (and the ones
    formed on the host for middle splits: coincident centres, a depth-bounded pile) equal the
    host's own reductions over the items, bit for bit, and so do the trees."""
    one = rng.normal(size=(1, 3, 3))
    cases = [rng.normal(size=(20000, 3, 3)),
             np.broadcast_to(one, (3000, 3, 3)),  # every centre the same: middle splits
             np.concatenate([np.broadcast_to(one, (70000, 3, 3)),
                             rng.normal(size=(70000, 3, 3))])]
    kernel = [bvh.build(t.astype(np.float32)) for t in cases]
    real = bvh._sah_levels

    def without_boxes(*args):
        order, levels, _, _ = real(*args)
        return order, levels, None, None
    monkeypatch.setattr(bvh, "_sah_levels", without_boxes)
    for t, a in zip(cases, kernel):
        b = bvh.build(t.astype(np.float32))
        check_structure(a, t.astype(np.float32))
        for x, y in ((a.box, b.box), (a.node, b.node), (a.order, b.order)):
            np.testing.assert_array_equal(x, y)
