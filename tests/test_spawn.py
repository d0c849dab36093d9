"""pyrt.offset_ray_origins: rays leaving a surface do not find it again at t ≈ 0.

Each case casts camera-like rays at one object, takes the hit points o + t·d (float64, from the
query's t) and the normals, and starts new rays there in random directions: leaving a convex
object they must meet nothing (started at the bare points, a share of them meet the surface
they start on: the control), entering it they must cross its far side, not the near one."""

from __future__ import annotations

import numpy as np
import pytest
from test_bvh import icosphere

import pyrt
import pyrt.math as pm

OFFSET = np.array([1024.0, -512.0, 768.0])


def scene_of(kind: str, at: np.ndarray) -> pyrt.Scene:
    s = pyrt.Scene()
    if kind == "sphere":
        s.add_sphere(at, 1.0)
    elif kind == "box":
        s.add_box(at - [1, 0.5, 0.8], at + [1, 0.5, 0.8])
    elif kind == "mesh":
        v, f = icosphere(3)
        s.add_mesh(v + at, f)
    elif kind == "torus":
        s.add_torus(1.0, 0.3, transform=pm.povray_translate(at) @ pm.povray_rotate([30, 0, 10]))
    return s


def first_hits(scene, at, dtype, far: float, n: int = 4000, seed: int = 1):
    """(points, normals, distances, primitive ids) of rays from `far` away that hit, the
    points o + t·d."""
    rng = np.random.default_rng(seed)
    u = rng.normal(size=(n, 3))
    o = at + u / np.linalg.norm(u, axis=1)[:, None] * far
    d = at + rng.uniform(-1, 1, (n, 3)) - o
    h = scene.cast_rays(origins=o, directions=d, dtype=dtype)
    t = h.t_hit.astype(np.float64)[h.hit]
    p = o[h.hit] + t[:, None] * d[h.hit]
    dist = t * np.linalg.norm(d[h.hit], axis=1)
    return p, h.primitive_normals[h.hit].astype(np.float64), dist, h.primitive_ids[h.hit]


def directions_about(normals, sign: float, seed: int = 2):
    """Random unit directions on the normals' side (sign +1) or against them (−1), at least
    0.1 away from the tangent plane."""
    rng = np.random.default_rng(seed)
    w = rng.normal(size=normals.shape)
    w /= np.linalg.norm(w, axis=1)[:, None]
    c = np.sum(w * normals, axis=1)
    w = np.where((np.abs(c) < 0.1)[:, None], w + 0.3 * np.sign(c + 1e-300)[:, None] * normals, w)
    c = np.sum(w * normals, axis=1)
    return w * np.where(c * sign < 0, -1.0, 1.0)[:, None]


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("kind", ["sphere", "box", "mesh"])
@pytest.mark.parametrize("where", ["origin", "far"])
def test_leaving_a_convex_object_meets_nothing(kind, dtype, where):
    at = np.zeros(3) if where == "origin" else OFFSET
    s = scene_of(kind, at)
    far = 50.0 if where == "origin" else 1000.0
    p, n, dist, part = first_hits(s, at, dtype, far)
    assert len(p) > 1000
    out = directions_about(n, +1)
    o = pyrt.offset_ray_origins(p, n, out, distances=dist, dtype=dtype, scene=s)
    assert not s.test_occlusions(origins=o, directions=out, dtype=dtype).any()
    # the offsets are as small as documented: eps·(256·max|p − shift| + 16·distance + 4),
    # the far scene's points measured from its world_shift
    moved = np.linalg.norm(o - p, axis=1)
    eps = float(np.finfo(dtype).eps)
    shift = s.world_shift()
    assert (shift is None) == (where == "origin")
    local = p if shift is None else p - shift
    bound = eps * (256 * np.abs(local).max(axis=1) + 16 * dist + 4)
    # (measured from the rounded sum p + δ·n: a few units of p off in float64)
    slack = 0.01 * bound + 4 * 2.0 ** -52 * np.abs(p).max(axis=1)
    assert np.all(np.abs(moved - bound) <= slack)
    # entering: the far side, never the near one again (a box's or a mesh's other faces,
    # which may be close by near an edge; a sphere's chord, at least 0.2 here)
    into = directions_about(n, -1)
    o_in = pyrt.offset_ray_origins(p, n, into, distances=dist, dtype=dtype, scene=s)
    h = s.cast_rays(origins=o_in, directions=into, dtype=dtype)
    assert h.hit.all()
    if kind == "sphere":
        assert h.t_hit.min() > 0.19
    else:
        assert not np.any(h.primitive_ids == part)


@pytest.mark.parametrize("kind", ["sphere", "box", "mesh", "torus"])
def test_bare_points_meet_their_own_surface(kind):
    """The control: float32 rays started at the hit points themselves, leaving the surface,
    do meet it again at t near 0 (so the test above can fail), and the offset ends that."""
    at = OFFSET if kind != "torus" else np.zeros(3)
    s = scene_of(kind, at)
    p, n, dist, _ = first_hits(s, at, np.float32, 1000.0)
    out = directions_about(n, +1)
    h = s.cast_rays(origins=p, directions=out, tmax=1e-2)
    assert h.hit.sum() > 0.05 * len(p)
    o = pyrt.offset_ray_origins(p, n, out, distances=dist, scene=s)
    assert not s.test_occlusions(origins=o, directions=out, tmax=1e-2).any()


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_torus_rays_leave_without_a_self_hit(dtype):
    """A torus is not convex: rays leaving it may cross it again, but never at t ≈ 0."""
    s = scene_of("torus", np.zeros(3))
    p, n, dist, _ = first_hits(s, np.zeros(3), dtype, 50.0)
    out = directions_about(n, +1)
    o = pyrt.offset_ray_origins(p, n, out, distances=dist, dtype=dtype)
    h = s.cast_rays(origins=o, directions=out, dtype=dtype)
    assert h.hit.any() and h.t_hit[h.hit].min() > 1e-3


def test_misses_and_bad_input():
    s = scene_of("sphere", np.zeros(3))
    o = np.array([[0, 0, -5.0], [0, 3, -5.0]])
    d = np.array([[0, 0, 1.0], [0, 0, 1.0]])
    h = s.cast_rays(origins=o, directions=d)
    with np.errstate(invalid="ignore"):
        p = o + h.t_hit[:, None] * d  # the miss: inf, and NaN where d is 0
    new = pyrt.offset_ray_origins(p, h.primitive_normals, -d)
    np.testing.assert_allclose(new[0], [0, 0, -1], atol=1e-4)
    assert new[0, 2] < -1 and np.isnan(new[1]).all()
    assert not s.test_occlusions(origins=new, directions=-d).any()
    # a zero normal gives NaN; broadcasting: one normal, one direction for many points
    assert np.isnan(pyrt.offset_ray_origins([1.0, 0, 0], [0, 0, 0], [1, 0, 0])).all()
    many = pyrt.offset_ray_origins(np.zeros((5, 3)), [0, 1.0, 0], [0, -1.0, 0])
    assert many.shape == (5, 3) and np.all(many[:, 1] < 0)
    with pytest.raises(ValueError, match="do not broadcast"):
        pyrt.offset_ray_origins(np.zeros((4, 3)), np.zeros((3, 3)), [1, 0, 0])
    with pytest.raises(ValueError, match="normals must have shape"):
        pyrt.offset_ray_origins(np.zeros((4, 3)), np.zeros((4, 2)), [1, 0, 0])
    with pytest.raises(ValueError, match="distances must be >= 0"):
        pyrt.offset_ray_origins(np.zeros((2, 3)), [0, 1, 0], [0, 1, 0], distances=[1, -1])
    with pytest.raises(ValueError, match="distances"):
        pyrt.offset_ray_origins(np.zeros((2, 3)), [0, 1, 0], [0, 1, 0], distances=[1, 2, 3])
    with pytest.raises(TypeError, match="dtype"):
        pyrt.offset_ray_origins(np.zeros((2, 3)), [0, 1, 0], [0, 1, 0], dtype=np.int32)
    with pytest.raises(TypeError, match="points"):
        pyrt.offset_ray_origins("xyz", [0, 1, 0], [0, 1, 0])
