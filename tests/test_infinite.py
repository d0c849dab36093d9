"""The notes' unbounded primitives (issue 8): analytic cases, rays parallel to the axis, origins
on the axis and at the apex, the false nappe (ERRATA 5.2.8), bad parameters, files, export.
Random rays against the reference run with every primitive in test_intersect.py."""

from __future__ import annotations

import math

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
