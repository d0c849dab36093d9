"""A cone's two special directions, which simple inputs meet exactly: rays through a pointed
apex (the quadric's double root there is a crossing, not a tangency, when the direction lies
inside the cone's angle) and rays parallel to a generator (the quadratic's a = 0: one root).
Both the finite `cone` (a pointed end) and `infinite_cone`; analytic answers, then seeded
random rays through and near the apex against pyrt.reference (another road: a bisection on
the nappe in long double). Each of these failed before: the apex rays missed the apex (the
finite cone then reported its base, t off by the height), generator rays lost their body
crossing, and rays along an infinite cone's axis got NaN normals."""

from __future__ import annotations

import math

import numpy as np
import pytest

import pyrt
from pyrt import reference as ref


def pointed_cones():
    """Apex at the cap (y = 2 of a cone on the base y = 0, r = 1) and, mirrored, at the base
    (a cone at x = 3 opening upward from an apex at y = 0)."""
    s = pyrt.Scene()
    s.add_cone([0, 0, 0], 1.0, [0, 2, 0], 0.0)
    s.add_cone([3, 0, 0], 0.0, [3, 2, 0], 1.0)
    return s


def test_rays_through_a_pointed_apex_cross_there(dtype):
    s = pointed_cones()
    # (origin, direction, nearest t, geometry, part, crossings on the whole ray)
    cases = [
        ([0, 5, 0], [0, -1, 0], 3.0, 0, 0, 2),      # down the axis: in at the apex, out the base
        ([0, -4, 0], [0, 1, 0], 4.0, 0, 1, 2),      # up the axis: in at the base, out the apex
        ([0, 1, 0], [0, 1, 0], 1.0, 0, 0, 1),       # from inside, out through the apex
        ([0.5, 6, 0.25], [-0.25, -2, -0.125], 2.0, 0, 0, 2),  # oblique, inside the angle
        ([3, -2, 0], [0, 1, 0], 2.0, 1, 0, 2),      # the other cone's apex, from below
        ([3.5, -4, 0], [-0.25, 2, 0], 2.0, 1, 0, 2),
    ]
    o = np.array([c[0] for c in cases], float)
    d = np.array([c[1] for c in cases], float)
    h = s.cast_rays(origins=o, directions=d, dtype=dtype)
    np.testing.assert_allclose(h.t_hit, [c[2] for c in cases], rtol=4 * np.finfo(dtype).eps)
    np.testing.assert_array_equal(h.geometry_ids, [c[3] for c in cases])
    np.testing.assert_array_equal(h.primitive_ids, [c[4] for c in cases])
    assert np.all(np.isfinite(h.primitive_normals))
    counts = s.count_intersections(origins=o, directions=d, dtype=dtype)
    np.testing.assert_array_equal(counts, [c[5] for c in cases])
    # at the apex itself the normal is the axis, outward (the body's normals meet there)
    np.testing.assert_allclose(h.primitive_normals[[0, 2, 4]], [[0, 1, 0], [0, 1, 0],
                                                                [0, -1, 0]], atol=1e-6)
    np.testing.assert_array_equal(h.front_face[[0, 2, 4]], [True, False, True])


def test_a_ray_through_the_apex_outside_the_angle_only_touches(dtype):
    """Through the apex across the axis (outside the cone's angle) the ray meets the solid in
    that one point: a tangency, which counts as no crossing, as at any grazing contact. Where
    the local ray's rounding (its origin moved next to the centre) passes it a rounding below
    the apex, it cuts the tip: then twice, at the apex; never an odd count."""
    s = pyrt.Scene()
    s.add_cone([0, 0, 0], 1.0, [0, 2, 0], 0.0)
    o = np.array([[-5, 2, 0], [-2, 1.5, -2], [-2, 4, -2], [2, 1, 2], [-4, 4, 0]], float)
    d = np.array([[1, 0, 0], [1, 0.25, 1], [1, -1, 1], [-1, 0.5, -1], [2, -1, 0]], float)
    t_apex = np.array([5, 2, 2, 2, 2], float)
    h = s.cast_rays(origins=o, directions=d, dtype=dtype)
    counts = s.count_intersections(origins=o, directions=d, dtype=dtype)
    np.testing.assert_array_equal(counts % 2, 0)
    np.testing.assert_array_equal(h.hit, counts > 0)
    np.testing.assert_allclose(h.t_hit[h.hit], t_apex[h.hit], rtol=1e-6)
    assert h.hit.sum() <= 1  # the exact cases (no rounding in the local ray) touch


def test_transformed_pointed_cone_apex(dtype):
    """The same under a rotation, a non-uniform scale and a shift: world rays through the
    mapped apex along mapped directions inside the angle."""
    m = np.eye(4)
    c, sn = math.cos(0.7), math.sin(0.7)
    m[:3, :3] = np.array([[c, -sn, 0], [sn, c, 0], [0, 0, 1]]) @ np.diag([1.5, 0.8, 1.2])
    m[:3, 3] = [0.4, -1.0, 2.0]
    s = pyrt.Scene()
    s.add_cone([0, 0, 0], 1.0, [0, 2, 0], 0.0, transform=m)
    apex = m[:3, :3] @ [0, 2, 0] + m[:3, 3]
    local = np.array([[0, -1, 0], [0.2, -1, 0.1], [-0.3, -1, 0.2], [0, 1, 0]])
    d = local @ m[:3, :3].T
    t = np.array([3.0, 5.0, 0.5, 0.25])
    o = apex - t[:, None] * d  # the last from inside (below the apex), out through it
    h = s.cast_rays(origins=o, directions=d, dtype=dtype)
    np.testing.assert_allclose(h.t_hit, t, rtol=1e-4 if dtype == np.float32 else 1e-12)
    np.testing.assert_array_equal(h.primitive_ids, 0)


def test_rays_parallel_to_a_generator_cross_once(dtype):
    """a = 0 exactly: the cone y = 1 − ρ (base r = 1 at y = 0, apex at y = 1) and a ray along
    (1, −1, 0), parallel to its right-hand generator, crossing the left-hand one at t = 1.25
    and then the base at 1.5; the infinite 45° cone and a ray along (1, 1, 0), crossing the
    other side once at t = 0.5."""
    s = pyrt.Scene()
    s.add_cone([0, 0, 0], 1.0, [0, 1, 0], 0.0)
    inf = pyrt.Scene()
    inf.add_infinite_cone([0, 0, 0], [0, 1, 0], 45.0)
    h = s.cast_rays(origins=[-2, 1.5, 0], directions=[1, -1, 0], dtype=dtype)
    assert h.t_hit[()] == pytest.approx(1.25, rel=1e-6)
    assert h.primitive_ids[()] == 0
    hits = s.list_intersections(origins=[-2, 1.5, 0], directions=[1, -1, 0], dtype=dtype)
    np.testing.assert_allclose(hits.t_hit, [1.25, 1.5], rtol=1e-6)
    h = inf.cast_rays(origins=[-2, 1, 0], directions=[1, 1, 0], dtype=dtype)
    assert h.t_hit[()] == pytest.approx(0.5, rel=1e-6)
    np.testing.assert_allclose(h.primitive_normals, [-math.sqrt(0.5), -math.sqrt(0.5), 0],
                               atol=1e-6)


def test_infinite_cone_apex_and_axis_rays(dtype):
    """Along the axis through the apex (in, and from inside out), obliquely through it, and
    parallel to the axis off it: finite normals everywhere (those parallel to the axis were
    NaN: a cylinder's polish, blended in, divided 0 by 0)."""
    s = pyrt.Scene()
    s.add_infinite_cone([0, 0, 0], [0, 1, 0], 30.0)
    o = np.array([[0, -3, 0], [0, 3, 0], [0.5, -3, 0.25], [0.5, -3, 0], [0.2, -3, 0.3]])
    d = np.array([[0, 1, 0], [0, -1, 0], [-0.125, 0.75, -0.0625], [0, 1, 0], [0, 2, 0]])
    h = s.cast_rays(origins=o, directions=d, dtype=dtype)
    tan30 = math.tan(math.radians(30))
    y3 = 0.5 / tan30  # where x = 0.5 reaches the surface
    y4 = math.hypot(0.2, 0.3) / tan30
    np.testing.assert_allclose(h.t_hit, [3, 3, 4, 3 + y3, (3 + y4) / 2], rtol=1e-6)
    assert np.all(np.isfinite(h.primitive_normals))
    np.testing.assert_allclose(h.primitive_normals[:2], [[0, -1, 0], [0, -1, 0]], atol=1e-6)
    c30, s30 = math.cos(math.radians(30)), math.sin(math.radians(30))
    np.testing.assert_allclose(h.primitive_normals[3], [c30, -s30, 0], atol=1e-6)
    np.testing.assert_array_equal(h.front_face[:2], [True, False])
    np.testing.assert_array_equal(s.count_intersections(origins=o, directions=d, dtype=dtype),
                                  1)


@pytest.mark.parametrize("kind", ["cone_cap", "cone_base", "infinite_cone"])
def test_random_rays_through_and_near_the_apex_match_the_reference(kind, dtype, rng):
    """Directions inside the cone's angle (up to 0.99 of it, either way along the axis), lines
    through the apex or 1e-18 to 1e-3 from it, origins 0.5-30 away; the reference on the rays
    as rounded to the query's precision. Float32 t within 1e-3 (the conditioning of a
    near-generator crossing at 30 units), float64 within 1e-11; hit/miss and counts alike."""
    s = pyrt.Scene()
    if kind == "cone_cap":
        s.add_cone([0, 0, 0], 1.0, [0, 2, 0], 0.0)
        apex, axis, half = np.array([0.0, 2, 0]), np.array([0.0, -1, 0]), math.atan(0.5)
    elif kind == "cone_base":
        s.add_cone([0, 0, 0], 0.0, [0, 2, 0], 1.0)
        apex, axis, half = np.zeros(3), np.array([0.0, 1, 0]), math.atan(0.5)
    else:
        s.add_infinite_cone([0, 0, 0], [0, 1, 0], 30.0)
        apex, axis, half = np.zeros(3), np.array([0.0, 1, 0]), math.radians(30)
    n = 3000
    side = rng.normal(size=(n, 3))
    side -= (side @ axis)[:, None] * axis
    side /= np.linalg.norm(side, axis=1)[:, None]
    ang = rng.uniform(0, 0.99 * half, n)
    way = np.where(rng.random(n) < 0.5, 1.0, -1.0)[:, None]
    d = way * (np.cos(ang)[:, None] * axis + np.sin(ang)[:, None] * side)
    off = rng.normal(size=(n, 3)) * (10.0 ** rng.uniform(-18, -3, n))[:, None]
    off[: n // 4] = 0
    o = (apex + off - rng.uniform(0.5, 30, n)[:, None] * d).astype(dtype)
    d = d.astype(dtype)
    cr = ref.crossings(s.objects, o.astype(float), d.astype(float))
    t_ref = ref.closest(cr, n)[0]
    h = s.cast_rays(origins=o, directions=d, dtype=dtype)
    np.testing.assert_array_equal(h.hit, np.isfinite(t_ref))
    assert h.hit.mean() > 0.9
    np.testing.assert_allclose(h.t_hit[h.hit], t_ref[h.hit],
                               rtol=1e-3 if dtype == np.float32 else 1e-11)
    counts = s.count_intersections(origins=o, directions=d, dtype=dtype)
    np.testing.assert_array_equal(counts, np.bincount(cr.ray[cr.t > 0], minlength=n))


@pytest.mark.parametrize("kind", ["pointed", "truncated", "infinite"])
def test_grid_rays_match_the_reference(kind, dtype):
    """What a student types: origins on the integer grid of [-3, 3]^3, directions with
    components in {-1, 0, 1} (and a few with 2), against pyrt.reference; leaving out rays
    whose origin lies on the surface and rays within 1e-7 of grazing (nudged four ways,
    reference.stable_rays) or touching the apex from outside the angle (see above), whose
    answer is either. The same hit/miss, t and counts."""
    s = pyrt.Scene()
    if kind == "pointed":
        s.add_cone([0, -1, 0], 1.0, [0, 1, 0], 0.0)
        apex, slope = np.array([0.0, 1, 0]), 0.5  # radius / height
    elif kind == "truncated":
        s.add_cone([0, -1, 0], 1.0, [0, 1, 0], 0.5)
        apex, slope = np.array([0.0, 3, 0]), 0.25
    else:
        s.add_infinite_cone([0, 0, 0], [0, 1, 0], 45.0)
        apex, slope = np.zeros(3), 1.0
    grid = np.arange(-3.0, 4.0)
    origins = np.stack(np.meshgrid(grid, grid, grid, indexing="ij"), -1).reshape(-1, 3)
    dirs = np.stack(np.meshgrid([-1.0, 0, 1], [-1.0, 0, 1], [-1.0, 0, 1], indexing="ij"),
                    -1).reshape(-1, 3)
    dirs = np.concatenate([dirs[np.any(dirs != 0, axis=1)],
                           [[1, 2, 0], [0, 1, 2], [2, 0, 1], [1, -2, 1], [0.5, -1, 0]]])
    o = np.repeat(origins, len(dirs), axis=0)
    d = np.tile(dirs, (len(origins), 1))
    stable, (t_ref, *_) = ref.stable_rays(s.objects, o, d, 1e-7, same_count=True)
    cr = ref.crossings(s.objects, o, d)
    stable[cr.ray[np.abs(cr.t) <= 1e-6]] = False  # origins on the surface
    w = o - apex
    through_apex = np.linalg.norm(np.cross(w, d), axis=1) <= 1e-9 * np.linalg.norm(d, axis=1)
    outside_angle = np.hypot(d[:, 0], d[:, 2]) > slope * np.abs(d[:, 1])
    stable &= ~(through_apex & outside_angle)
    h = s.cast_rays(origins=o, directions=d, dtype=dtype)
    stable &= ~(h.hit & (h.t_hit <= 1e-6))  # self-hits at t ~ eps from such origins
    assert stable.sum() > 0.8 * len(o)
    np.testing.assert_array_equal(h.hit[stable], np.isfinite(t_ref[stable]))
    both = stable & h.hit
    np.testing.assert_allclose(h.t_hit[both], t_ref[both],
                               rtol=1e-5 if dtype == np.float32 else 1e-12)
    counts = np.asarray(s.count_intersections(origins=o, directions=d, dtype=dtype))
    expected = np.bincount(cr.ray[cr.t > 0], minlength=len(o))
    np.testing.assert_array_equal(counts[stable], expected[stable])
