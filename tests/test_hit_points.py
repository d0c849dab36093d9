"""cast_rays(return_points=True): the hit points o + t·d, against the analytic surface they lie
on (a sphere far from the origin, a plane) and NaN where the ray misses."""

from __future__ import annotations

import numpy as np
import pytest

import pyrt


@pytest.mark.parametrize("layout", ["origins and directions", "rays (..., 6)"])
def test_points_lie_on_the_surfaces_they_hit(dtype, layout, rng):
    s = pyrt.Scene()
    c = np.array([1000.0, 20.0, -500.0])  # away from the origin: the float64 arithmetic counts
    s.add_sphere(c, 2.0)
    s.add_plane([0, 1, 0], 0)
    o = c + [0.0, 30.0, -40.0]
    d = rng.normal(scale=0.05, size=(12, 20, 3)) + (c - o) / np.linalg.norm(c - o)
    d[:2] *= -1  # up and away: misses
    if layout == "rays (..., 6)":
        hits = s.cast_rays(np.concatenate([np.broadcast_to(o, d.shape), d], -1), dtype=dtype,
                           return_points=True)
    else:
        hits = s.cast_rays(origins=o, directions=d, dtype=dtype, return_points=True)
    p = hits.points
    assert p.shape == (12, 20, 3) and p.dtype == dtype
    on_ball, on_plane = hits.geometry_ids == 0, hits.geometry_ids == 1
    assert on_ball.sum() > 20 and on_plane.sum() > 20 and (~hits.hit).sum() > 5
    # float32: the point's own rounding at |p| ~ 1000 (6e-5) dominates t's error at 50 away
    tol = 2e-4 if dtype == np.float32 else 1e-10
    np.testing.assert_allclose(np.linalg.norm(p[on_ball].astype(float) - c, axis=1), 2.0,
                               atol=tol)
    np.testing.assert_allclose(p[on_plane][:, 1], 0.0, atol=tol)
    want = o + hits.t_hit[hits.hit].astype(float)[:, None] * d[hits.hit]
    np.testing.assert_allclose(p[hits.hit], want.astype(dtype), rtol=1e-7 if dtype == np.float32
                               else 1e-15)
    assert np.isnan(p[~hits.hit]).all()


def test_points_only_when_asked():
    s = pyrt.Scene()
    s.add_sphere([0, 0, 5], 1)
    hits = s.cast_rays(origins=[0, 0, 0], directions=[[0, 0, 1]], surface=False)
    with pytest.raises(KeyError, match=r"return_points=True"):
        hits["points"]
    assert "points" not in hits
    with_p = s.cast_rays(origins=[0, 0, 0], directions=[[0, 0, 1]], surface=False,
                         return_points=True)
    np.testing.assert_allclose(with_p.points, [[0, 0, 4]])
    with pytest.raises(TypeError, match="return_points"):
        s.cast_rays(origins=[0, 0, 0], directions=[[0, 0, 1]], return_points="yes")
