"""The four queries against the float64 reference (pyrt.reference), analytic cases and the
chapter-5 ERRATA rows, consistency between queries, precisions and chunk sizes."""

import zlib

import numpy as np
import pytest

import pyrt
import pyrt.math as pm
from pyrt import reference as ref
from scenes_for_tests import KINDS, TRANSFORM, octahedron, random_rays, single


def plane_condition(o, d, transform):
    """The relative condition number of t for single("plane")'s plane through `transform`:
    1/cos of the ray's angle to the plane plus the cancellation of offset − n·o."""
    a, b = transform[:3, :3], transform[:3, 3]
    n_obj = np.array([0.3, 1.0, -0.2]) / np.linalg.norm([0.3, 1.0, -0.2])
    n = np.linalg.solve(a.T, n_obj)  # world points p: n·p = 0.25 + n_obj·a⁻¹b
    offset = 0.25 + n @ b
    o, d = o.astype(float), d.astype(float)
    along = o @ n
    return (np.linalg.norm(d, axis=1) * np.linalg.norm(n) / np.abs(d @ n)
            + (np.abs(along) + abs(offset)) / np.abs(offset - along))


@pytest.mark.parametrize("transformed", [False, True], ids=["plain", "transformed"])
@pytest.mark.parametrize("kind", KINDS)
def test_random_rays_match_reference(kind, transformed, dtype, cd):
    rng = np.random.default_rng(zlib.crc32(f"{kind}-{transformed}".encode()))
    scene = single(kind, TRANSFORM if transformed else None)
    o, d = random_rays(rng, 4000)
    o, d = o.astype(dtype), d.astype(dtype)
    rel = 1e-5 if dtype == np.float32 else 1e-12
    ok, (t_ref, g_ref, p_ref, n_ref) = ref.stable_rays(scene.objects, o, d, rel)
    hits = scene.cast_rays(origins=o, directions=d, dtype=dtype, device=cd)
    assert np.mean(ok) > 0.95
    np.testing.assert_array_equal(hits.geometry_ids[ok], g_ref[ok])
    np.testing.assert_array_equal(hits.primitive_ids[ok], p_ref[ok])
    both = ok & (g_ref >= 0)
    assert both.sum() > 100
    err = np.abs(hits.t_hit[both] - t_ref[both]) / t_ref[both]
    bound = 1e-6 if dtype == np.float32 else 1e-14
    if kind == "plane":
        # t = (offset − n·o)/(n·d) is as ill-conditioned as the ray is near-parallel or its
        # origin near the plane: both float64 answers (the reference's too) then carry
        # κ·eps of error, whatever the summation order of the host's numpy (it moved the
        # 99.9th percentile from below 1e-14 to 7e-14 between an AVX-512 and an AVX2 host)
        kappa = plane_condition(o[both], d[both], TRANSFORM if transformed else np.eye(4))
        eps = np.finfo(dtype).eps
        assert np.all(err <= bound + 8 * eps * kappa), np.max(err / kappa)
        err = err[kappa <= 30]
    assert np.quantile(err, 0.999) <= bound, np.quantile(err, [0.5, 0.999, 1])
    n_got = hits.primitive_normals[both].astype(float)
    angle = np.arctan2(np.linalg.norm(np.cross(n_got, n_ref[both]), axis=1),
                       np.einsum("ij,ij->i", n_got, n_ref[both]))  # accurate near 0, unlike acos
    assert np.quantile(angle, 0.999) <= (1e-5 if dtype == np.float32 else 1e-9), angle.max()
    np.testing.assert_allclose(np.linalg.norm(hits.primitive_normals[both], axis=1), 1,
                               rtol=1e-5 if dtype == np.float32 else 1e-12)
    facing = np.einsum("ij,ij->i", d[both].astype(float), n_ref[both])
    clear = np.abs(facing) > 1e-3 * np.linalg.norm(d[both], axis=1)  # not edge-on
    np.testing.assert_array_equal(hits.front_face[both][clear], facing[clear] < 0)


def axis_parallel_rays(n=25, half=1.5, dist=5.0):
    """A grid of n×n rays along each of ±x, ±y, ±z, from `dist` away: the directions with zero
    components that random rays never have (a torus's horizontal and axis-parallel rays were
    wrong until session 9, a box's slabs divide by zero)."""
    g = np.linspace(-half, half, n)
    a, b = (x.ravel() for x in np.meshgrid(g, g))
    origins, directions = [], []
    for axis in range(3):
        i, j = [k for k in range(3) if k != axis]
        for sign in (1.0, -1.0):
            o = np.zeros((len(a), 3))
            o[:, i], o[:, j], o[:, axis] = a, b, -dist * sign
            d = np.zeros_like(o)
            d[:, axis] = sign
            origins.append(o)
            directions.append(d)
    return np.concatenate(origins), np.concatenate(directions)


@pytest.mark.parametrize("kind", KINDS)
def test_axis_parallel_rays_match_reference(kind, dtype, cd):
    scene = single(kind)
    o, d = (x.astype(dtype) for x in axis_parallel_rays())
    rel = 1e-5 if dtype == np.float32 else 1e-12
    ok, (t_ref, g_ref, _, _) = ref.stable_rays(scene.objects, o, d, rel,
                                               same_count="torus" in kind)
    if kind == "spindle_torus":
        # the exact axis meets a spindle torus only at its cusps, where g = h and the quartic's
        # roots are double: the reference's companion-matrix roots lose the entry there (it
        # reports the exit); test_torus.py checks these rays against the closed form
        ok &= ~((o[:, 0] == 0) & (o[:, 2] == 0) & (d[:, 1] != 0))
    hits = scene.cast_rays(origins=o, directions=d, dtype=dtype, device=cd)
    assert np.mean(ok) > 0.9
    np.testing.assert_array_equal(hits.geometry_ids[ok], g_ref[ok])
    both = ok & (g_ref >= 0)
    assert both.sum() > 50
    # relative to t, or to the object's size where t is smaller (grid corners start next to
    # the infinite shapes: t = 0.0036 there)
    err = np.abs(hits.t_hit[both] - t_ref[both]) / np.maximum(t_ref[both], 1.0)
    assert err.max() <= (1e-5 if dtype == np.float32 else 2e-14), err.max()


@pytest.mark.parametrize("kind", KINDS)
def test_queries_agree_with_each_other_and_the_reference_counts(kind, cd, rng):
    scene = single(kind, TRANSFORM)
    o, d = random_rays(rng, 3000, near=0.0, far=5)  # origins inside too
    o, d = o.astype(np.float64), d.astype(np.float64)
    tmin = rng.uniform(0, 0.5, len(o))
    tmax = rng.uniform(1, 3, len(o))
    kw = dict(origins=o, directions=d, tmin=tmin, tmax=tmax, dtype=np.float64, device=cd)
    hits = scene.cast_rays(**kw)
    occluded = scene.test_occlusions(**kw)
    counts = scene.count_intersections(**kw)
    lst = scene.list_intersections(**kw)
    np.testing.assert_array_equal(occluded, np.isfinite(hits.t_hit))
    np.testing.assert_array_equal(counts > 0, occluded)
    np.testing.assert_array_equal(np.diff(lst.ray_splits), counts)
    np.testing.assert_array_equal(lst.ray_ids, np.repeat(np.arange(len(o)), counts))
    first = lst.ray_splits[:-1][counts > 0]
    np.testing.assert_array_equal(lst.t_hit[first], hits.t_hit[counts > 0])
    for i in np.flatnonzero(counts > 1)[:50]:
        seg = lst.t_hit[lst.ray_splits[i]:lst.ray_splits[i + 1]]
        assert np.all(np.diff(seg) >= 0)
    assert np.all((hits.t_hit[occluded] > tmin[occluded]) & (hits.t_hit[occluded] < tmax[occluded]))
    ok, _ = ref.stable_rays(scene.objects, o, d, 1e-9)
    c_ref = ref.count(ref.crossings(scene.objects, o, d), len(o), tmin, tmax)
    np.testing.assert_array_equal(counts[ok], c_ref[ok])


def test_float32_agrees_with_float64(cd, rng):
    scene = pyrt.Scene()
    for k, kind in enumerate(["sphere", "box", "cone"]):
        scene._objects.extend(single(kind, pyrt.math.translate([3 * k, 0, 0])).objects)
    o, d = random_rays(rng, 5000, size=3)
    h32 = scene.cast_rays(origins=o, directions=d, dtype=np.float32, device=cd)
    h64 = scene.cast_rays(origins=o, directions=d, dtype=np.float64, device=cd)
    same = h32.geometry_ids == h64.geometry_ids
    assert same.mean() > 0.999
    both = same & h64.hit
    np.testing.assert_allclose(h32.t_hit[both], h64.t_hit[both], rtol=2e-5)


def test_results_do_not_depend_on_chunk_size(cd, rng):
    scene = single("cone", TRANSFORM)
    o, d = random_rays(rng, 1000)
    full = scene.cast_rays(origins=o, directions=d, device=cd)
    lst_full = scene.list_intersections(origins=o, directions=d, device=cd)
    for chunk in (1, 7, 64, 999):
        part = scene.cast_rays(origins=o, directions=d, device=cd, chunk_size=chunk)
        for key in full:
            np.testing.assert_array_equal(part[key], full[key])
        lst = scene.list_intersections(origins=o, directions=d, device=cd, chunk_size=chunk)
        for key in lst_full:
            np.testing.assert_array_equal(lst[key], lst_full[key])


def test_rays_6_and_broadcast_origin_and_leading_shape(cd, rng):
    scene = single("sphere")
    d = rng.normal(size=(4, 5, 3))
    o = np.array([0.0, 0.0, -5.0])
    a = scene.cast_rays(origins=o, directions=d, device=cd)
    rays = np.concatenate([np.broadcast_to(o, d.shape), d], axis=-1)
    b = scene.cast_rays(rays, device=cd)
    c = scene.cast_rays(np.asfortranarray(rays.astype(np.float64)), device=cd)
    assert a.t_hit.shape == (4, 5) and a.primitive_normals.shape == (4, 5, 3)
    assert a.primitive_uvs.shape == (4, 5, 2)
    for key in a:
        np.testing.assert_array_equal(a[key], b[key])
        np.testing.assert_array_equal(a[key], c[key])


def test_hits_is_read_only_mapping(cd):
    h = single("sphere").cast_rays(origins=[0, 0, -5], directions=[[0, 0, 1]], device=cd)
    assert set(h) == {"t_hit", "hit", "geometry_ids", "primitive_ids", "primitive_uvs",
                      "primitive_normals", "front_face"}
    assert h["t_hit"] is h.t_hit
    with pytest.raises(ValueError):
        h.t_hit[0] = 1
    with pytest.raises(AttributeError):
        h.t_hit = 3


def test_analytic_sphere_box_plane_values(cd, dtype):
    s = pyrt.Scene()
    s.add_sphere([0, 0, 10], 2)
    s.add_box([-1, -1, 20], [1, 1, 22])
    s.add_plane([0, 2, 0], -3)  # normalised: y = -3 (POV-Ray)
    o = np.zeros((3, 3))
    d = np.array([[0, 0, 2], [0.0, 0, 1], [0, -1, 0]])
    s2 = pyrt.Scene()
    s2._objects = s._objects[1:]
    h = s.cast_rays(origins=o, directions=d, dtype=dtype, device=cd)
    np.testing.assert_allclose(h.t_hit, [4, 8, 3])  # units of |d|
    np.testing.assert_array_equal(h.geometry_ids, [0, 0, 2])
    np.testing.assert_allclose(h.primitive_normals, [[0, 0, -1], [0, 0, -1], [0, 1, 0]])
    assert list(h.front_face) == [True, True, True]
    hb = s2.cast_rays(origins=o[:1], directions=d[1:2], dtype=dtype, device=cd)
    assert hb.t_hit[0] == 20 and hb.primitive_ids[0] == 4  # the −z face


def test_origin_inside_hits_from_inside(cd, dtype):
    s = pyrt.Scene()
    s.add_sphere([0, 0, 0], 1)
    h = s.cast_rays(origins=[0, 0, 0], directions=[[0, 0, 1], [1, 0, 0]], dtype=dtype, device=cd)
    np.testing.assert_allclose(h.t_hit, [1, 1])
    assert not h.front_face.any()  # the outward normal faces along the ray


def test_window_boundaries_are_open(cd):
    s = pyrt.Scene()
    s.add_plane([0, 0, 1], 5)
    kw = dict(origins=[0, 0, 0], directions=[[0, 0, 1]], device=cd)
    assert s.cast_rays(**kw, tmax=5.0).t_hit[0] == np.inf
    assert s.cast_rays(**kw, tmin=5.0).t_hit[0] == np.inf
    assert s.cast_rays(**kw, tmax=5.0001).t_hit[0] == 5
    assert not s.test_occlusions(**kw, tmax=5.0)[0]


def test_bad_rays_miss(cd):
    # a non-finite component anywhere, or a zero direction: no hit; a huge finite origin and a
    # tiny non-zero direction are ordinary rays (float32 squares |d|: 1e-15, not 1e-20)
    o = np.array([[0, 0, -5], [np.nan, 0, -5], [0, 0, -5], [0, 0, np.inf], [0, -np.inf, -5],
                  [0, 0, -5], [0, 0, -5], [0, 0, -5], [0, 0, -1e30], [0, 0, -5]], float)
    d = np.array([[0, 0, 1], [0, 0, 1], [0, 0, 0], [0, 0, 1], [0, 0, 1], [0, np.nan, 1],
                  [np.inf, 0, 1], [0, 0, -np.inf], [0, 0, 1], [0, 0, 1e-15]], float)
    expected = [True, False, False, False, False, False, False, False, True, True]
    for kind in ("sphere", "box", "torus", "triangle", "mesh"):
        s = single(kind)
        for dt in (np.float32, np.float64):
            h = s.cast_rays(origins=o, directions=d, dtype=dt, device=cd)
            assert list(h.hit) == expected, (kind, dt)
            assert list(s.test_occlusions(origins=o, directions=d, dtype=dt, device=cd)) == \
                expected, (kind, dt)
            if kind == "sphere":
                assert list(s.count_intersections(origins=o, directions=d, dtype=dt,
                                                  device=cd)) == [2 * e for e in expected]


def assert_scaled_rays_hit_as_unit_rays(s, o, d, dt, k, cd, atol=0.0):
    """Rays o + t·(k·d) against the same rays with d: the same hits and ids, t scaled by 1/k
    (t is in units of |d|)."""
    unit = s.cast_rays(origins=o, directions=d, dtype=dt, device=cd)
    scaled = s.cast_rays(origins=o, directions=d * k, dtype=dt, device=cd)
    assert list(scaled.hit) == list(unit.hit), (dt, k)
    np.testing.assert_array_equal(scaled.geometry_ids, unit.geometry_ids)
    np.testing.assert_array_equal(scaled.primitive_ids, unit.primitive_ids)
    np.testing.assert_allclose(scaled.t_hit[unit.hit].astype(float) * k, unit.t_hit[unit.hit],
                               rtol=1e-6, atol=atol)
    return unit


@pytest.mark.parametrize("kind", ["sphere", "box", "torus", "cylinder", "triangle", "mesh"])
def test_short_and_long_directions_give_the_unit_rays_hits(kind, cd):
    # t is in units of |d|: scaling d by a power of ten scales t inversely, across the range
    # the README promises (float32 1e-18..1e18, float64 1e-140..1e140). Axis-parallel rays:
    # the mesh walk's slab inverse of a zero component once capped at 1e30 made rays of length
    # 1e-30 miss every face.
    s = single(kind)
    o = np.array([[0.05, -0.02, -5.0], [0.0, 0.0, -5.0], [-5.0, 0.0, 0.02]])
    d = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    for dt, scales in ((np.float32, (1e-18, 1e18)), (np.float64, (1e-30, 1e-140, 1e140))):
        for k in scales:
            unit = assert_scaled_rays_hit_as_unit_rays(s, o, d, dt, k, cd)
            assert unit.hit.all()


def test_short_axis_parallel_rays_in_a_scene_with_a_top_level_bvh(cd):
    # the top-level walk over objects' boxes shares the mesh walk's slab inverse: with it
    # capped at 1e30, this test's 2,000 float64 rays of length 1e-30 lost 452 of their 660
    # hits (the float32 case passed either way)
    rng = np.random.default_rng(3)
    s = pyrt.Scene()
    for _ in range(300):  # pack.TOP_LEVEL_MIN (256) bounded objects or more
        s.add_sphere(rng.uniform(-5, 5, 3), rng.uniform(0.1, 0.5))
    for _ in range(100):
        lo = rng.uniform(-5, 5, 3)
        s.add_box(lo, lo + rng.uniform(0.1, 1, 3))
    n = 2000
    o = rng.uniform(-6, 6, (n, 3))
    d = np.zeros((n, 3))
    d[np.arange(n), rng.integers(0, 3, n)] = rng.choice([-1.0, 1.0], n)
    for dt, k in ((np.float32, 1e-18), (np.float64, 1e-30)):
        # t from a recentred origin: errors of the scene's size (10), not of t's
        unit = assert_scaled_rays_hit_as_unit_rays(s, o, d, dt, k, cd,
                                                   atol=1e-5 if dt == np.float32 else 1e-13)
        assert unit.hit.sum() > n // 5


def test_empty_batch_and_empty_scene(cd):
    h = single("sphere").cast_rays(origins=np.zeros((0, 3)), directions=np.zeros((0, 3)))
    assert h.t_hit.shape == (0,) and h.primitive_normals.shape == (0, 3)
    empty = pyrt.Scene()
    h = empty.cast_rays(origins=[0, 0, 0], directions=[[0, 0, 1]], device=cd)
    assert h.t_hit[0] == np.inf and h.geometry_ids[0] == -1
    lst = empty.list_intersections(origins=[0, 0, 0], directions=[[0, 0, 1]], device=cd)
    assert lst.ray_splits.tolist() == [0, 0]


# --- the chapter-5 ERRATA rows ------------------------------------------------------------

def test_errata_sphere_root_uses_d_dot_oc_not_twice_it(cd):
    s = pyrt.Scene()
    s.add_sphere([0, 0, 5], 1)
    t = s.cast_rays(origins=[0, 0, 0], directions=[[0, 0, 1]], device=cd).t_hit[0]
    oc = np.array([0, 0, -5.0])
    d = np.array([0, 0, 1.0])
    assert t == pytest.approx(-(d @ oc) - np.sqrt((d @ oc) ** 2 - oc @ oc + 1))
    assert t != pytest.approx(-2 * (d @ oc) - np.sqrt((d @ oc) ** 2 - oc @ oc + 1))


def test_errata_plane_sign(cd):
    s = pyrt.Scene()
    s.add_plane([0, 1, 0], 2)
    t = s.cast_rays(origins=[0, 0, 0], directions=[[0, 1, 0]], device=cd).t_hit[0]
    assert t == 2  # ((Pp − O)·n)/(D·n); the printed ((O − Pp)·n)/(D·n) gives −2: behind


def test_errata_box_second_y_slab_and_face_that_set_tnear(cd):
    s = pyrt.Scene()
    s.add_box([-1, 2, -1], [1, 4, 1])
    # enters through the bottom (y = 2): tnear set by the y slab; exits through +x
    h = s.cast_rays(origins=[0, 0, 0], directions=[[0.4, 1, 0]], device=cd)
    assert h.t_hit[0] == pytest.approx(2) and h.primitive_ids[0] == 2
    lst = s.list_intersections(origins=[0, 0, 0], directions=[[0.4, 1, 0]], device=cd)
    np.testing.assert_allclose(lst.t_hit, [2, 2.5])
    assert lst.primitive_ids.tolist() == [2, 1]
    inside = s.cast_rays(origins=[0, 3, 0], directions=[[0, 1, 0]], device=cd)
    assert inside.t_hit[0] == 1 and inside.primitive_ids[0] == 3  # t_far's face from inside


def test_errata_triangle_sign_and_orientation(cd):
    s = pyrt.Scene()
    s.add_triangle([0, 0, 3], [1, 0, 3], [0, 1, 3])
    h = s.cast_rays(origins=[0.2, 0.2, 0], directions=[[0, 0, 1]], device=cd)
    assert h.t_hit[0] == pytest.approx(3, rel=1e-6)  # ((A − O)·n)/(n·D) > 0 in front
    np.testing.assert_allclose(h.primitive_normals[0], [0, 0, 1])  # (B − A) × (C − A)
    np.testing.assert_allclose(h.primitive_uvs[0], [0.2, 0.2], rtol=1e-6)


def test_errata_cone_false_nappe_rejected_at_the_hit_point(cd):
    s = pyrt.Scene()
    s.add_cone([0, 0, 0], 0.0, [0, 1, 0], 1.0, open=True)  # apex at the origin, opening up
    # origin on the false-nappe side of the apex: the notes' origin test would reject the hit
    h = s.cast_rays(origins=[0.5, -1, 0], directions=[[0, 1, 0]], device=cd)
    assert h.t_hit[0] == pytest.approx(1.5)
    # a ray crossing only the false nappe (below the apex) misses
    miss = s.cast_rays(origins=[-5, -0.5, 0], directions=[[1, 0, 0]], device=cd)
    assert not miss.hit[0]


def test_errata_capped_cylinder_off_axis(cd):
    s = pyrt.Scene()
    s.add_cylinder([1, 1, 1], [3, 3, 1], 0.5)  # axis not along a coordinate axis
    va = np.array([1, 1, 0]) / np.sqrt(2)
    # a ray perpendicular to the axis through its midpoint: t = distance − r
    o = np.array([2, 2, 1]) + 4 * np.array([1, -1, 0]) / np.sqrt(2)
    h = s.cast_rays(origins=o, directions=[[-1, 1, 0]], dtype=np.float64, device=cd)
    assert h.t_hit[0] == pytest.approx((4 - 0.5) / np.sqrt(2))
    # along the axis: the base cap, normal −va
    h = s.cast_rays(origins=[0, 0, 1], directions=[[1, 1, 0]], dtype=np.float64, device=cd)
    assert h.t_hit[0] == pytest.approx(1) and h.primitive_ids[0] == 1
    np.testing.assert_allclose(h.primitive_normals[0], -va, atol=1e-12)


# --- watertight meshes --------------------------------------------------------------------

def test_rays_through_shared_edges_and_vertices_never_miss(cd, dtype):
    v, f = octahedron()
    s = pyrt.Scene()
    s.add_mesh(v, f)
    # every vertex and every edge midpoint of the octahedron, from outside
    edges = {tuple(sorted((a, b))) for tri in f for a, b in zip(tri, np.roll(tri, 1))}
    targets = np.concatenate([v, [(v[a] + v[b]) / 2 for a, b in edges]])
    rng = np.random.default_rng(5)
    for _ in range(20):
        # from outside, through the edge or vertex, on toward an interior point: such a ray
        # enters the solid exactly at the shared edge or vertex
        inner = rng.uniform(-0.2, 0.2, size=(len(targets), 3))
        o = targets + rng.uniform(1, 20) * (targets - inner)
        h = s.cast_rays(origins=o, directions=inner - o, dtype=dtype, device=cd)
        assert h.hit.all()
        assert (s.count_intersections(origins=o, directions=inner - o, dtype=dtype, device=cd)
                >= 1).all()
    # from inside, in every direction, always a hit
    d = rng.normal(size=(20000, 3))
    assert s.test_occlusions(origins=[0.01, -0.02, 0.03], directions=d, dtype=dtype,
                             device=cd).all()


# --- bad input ----------------------------------------------------------------------------

@pytest.mark.parametrize(
    ("kwargs", "exc", "match"),
    [
        ({"rays": np.zeros((4, 5))}, ValueError, r"rays must have shape \(\.\.\., 6\)"),
        ({"origins": np.zeros((4, 3))}, ValueError, "both origins and directions"),
        ({"rays": np.zeros((4, 6)), "origins": np.zeros((4, 3))}, ValueError, "not both"),
        ({"origins": np.zeros((4, 3)), "directions": np.zeros((3, 3))}, ValueError,
         "do not broadcast"),
        ({"origins": np.zeros((4, 2)), "directions": np.zeros((4, 3))}, ValueError,
         r"origins must have shape \(\.\.\., 3\)"),
        ({"rays": np.zeros((4, 6)), "tmin": np.zeros(3)}, ValueError, "tmin must be a scalar"),
        ({"rays": np.zeros((4, 6)), "tmax": np.zeros(5)}, ValueError, "tmax must be a scalar"),
        ({"rays": np.zeros((4, 6)), "tmin": np.nan}, ValueError, "tmin is NaN"),
        ({"rays": np.zeros((4, 6)), "tmax": [np.nan]}, ValueError, "tmax is NaN"),
        ({"rays": np.zeros((2, 2, 6)), "tmax": np.full((1, 1), np.nan)}, ValueError,
         "tmax is NaN"),
        ({"rays": np.zeros((4, 6)), "tmin": 2.0, "tmax": 1.0}, ValueError,
         r"tmin \(2\.0\) is greater than tmax \(1\.0\)"),
        ({"rays": np.zeros((4, 6)), "tmin": [5.0], "tmax": 0.0}, ValueError,
         "is greater than tmax"),
        ({"rays": "rays"}, TypeError, "rays must be a numeric array"),
        ({"rays": np.zeros((4, 6), complex)}, TypeError, "rays must hold real numbers"),
        ({"rays": np.zeros((4, 6)), "dtype": np.int32}, TypeError, "dtype must be"),
        ({"rays": np.zeros((4, 6)), "chunk_size": 0}, ValueError, "chunk_size must be"),
        ({"rays": np.zeros((4, 6)), "chunk_size": 2.5}, TypeError, "chunk_size must be"),
    ],
)
def test_bad_query_arguments(kwargs, exc, match, cd):
    s = single("sphere")
    for query in (s.cast_rays, s.test_occlusions, s.count_intersections, s.list_intersections):
        with pytest.raises(exc, match=match):
            query(device=cd, **kwargs)


def test_per_ray_windows_may_be_empty(cd):
    """An array of windows may close some rays' (tmin > tmax, Embree's way to switch a ray
    off): those rays miss, the others get their nearest crossing; only one empty window for
    every ray is refused (above). The sphere of radius 1 at the origin, rays along +z."""
    s = pyrt.Scene()
    s.add_sphere([0, 0, 0], 1.0)
    o = np.column_stack([np.linspace(-0.5, 0.5, 8), np.zeros(8), np.full(8, -5.0)])
    closed = np.arange(8) % 3 == 0
    tmin = np.where(closed, 10.0, 0.0)
    for dtype in (np.float32, np.float64):
        h = s.cast_rays(origins=o, directions=[0, 0, 1], tmin=tmin, tmax=9.0, dtype=dtype,
                        device=cd)
        assert np.all(h.geometry_ids[closed] == -1)
        assert np.all(np.isinf(h.t_hit[closed]))
        expected = 5.0 - np.sqrt(1.0 - o[~closed, 0] ** 2)
        np.testing.assert_allclose(h.t_hit[~closed], expected, rtol=1e-6)


@pytest.mark.parametrize("which", ["tmin", "tmax"])
def test_a_nan_in_an_array_of_windows_makes_its_ray_miss(which, cd):
    """Per-ray windows with NaN entries: those rays miss in every query (as a NaN ray does),
    the others get the answers they get alone (a torus: up to four crossings a ray)."""
    s = pyrt.Scene()
    s.add_torus(1.0, 0.25)
    rng = np.random.default_rng(7)
    o = np.tile([0.1, 0.0, -4.0], (64, 1)) + rng.normal(scale=0.02, size=(64, 3))
    d = np.tile([0.0, 0.0, 1.0], (64, 1)) + rng.normal(scale=0.01, size=(64, 3))
    window = np.full(64, 0.0 if which == "tmin" else np.inf)
    nan = rng.random(64) < 0.3
    window[nan] = np.nan
    kw = {which: window}
    for dtype in (np.float32, np.float64):
        full = s.count_intersections(origins=o, directions=d, dtype=dtype, device=cd)
        assert full[~nan].min() >= 2  # the rays do cross the torus
        hits = s.cast_rays(origins=o, directions=d, dtype=dtype, device=cd, **kw)
        alone = s.cast_rays(origins=o[~nan], directions=d[~nan], dtype=dtype, device=cd)
        assert np.all(hits.geometry_ids[nan] == -1) and np.all(np.isinf(hits.t_hit[nan]))
        np.testing.assert_array_equal(hits.t_hit[~nan], alone.t_hit)
        blocked = s.test_occlusions(origins=o, directions=d, dtype=dtype, device=cd, **kw)
        np.testing.assert_array_equal(blocked, ~nan)
        counts = s.count_intersections(origins=o, directions=d, dtype=dtype, device=cd, **kw)
        np.testing.assert_array_equal(counts, np.where(nan, 0, full))
        every = s.list_intersections(origins=o, directions=d, dtype=dtype, device=cd, **kw)
        np.testing.assert_array_equal(np.diff(every.ray_splits), counts)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda s: s.add_sphere([0, 0, 0], 0), "radius must be > 0"),
        (lambda s: s.add_sphere([0, 0, np.nan], 1), "center must be finite"),
        (lambda s: s.add_sphere([0, 0], 1), r"center must have shape"),
        (lambda s: s.add_plane([0, 0, 0], 1), "normal must be non-zero"),
        (lambda s: s.add_box([0, 0, 0], [1, 0, 1]), "corner1 and corner2 must differ"),
        (lambda s: s.add_cylinder([0, 0, 0], [0, 0, 0], 1), "base and cap must differ"),
        (lambda s: s.add_cylinder([0, 0, 0], [0, 1, 0], -1), "radius must be > 0"),
        (lambda s: s.add_cylinder([0, 0, 0], [0, 1, 0], 1, open="yes"), "open must be True"),
        (lambda s: s.add_cone([0, 0, 0], 0, [0, 1, 0], 0), "must not both be 0"),
        (lambda s: s.add_cone([0, 0, 0], -1, [0, 1, 0], 1), "base_radius must be >= 0"),
        (lambda s: s.add_disc([0, 0, 0], [0, 1, 0], 1, 1), "hole_radius must be smaller"),
        (lambda s: s.add_triangle([0, 0, 0], [1, 1, 1], [2, 2, 2]), "non-zero area"),
        (lambda s: s.add_mesh(np.zeros((3, 3)), [[0, 1, 3]]), r"faces\[0\].*outside"),
        (lambda s: s.add_mesh(np.zeros((3, 3)), [[0.0, 1, 2]]), "faces must be an integer"),
        (lambda s: s.add_mesh(np.zeros((3, 2)), [[0, 1, 2]]), "vertices must have shape"),
        (lambda s: s.add_sphere([0, 0, 0], 1, transform=np.zeros((4, 4))),
         "transform must be affine"),
        (lambda s: s.add_sphere([0, 0, 0], 1, transform=pyrt.math.scale([1, 0, 1])),
         "transform is singular"),
        (lambda s: s.add_sphere([0, 0, 0], 1, name=5), "name must be a string"),
    ],
)
def test_bad_primitive_parameters(call, match):
    s = pyrt.Scene()
    with pytest.raises((ValueError, TypeError), match=match):
        call(s)
    assert len(s) == 0


def test_scene_pickles_without_device_state(cd):
    import pickle

    s = single("cone", TRANSFORM)
    s.cast_rays(origins=[0, 0, -5], directions=[[0, 0, 1]], device=cd)
    s2 = pickle.loads(pickle.dumps(s))
    a = s.cast_rays(origins=[0, 0, -5], directions=[[0, 0, 1]], device=cd)
    b = s2.cast_rays(origins=[0, 0, -5], directions=[[0, 0, 1]], device=cd)
    assert a.t_hit[0] == b.t_hit[0]
    assert s2.add_sphere([0, 0, 0], 1) == 1


def test_the_scene_keeps_its_own_copy_of_what_was_added(cd):
    """A buffer reused for the next add_* call, or changed afterwards, leaves the objects as
    they were added (the argument checks pass float64 arrays through uncopied)."""
    s = pyrt.Scene()
    centre, move = np.zeros(3), np.eye(4)
    for x in (0.0, 10.0, 20.0):
        centre[0] = x
        move[1, 3] = x  # and a transform buffer reused the same way
        s.add_sphere(centre, 1.0, transform=move)
    v = np.array([[0, 0, 5.0], [1, 0, 5], [0, 1, 5]])
    f = np.array([[0, 1, 2]])
    s.add_mesh(v, f)
    v[:] = 100.0
    f[:] = 0
    o = np.array([[0, 0, -5], [10, 10, -5], [20, 20, -5], [0.2, 0.2, 2]])
    d = np.array([[0, 0, 1.0]] * 4)
    h = s.cast_rays(origins=o, directions=d, device=cd)
    np.testing.assert_array_equal(h.geometry_ids, [0, 1, 2, 3])
    np.testing.assert_allclose(h.t_hit, [4, 4, 4, 3], rtol=1e-6)
    assert not s.objects[0].params["center"].flags.writeable


def test_add_spheres_adds_what_add_sphere_adds(cd, rng):
    """add_spheres(centers, radii) is N add_sphere calls: the same packed records, the same
    hits, consecutive ids; one radius for all, one transform for all; bad arrays named."""
    c = rng.uniform(-5, 5, (400, 3))
    r = rng.uniform(0.05, 0.4, 400)
    move = pyrt.math.povray_translate([1, 2, 3])
    one, many = pyrt.Scene(), pyrt.Scene()
    one.add_box([-9, -9, 9], [9, 9, 9.5])
    many.add_box([-9, -9, 9], [9, 9, 9.5])
    for ci, ri, k in zip(c, r, range(400)):
        one.add_sphere(ci, ri, name=f"s{k}", transform=move if k >= 300 else None)
    ids = many.add_spheres(c[:300], r[:300], names=[f"s{k}" for k in range(300)])
    ids2 = many.add_spheres(c[300:], r[300:], transform=move,
                            names=[f"s{k}" for k in range(300, 400)])
    np.testing.assert_array_equal(np.concatenate([ids, ids2]), np.arange(1, 401))
    assert [o.name for o in many.objects] == [o.name for o in one.objects]
    for dt in (np.float32, np.float64):
        a = one._pack(np.dtype(dt), np.dtype(np.float64))
        b = many._pack(np.dtype(dt), np.dtype(np.float64))
        np.testing.assert_array_equal(a.obj_r, b.obj_r)
        np.testing.assert_array_equal(a.obj_i, b.obj_i)
    o = rng.uniform(-6, 6, (5000, 3))
    d = rng.normal(size=(5000, 3))
    ha = one.cast_rays(origins=o, directions=d, device=cd)
    hb = many.cast_rays(origins=o, directions=d, device=cd)
    for key in ha:
        np.testing.assert_array_equal(ha[key], hb[key], err_msg=key)
    assert 0.05 < ha.hit.mean() < 0.95
    same = pyrt.Scene()
    same.add_spheres(c[:3], 0.5)
    assert [ob.params["radius"] for ob in same.objects] == [0.5] * 3
    assert len(pyrt.Scene().add_spheres(np.zeros((0, 3)), 1.0)) == 0
    with pytest.raises(ValueError, match="centers must have shape"):
        pyrt.Scene().add_spheres(c[0], 1.0)
    with pytest.raises(ValueError, match="radii must be one radius or 3"):
        pyrt.Scene().add_spheres(c[:3], [1.0, 2.0])
    with pytest.raises(ValueError, match="radii must be > 0, got -1.0 at index 1"):
        pyrt.Scene().add_spheres(c[:3], [1.0, -1.0, 2.0])
    with pytest.raises(ValueError, match="radii must be finite"):
        pyrt.Scene().add_spheres(c[:3], np.nan)
    with pytest.raises(ValueError, match="names must be None or 3 strings"):
        pyrt.Scene().add_spheres(c[:3], 1.0, names=["a"])
    with pytest.raises(TypeError, match=r"names\[1\]: name must be a string"):
        pyrt.Scene().add_spheres(c[:3], 1.0, names=["a", 2, "c"])


def test_plane_uv_is_measured_in_object_space_under_a_transform(dtype, cd):
    """The plane is met in world space (plane.cl); its uv must still be the hit point's object-
    space coordinates along the plane's fixed frame (u = N̂ × x̂ normalised, v = N̂ × u)."""
    m = pm.povray_transform([{"rotate": [20, 30, 0]}, {"translate": [1, 2, 3]}])
    scene = pyrt.Scene()
    scene.add_plane([0, 1, 0], 0.5, transform=m)
    o = np.array([[0.3, 8, 0.1], [1, 9, -2]])
    d = np.array([[0.1, -1, 0.2], [-0.2, -1, 0.1]])
    hits = scene.cast_rays(origins=o, directions=d, dtype=dtype, device=cd)
    p = o + hits.t_hit[:, None].astype(float) * d
    inv = np.linalg.inv(m)
    p_obj = p @ inv[:3, :3].T + inv[:3, 3]
    u = np.cross([0, 1, 0], [1, 0, 0])
    v = np.cross([0, 1, 0], u)
    np.testing.assert_allclose(hits.primitive_uvs, np.stack([p_obj @ u, p_obj @ v], axis=1),
                               rtol=1e-5 if dtype == np.float32 else 1e-12, atol=1e-6)


# Grazing rays from 50 sizes away: a ray passing inside a silhouette by a relative δ must hit,
# outside by δ must miss (δ = 1e-4 in float32, 1e-10 in float64, well above each precision's
# rounding of the far origin after the kernels move it next to the object).
GRAZE = {
    # kind: (add, origin(offset), direction): the ray is inside for offset < 0
    "sphere": (lambda s: s.add_sphere([0.1, -0.2, 0.3], 1.0),
               lambda e: [-49.9, -0.2 + 1.0 + e, 0.3], [1.0, 0, 0]),
    "cylinder": (lambda s: s.add_cylinder([0, -1, 0], [0, 1, 0], 0.6),
                 lambda e: [-50.0, 0.0, 0.6 + 0.6 * e], [1.0, 0, 0]),
    "cone": (lambda s: s.add_cone([0, -1, 0], 1.0, [0, 1, 0], 0.3),
             lambda e: [-50.0, 0.0, 0.65 + 0.65 * e], [1.0, 0, 0]),
    "box": (lambda s: s.add_box([-1, -1, -1], [1, 1, 1]),
            lambda e: [-50.0, 1.0 + e, 0.2], [1.0, 0, 0]),
    "disc": (lambda s: s.add_disc([0, 0, 0], [0, 1, 0], 1.0),
             lambda e: [1.0 + e, 50.0, 0.0], [0, -1.0, 0]),
    "torus": (lambda s: s.add_torus(1.0, 0.25),
              lambda e: [-50.0, 0.0, 1.25 + 1.25 * e], [1.0, 0, 0]),
}


@pytest.mark.parametrize("kind", sorted(GRAZE))
def test_grazing_rays_hit_just_inside_and_miss_just_outside(kind, dtype, cd):
    add, origin, direction = GRAZE[kind]
    scene = pyrt.Scene()
    add(scene)
    delta = 1e-4 if dtype == np.float32 else 1e-10
    o = np.array([origin(-delta), origin(delta), origin(-10 * delta), origin(10 * delta)])
    d = np.array([direction] * 4)
    hits = scene.cast_rays(origins=o, directions=d, dtype=dtype, device=cd)
    assert list(hits.hit) == [True, False, True, False]
    t_ref, _, _, _ = ref.closest(ref.crossings(scene.objects, o, d), 4)
    # the crossing of a grazing ray is ill-conditioned (√δ): compare loosely, but it must be
    # the same crossing
    np.testing.assert_allclose(hits.t_hit[[0, 2]], t_ref[[0, 2]], rtol=1e-3)


@pytest.mark.parametrize("kind", ["sphere", "box", "mesh", "torus"])
def test_cast_rays_without_the_surface_gives_the_same_t_and_ids(kind, dtype, cd, rng):
    scene = single(kind, TRANSFORM)
    o, d = random_rays(rng, 2000, near=2.0, far=20)
    full = scene.cast_rays(origins=o, directions=d, dtype=dtype, device=cd)
    lean = scene.cast_rays(origins=o, directions=d, dtype=dtype, device=cd, surface=False)
    assert set(lean) == {"t_hit", "hit", "geometry_ids", "primitive_ids"}
    for key in lean:
        np.testing.assert_array_equal(lean[key], full[key])
    with pytest.raises(KeyError, match="surface=False"):
        lean["primitive_normals"]
    with pytest.raises(AttributeError, match="surface=False"):
        lean.front_face
    with pytest.raises(TypeError, match="surface"):
        scene.cast_rays(origins=o, directions=d, surface="no")


def test_sphere_uv_follows_the_documented_angles(dtype, rng):
    """u = atan2(x, z)/2π in [0, 1), v = acos(y/r)/π of the hit point relative to the centre
    (sphere.cl), against numpy's own functions on the float64 hit point."""
    c, r = np.array([0.3, -0.2, 0.5]), 1.7
    s = pyrt.Scene()
    s.add_sphere(c, r)
    o = rng.normal(size=(3000, 3)) * 10
    d = c + rng.normal(size=(3000, 3)) * 0.8 - o
    h = s.cast_rays(origins=o, directions=d, dtype=dtype)
    assert h.hit.mean() > 0.5
    p = (o + h.t_hit[:, None].astype(float) * d)[h.hit] - c
    u = np.mod(np.arctan2(p[:, 0], p[:, 2]) / (2 * np.pi), 1.0)
    v = np.arccos(np.clip(p[:, 1] / np.linalg.norm(p, axis=1), -1, 1)) / np.pi
    got = h.primitive_uvs[h.hit].astype(float)
    tol = 2e-6 if dtype == np.float32 else 1e-12
    du = np.abs(got[:, 0] - u)
    du = np.minimum(du, 1 - du)  # the seam at u = 0 ≡ 1
    assert du.max() <= tol and np.abs(got[:, 1] - v).max() <= tol
    assert np.all((got[:, 0] >= 0) & (got[:, 0] < 1))
