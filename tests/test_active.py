"""The queries' ``active`` mask: the rays where it is True give exactly what tracing them alone
gives (the reference: the same query on the active rays only), the others the miss outputs."""

from __future__ import annotations

import numpy as np
import pytest

import pyrt
from pyrt import queries
from pyrt.math.povray import povray_rotate


def _scene() -> pyrt.Scene:
    import trimesh

    s = pyrt.Scene()
    s.add_sphere([0, 0, 0], 1.0)
    s.add_box([-3, -1, -1], [-1.5, 1, 1], transform=povray_rotate([10, 20, 0]))
    s.add_torus(1.0, 0.3, transform=povray_rotate([90, 0, 0]) @ np.diag([1, 1, 1, 1.0]))
    m = trimesh.creation.icosphere(subdivisions=2)
    s.add_mesh(np.asarray(m.vertices) * 0.8 + [3, 0, 0], np.asarray(m.faces))
    return s


@pytest.mark.parametrize("lanes", ["packets", "one lane"])
def test_active_rays_answer_as_if_traced_alone(dtype, lanes, rng, monkeypatch):
    if lanes == "one lane":
        monkeypatch.setattr(queries, "lanes", lambda cd, precision="float32": 1)
    s = _scene()
    # an image-shaped batch (traced in tiles) and per-ray window ends
    d = rng.normal(scale=0.4, size=(16, 24, 3)) + [0, 0, 1]
    o = np.array([0.2, 0.1, -6.0])
    tmax = rng.uniform(4, 12, size=(16, 24))
    active = rng.random((16, 24)) < 0.6
    kw = {"origins": o, "dtype": dtype}
    hits = s.cast_rays(directions=d, tmax=tmax, active=active, **kw)
    alone = s.cast_rays(directions=d[active], tmax=tmax[active], **kw)
    for key in hits:
        np.testing.assert_array_equal(hits[key][active], alone[key])
    assert not hits.hit[~active].any()
    assert np.isinf(hits.t_hit[~active]).all()
    assert (hits.geometry_ids[~active] == -1).all()
    assert (hits.primitive_normals[~active] == 0).all()
    assert 0 < alone.hit.sum() < active.sum()  # some hit, some miss
    occluded = s.test_occlusions(directions=d, tmax=tmax, active=active, **kw)
    np.testing.assert_array_equal(occluded[active], s.test_occlusions(
        directions=d[active], tmax=tmax[active], **kw))
    assert not occluded[~active].any()
    n = s.count_intersections(directions=d, active=active, **kw)
    np.testing.assert_array_equal(n[active], s.count_intersections(directions=d[active], **kw))
    assert (n[~active] == 0).all()
    listed = s.list_intersections(directions=d, active=active, **kw)
    np.testing.assert_array_equal(np.diff(listed.ray_splits), n.reshape(-1))
    np.testing.assert_array_equal(listed.t_hit, s.list_intersections(
        directions=d[active], **kw).t_hit)


def test_active_broadcasts_and_bad_masks():
    s = pyrt.Scene()
    s.add_sphere([0, 0, 5], 1)
    d = np.tile([0, 0, 1.0], (4, 1))
    assert not s.cast_rays(origins=[0, 0, 0], directions=d, active=False).hit.any()
    assert s.cast_rays(origins=[0, 0, 0], directions=d, active=True).hit.all()
    rows = s.count_intersections(origins=[0, 0, 0], directions=np.tile(d, (2, 1, 1)),
                                 active=np.array([[True], [False]]))
    np.testing.assert_array_equal(rows, [[2] * 4, [0] * 4])
    for bad, error, match in (
            ([1, 0, 1, 0], TypeError, "active must be a bool array"),
            (np.ones(3, bool), ValueError,
             r"active must be a bool scalar or an array of the rays' shape \(4,\)"),
            ("all", TypeError, "active must be a bool array")):
        with pytest.raises(error, match=match):
            s.cast_rays(origins=[0, 0, 0], directions=d, active=bad)
