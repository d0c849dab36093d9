"""Scenes far from the world origin (UTM or geodetic coordinates): traced relative to their
own centre (Scene.world_shift), so that a float32 query keeps its digits for the scene's size.

The main check is exact: a scene near the origin and the same scene moved by a large vector C
(every coordinate a multiple of 2^-20, so that adding C is exact in float64), shot by the same
rays moved by C, give the same answers bit for bit, in both precisions and every query. Before
world_shift, the moved scene's float32 answers were off by up to 0.6 m (a 10 m mesh at 1e6 m,
benchmarks/far_origin.py), with faces and hit/miss changed."""

from __future__ import annotations

import numpy as np
import pytest
from test_bvh import icosphere

import pyrt
import pyrt.math as pm
from pyrt import pack
from pyrt import reference as ref

C = np.array([2.0 ** 20, -(2.0 ** 19), 3 * 2.0 ** 18])  # about 1e6 from the origin
GRID = 2.0 ** -20


def dyadic(x):
    """x rounded to the grid: such numbers plus C are exact in float64."""
    return np.round(np.asarray(x, float) / GRID) * GRID


def build(offset: np.ndarray) -> pyrt.Scene:
    """Every kind of object within about 10 of ``offset``, centred on it (the bounds' centre
    within 4 of it, so that world_shift rounds to ``offset`` itself when that is C)."""
    at = lambda p: np.asarray(p, float) + offset  # noqa: E731
    s = pyrt.Scene()
    s.add_sphere(at([-6, 0, 0]), 2)
    s.add_box(at([4, -2, -2]), at([7, 1, 2]))
    s.add_cylinder(at([0, -7, 0]), at([0, -3, 1]), 1.5)
    s.add_cone(at([-2, 4, 0]), 2, at([-2, 7, 1]), 0.5)
    s.add_cone(at([3, 4, 0]), 1.5, at([4, 7, 0]), 0.0)  # pointed
    s.add_disc(at([0, 0, 6]), [0, 1, 0], 2.5, hole_radius=0.5)
    s.add_triangle(at([-8, -6, -3]), at([-4, -5, -3]), at([-6, -3, -2]))
    s.add_torus(2.0, 0.5, transform=pm.povray_translate(at([0, 0, -6])))
    v, f = icosphere(2)
    mesh = s.add_mesh(dyadic(v * 2) + offset, f)
    s.add_instance(mesh, pm.povray_translate([0, 0, 9]))
    s.add_plane([0, 1, 0], -9 + offset[1])
    s.add_infinite_cylinder(at([9, 0, 0]), [0, 1, 0], 0.75)
    s.add_infinite_cone(at([-9, 9, 0]), [0, -1, 0.0], 20)
    return s


def rays(n: int, seed: int = 5, spread: float = 9.0):
    """Origins 40 from the origin, aimed at points within ``spread`` of it."""
    rng = np.random.default_rng(seed)
    u = rng.normal(size=(n, 3))
    o = dyadic(u / np.linalg.norm(u, axis=1)[:, None] * 40)
    d = rng.uniform(-spread, spread, (n, 3)) - o
    return o, d


def test_world_shift_only_far_from_the_origin():
    near, far = build(np.zeros(3)), build(C)
    assert near.world_shift() is None
    np.testing.assert_array_equal(far.world_shift(), C)
    # 8 extents away is near: packed as it is, bit for bit
    s = build(np.array([64.0, 0, 0]))
    assert s.world_shift() is None
    a = s._pack(np.dtype(np.float32), np.dtype(np.float64), recentre=True)
    b = s._pack(np.dtype(np.float32), np.dtype(np.float64), recentre=False)
    for x, y in zip((a.obj_i, a.obj_r, a.tri_r, a.bvh, a.top), (b.obj_i, b.obj_r, b.tri_r,
                                                                 b.bvh, b.top)):
        np.testing.assert_array_equal(x, y)
    assert build(np.array([1e3, 0, 0])).world_shift() is not None
    empty = pyrt.Scene()
    empty.add_plane([0, 1, 0], 1e6)  # only unbounded objects: nothing to centre on
    assert empty.world_shift() is None


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_far_scene_answers_as_at_the_origin(dtype):
    near, far = build(np.zeros(3)), build(C)
    o, d = rays(3000)
    a = near.cast_rays(origins=o, directions=d, dtype=dtype)
    b = far.cast_rays(origins=o + C, directions=d, dtype=dtype)
    assert a.hit.sum() > 2000 and len(np.unique(a.geometry_ids)) == 14  # every object, a miss
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    rays6 = np.concatenate([o + C, d], axis=1)  # the (N, 6) layout
    np.testing.assert_array_equal(far.test_occlusions(rays6, tmax=1.0, dtype=dtype),
                                  near.test_occlusions(origins=o, directions=d, tmax=1.0,
                                                       dtype=dtype))
    np.testing.assert_array_equal(far.count_intersections(rays6, dtype=dtype),
                                  near.count_intersections(origins=o, directions=d,
                                                           dtype=dtype))
    la = near.list_intersections(origins=o[:300], directions=d[:300], dtype=dtype)
    lb = far.list_intersections(rays6[:300], dtype=dtype)
    for key in la:
        np.testing.assert_array_equal(la[key], lb[key], err_msg=key)


def test_far_float32_inputs_and_one_origin():
    """float32 arrays (already rounded by the user) and a broadcast origin are moved too."""
    far = build(C)
    o, d = rays(500)
    o32 = (o + C).astype(np.float32)
    a = far.cast_rays(origins=o32, directions=d, surface=False)
    b = far.cast_rays(origins=o32.astype(np.float64), directions=d, surface=False)
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    one = far.cast_rays(origins=o[0] + C, directions=d, surface=False)
    near = build(np.zeros(3)).cast_rays(origins=o[0], directions=d, surface=False)
    np.testing.assert_array_equal(one.t_hit, near.t_hit)


def test_far_spheres_top_level_bvh():
    """300 spheres (a top-level BVH over their shifted bounds) and a mesh, moved by C."""
    rng = np.random.default_rng(2)
    centres = dyadic(rng.uniform(-10, 10, (300, 3)))
    radii = dyadic(rng.uniform(0.2, 0.8, 300))
    v, f = icosphere(1)

    def scene(offset):
        s = pyrt.Scene()
        s.add_spheres(centres + offset, radii)
        s.add_mesh(dyadic(v) + offset, f)
        return s
    near, far = scene(np.zeros(3)), scene(C)
    assert int(far._pack(np.dtype(np.float32), np.dtype(np.float64)).top[0]) >= 0
    o, d = rays(4000, seed=8)
    for dtype in (np.float32, np.float64):
        a = near.cast_rays(origins=o, directions=d, dtype=dtype)
        b = far.cast_rays(origins=o + C, directions=d, dtype=dtype)
        for key in a:
            np.testing.assert_array_equal(a[key], b[key], err_msg=key)


def test_far_rotated_objects_against_the_reference():
    """Rotated shapes and meshes at 1e6, float32, against pyrt.reference (float64 / long
    double, another method) on the same scene at the origin: within float32's error for the
    scene's own size. Before world_shift the float32 query rounded these rays' origins to
    1/16 and the mesh's vertices to 1/8."""
    off = np.array([7.1e5, -2.3e5, 6.4e5])

    def scene(offset):
        s = pyrt.Scene()
        place = lambda p, r: pm.povray_translate(np.asarray(p) + offset) @ pm.povray_rotate(r)  # noqa: E731,E501
        s.add_box([-1, -2, -1], [1, 2, 1], transform=place([4, 0, 0], [20, 30, 40]))
        s.add_cylinder([0, -2, 0], [0, 2, 0], 1, transform=place([-4, 0, 0], [50, 0, 10]))
        s.add_cone([0, -2, 0], 1.5, [0, 2, 0], 0.3, transform=place([0, 4, 0], [0, 0, 70]))
        s.add_torus(2, 0.4, transform=place([0, -4, 0], [60, 20, 0]))
        v, f = icosphere(2)
        s.add_mesh(v * 2, f, transform=place([0, 0, 4], [10, 80, 30]))
        s.add_mesh(v * 1.5 + offset + [0, 0, -4], f)
        return s
    near, far = scene(np.zeros(3)), scene(off)
    o, d = rays(3000, seed=11, spread=5.0)
    stable, (t_ref, g_ref, _, n_ref) = ref.stable_rays(near.objects, o, d, rel=1e-5)
    h = far.cast_rays(origins=o + off, directions=d)
    assert stable.sum() > 2500 and np.isfinite(t_ref[stable]).sum() > 1000
    np.testing.assert_array_equal(h.geometry_ids[stable], g_ref[stable])
    hit = stable & np.isfinite(t_ref)
    err = np.abs(h.t_hit[hit] - t_ref[hit]) / t_ref[hit]
    assert err.max() < 2e-5, err.max()
    assert np.quantile(err, 0.999) < 2e-6
    cos = np.einsum("ij,ij->i", h.primitive_normals[hit], n_ref[hit])
    assert cos.min() > 1 - 1e-9 * 1e3  # within ~1.4e-3 rad at worst (thin torus, float32)


def test_far_scene_changes_rebuild():
    """Adding an object moves the centre: the answers are those of the scene built at once."""
    s = build(C)
    o, d = rays(800, seed=3)
    s.cast_rays(origins=o + C, directions=d)
    s.add_sphere(C + [30, 30, 30], 5)  # the bounds' centre moves
    whole = build(C)
    whole.add_sphere(C + [30, 30, 30], 5)
    assert not np.array_equal(s.world_shift(), C)
    a = s.cast_rays(origins=o + C, directions=d)
    b = whole.cast_rays(origins=o + C, directions=d)
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    fresh = pack.pack(whole.objects, np.dtype(np.float32), np.dtype(np.float64),
                      recentre=True)
    np.testing.assert_array_equal(fresh.shift, whole.world_shift())


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_mesh_far_from_its_own_origin(dtype):
    """A mesh whose vertices lie 1e6 out, brought to the world's origin by its transform (the
    scene itself is not shifted), answers as the same mesh given at the origin: its faces are
    stored relative to their own centre (before, float32 rounded its vertices to 1/16)."""
    v, f = icosphere(3)
    v = dyadic(v * 3)
    plain, moved = pyrt.Scene(), pyrt.Scene()
    plain.add_mesh(v, f, transform=pm.povray_translate([0.0, 0, 0]))
    mesh = moved.add_mesh(v + C, f, transform=pm.povray_translate(-C))
    plain.add_instance(0, pm.povray_translate([0, 0, 8.0]))
    moved.add_instance(mesh, pm.povray_translate(-C + [0, 0, 8.0]))
    assert moved.world_shift() is None
    o, d = rays(3000, seed=9, spread=4.0)
    a = plain.cast_rays(origins=o, directions=d, dtype=dtype)
    b = moved.cast_rays(origins=o, directions=d, dtype=dtype)
    assert a.hit.sum() > 1000
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


def far_scene_text(offset) -> str:
    """A scene file of every kind of object, every coordinate dyadic, moved by ``offset``."""
    def at(*p):
        return "[" + ", ".join(repr(float(a + b)) for a, b in zip(p, offset)) + "]"
    return f"""
[camera]
location = {at(0, 2, -8)}
look_at = {at(0, 0.5, 0)}
angle = 50
[render]
width = 96
height = 72
max_trace_level = 4
[[light]]
location = {at(5, 8, -6)}
[[light]]
location = {at(-6, 4, -2)}
color = [0.4, 0.4, 0.5]
[[object]]
type = "plane"
normal = [0, 1, 0]
distance = {float(offset[1])!r}
finish = {{ reflection = 0.25 }}
[[object]]
type = "sphere"
center = {at(0, 1, 0)}
radius = 1
finish = {{ phong = 0.8, reflection = 0.3 }}
[[object]]
type = "box"
corner1 = {at(-3.5, 0, -0.5)}
corner2 = {at(-2.5, 1, 0.5)}
[[object]]
type = "cylinder"
base = {at(2.5, 0, 0)}
cap = {at(2.5, 2, 0)}
radius = 0.25
[[object]]
type = "cone"
base = {at(1, 0, -2)}
base_radius = 0.5
cap = {at(1, 1.5, -2)}
cap_radius = 0
[[object]]
type = "disc"
center = {at(-1.5, 0.015625, -2)}
normal = [0, 1, 0]
radius = 0.75
hole_radius = 0.25
[[object]]
type = "torus"
major_radius = 0.75
minor_radius = 0.25
transform = [ {{ translate = {at(-1, 1, 2)} }} ]
[[object]]
type = "triangle"
a = {at(2, 0, 2)}
b = {at(3.5, 0, 2.5)}
c = {at(2.5, 2, 3)}
[[object]]
type = "mesh"
vertices = [{at(-0.5, 0, -0.5)}, {at(0.5, 0, -0.5)}, {at(0.5, 0, 0.5)}, {at(-0.5, 0, 0.5)}, {at(0, 1, 0)}]
faces = [[0, 4, 1], [1, 4, 2], [2, 4, 3], [3, 4, 0], [0, 1, 2], [0, 2, 3]]
transform = [ {{ translate = [-4.0, 0, 3.0] }} ]
"""


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_far_scene_renders_as_at_the_origin(dtype):
    """pyrt render of a scene file moved 1e6 out: the camera and the lights move with the
    scene's world_shift, and the image is the one at the origin, bit for bit (before, the
    float32 render rounded the camera to 1/16)."""
    from pyrt.scenefile import parse_scene

    near = pyrt.render(parse_scene(far_scene_text(np.zeros(3))), dtype=dtype)
    far_desc = parse_scene(far_scene_text(C))
    np.testing.assert_array_equal(far_desc.build().world_shift(), C)
    far = pyrt.render(far_desc, dtype=dtype)
    assert len(np.unique(near.geometry_id)) == 10  # every object and the background
    for key in ("beauty", "alpha", "distance", "normal", "geometry_id", "primitive_id"):
        np.testing.assert_array_equal(getattr(near, key), getattr(far, key), err_msg=key)


def test_far_scene_in_the_one_lane_build(monkeypatch):
    """The GPUs' one-ray-per-work-item build (queries.lanes patched to 1) moves the origins as
    the packet build does: the far scene's answers are the near scene's, both precisions,
    float32 origins (moved by the kernel) and float64 ones (by the host for float32)."""
    import pyrt.queries as queries

    monkeypatch.setattr(queries, "lanes", lambda cd, precision="float32": 1)
    near, far = build(np.zeros(3)), build(C)
    o, d = rays(1500, seed=12)
    for dtype in (np.float32, np.float64):
        a = near.cast_rays(origins=o, directions=d, dtype=dtype)
        for origins in (o + C, (o + C).astype(np.float32)):
            if origins.dtype == np.float32:  # compare like with like: the same rounded rays
                a = near.cast_rays(origins=(origins.astype(np.float64) - C), directions=d,
                                   dtype=dtype)
            b = far.cast_rays(origins=origins, directions=d, dtype=dtype)
            for key in a:
                np.testing.assert_array_equal(a[key], b[key], err_msg=key)
