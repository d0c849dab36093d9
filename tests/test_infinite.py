"""The notes' unbounded primitives (issue 8): analytic cases, rays parallel to the axis, origins
on the axis and at the apex, the false nappe (ERRATA 5.2.8), bad parameters, files, export.
Random rays against the reference run with every primitive in test_intersect.py."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest

import povexport
import pyrt
from pyrt.scenefile import parse_scene


def cylinder():
    s = pyrt.Scene()
    s.add_infinite_cylinder([1, 0, 0], [0, 2, 0], 0.5)  # the axis is normalised
    return s


def cone(angle=30.0):
    s = pyrt.Scene()
    s.add_infinite_cone([0, 1, 0], [0, -1, 0], angle)  # apex at y = 1, opening downward
    return s


def test_cylinder_analytic(dtype):
    h = cylinder().cast_rays(origins=[[-5, 3, 0], [1, 100, -5]], directions=[[1, 0, 0],
                                                                               [0, 0, 2]],
                             dtype=dtype)
    np.testing.assert_allclose(h.t_hit, [5.5, 2.25], rtol=1e-6)
    np.testing.assert_allclose(h.primitive_normals, [[-1, 0, 0], [0, 0, -1]], atol=1e-6)
    np.testing.assert_allclose(h.primitive_uvs[:, 1], [3, 100], rtol=1e-6)  # along the axis


def test_rays_parallel_to_the_axis_cross_nothing(dtype):
    s = cylinder()
    o = [[1.2, -3, 0.1], [3, 0, 0], [1, 5, 0]]  # inside, outside, on the axis
    d = [[0, 1, 0], [0, -2, 0], [0, 1, 0]]
    assert not s.test_occlusions(origins=o, directions=d, dtype=dtype).any()
    assert np.all(s.count_intersections(origins=o, directions=d, dtype=dtype) == 0)


def test_origins_on_the_axis_hit_once(dtype, rng):
    d = rng.normal(size=(500, 3))
    d = d[np.abs(d[:, 1]) < 0.95 * np.linalg.norm(d, axis=1)]
    h = cylinder().cast_rays(origins=[1, 7, 0], directions=d, dtype=dtype)
    assert h.hit.all()
    dist = h.t_hit * np.linalg.norm(d[:, [0, 2]], axis=1)  # the distance across the axis
    np.testing.assert_allclose(dist, 0.5, rtol=2e-6)
    assert np.all(cylinder().count_intersections(origins=[1, 7, 0], directions=d,
                                                 dtype=dtype) == 1)


def test_cone_analytic_and_normal(dtype):
    h = cone().cast_rays(origins=[-5, 0.5, 0], directions=[1, 0, 0], dtype=dtype)
    r = 0.5 * math.tan(math.radians(30))  # the radius half a unit below the apex
    assert h.t_hit[()] == pytest.approx(5 - r, rel=1e-6)
    # outward, away from the axis: a cone opening downward (a tent) tilts its normal up
    np.testing.assert_allclose(h.primitive_normals, [-math.cos(math.radians(30)),
                                                     math.sin(math.radians(30)), 0], atol=1e-6)


def test_false_nappe_is_rejected_at_the_hit_point(dtype):
    """ERRATA 5.2.8: the notes reject a root when (O − C)·V > 0, i.e. by the side the ray
    origin is on. A ray from above the apex (the false side) going down through the apex's
    level still meets the true nappe, and a horizontal ray above the apex meets nothing."""
    s = cone()
    h = s.cast_rays(origins=[[-3, 4, 0], [-5, 2, 0]], directions=[[1, -1.5, 0], [1, 0, 0]],
                    dtype=dtype)
    assert h.hit[0] and not h.hit[1]
    p = np.array([-3, 4, 0]) + h.t_hit[0] * np.array([1, -1.5, 0])
    assert p[1] < 1  # below the apex: the true nappe
    assert s.count_intersections(origins=[-5, 2, 0], directions=[1, 0, 0], dtype=dtype) == 0


def test_origins_at_the_apex(dtype, rng):
    s = cone()
    d = rng.normal(size=(400, 3))
    out = s.count_intersections(origins=[0, 1, 0], directions=d, dtype=dtype)
    assert np.all(out == 0)  # from the apex the rays run along or away from the surface...
    h = s.cast_rays(origins=[0, 1, 0], directions=d, tmin=1e-9, dtype=dtype)
    assert not h.hit.any()


def _cone_t_exact(apex, axis, angle_deg, o, d):
    """The nearest crossing t > 0 of the ray o + t·d with the cone's nappe, from the exact
    double inputs in 60-digit arithmetic (mpmath): the roots of the quadratic in closed form,
    which at this precision needs no care."""
    with mpmath.workdps(60):
        return _cone_t_mp(mpmath.mp, apex, axis, angle_deg, o, d)


def _cone_t_mp(mp, apex, axis, angle_deg, o, d):
    q, u, o, d = ([mp.mpf(float(x)) for x in v] for v in (apex, axis, o, d))
    cos2 = mp.cos(mp.radians(mp.mpf(angle_deg))) ** 2
    p = [oi - qi for oi, qi in zip(o, q, strict=True)]

    def dot(x, y):
        return sum(xi * yi for xi, yi in zip(x, y, strict=True))
    uu = dot(u, u)
    da, pa = dot(d, u), dot(p, u)
    a = da * da - cos2 * uu * dot(d, d)
    h = da * pa - cos2 * uu * dot(d, p)
    c = pa * pa - cos2 * uu * dot(p, p)
    disc = h * h - a * c
    if disc <= 0:
        return math.inf
    roots = sorted(((-h - mp.sqrt(disc)) / a, (-h + mp.sqrt(disc)) / a))
    for t in roots:
        if t > 0 and pa + t * da > 0:  # the nappe the axis points into
            return float(t)
    return math.inf


def test_float64_cone_near_its_generators_matches_60_digits(rng):
    """Rays that meet the cone almost along a surface line, where a unit of double in cos²θ,
    in the ray or in the implicit function moves t by up to 1e-14 relative (the float64 kernel
    polishes in double-double, kernels/infinite.cl): t within 4e-16 of the exact crossing, and
    the long-double reference (the random-ray tests' oracle, rounded to double) within 1e-15."""
    from pyrt import reference as ref
    apex, axis, angle = np.array([0.0, -0.8, 0.1]), np.array([0.1, 1.0, -0.2]), 35.0
    s = pyrt.Scene()
    s.add_infinite_cone(apex, axis, angle)
    unit = s.objects[0].params["axis"]  # the stored (normalised) axis defines the shape
    # origins 20-100 away along a generator, aimed back along it with a small tilt
    e1 = np.cross(unit, [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    phi = rng.uniform(0, 2 * np.pi, 60)
    side = np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * np.cross(unit, e1)
    g = np.cos(np.radians(angle)) * unit + np.sin(np.radians(angle)) * side  # generators
    dist = rng.uniform(20, 100, 60)[:, None]
    o = apex + dist * g + rng.normal(scale=0.05, size=(60, 3))
    d = -g + rng.normal(scale=1e-3, size=(60, 3))
    exact = np.array([_cone_t_exact(apex, unit, angle, oi, di) for oi, di in zip(o, d, strict=True)])
    hit = np.isfinite(exact)
    assert hit.sum() >= 20
    got = s.cast_rays(origins=o, directions=d, dtype=np.float64).t_hit
    np.testing.assert_array_equal(np.isfinite(got), hit)
    assert np.max(np.abs(got[hit] - exact[hit]) / exact[hit]) <= 4e-16
    t_ref = ref.closest(ref.crossings(s.objects, o, d), len(o))[0]
    assert np.max(np.abs(t_ref[hit] - exact[hit]) / exact[hit]) <= 1e-15


@pytest.mark.parametrize(("call", "match"), [
    (lambda s: s.add_infinite_cylinder([0, 0, 0], [0, 0, 0], 1), "axis must be non-zero"),
    (lambda s: s.add_infinite_cylinder([0, 0, 0], [0, 1, 0], 0), "radius must be > 0"),
    (lambda s: s.add_infinite_cone([0, 0, 0], [0, 1, 0], 90), "half_angle_deg"),
    (lambda s: s.add_infinite_cone([0, 0, 0], [0, 1, 0], 0), "half_angle_deg"),
    (lambda s: s.add_infinite_cone([0, 0, 0], [0, 0, 0], 30), "axis must be non-zero"),
    (lambda s: s.add_infinite_cone([0, np.nan, 0], [0, 1, 0], 30), "apex must be finite"),
])
def test_bad_parameters(call, match):
    with pytest.raises(ValueError, match=match):
        call(pyrt.Scene())


def test_scene_files_and_export():
    desc = parse_scene('[[object]]\ntype = "infinite_cylinder"\npoint = [0, 0, 0]\n'
                       'axis = [0, 1, 0]\nradius = 0.5\n[[object]]\ntype = "infinite_cone"\n'
                       'apex = [0, 1, 0]\naxis = [0, -1, 0]\nhalf_angle_deg = 45\n')
    assert [o.kind for o in desc.build().objects] == ["infinite_cylinder", "infinite_cone"]
    text = povexport.to_pov(desc, 8, 6)
    assert "quadric { <1, 0, 1>, <0, 0, 0>, <0, 0, 0>, -0.25" in text
    assert "intersection {" in text and "plane { <0, -1, 0>, 0 }" in text
    assert "quadric { <1, -0.9999999999999998, 1>" in text or "quadric { <1, -1, 1>" in text
