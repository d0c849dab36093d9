"""Property tests: hypothesis draws single rays (origin distance, direction, length of d,
window) per family and primitive transform; the kernel must agree with pyrt.reference (a
different formulation in extended precision) on hit/miss, id, part, t and the normal.
Derandomized, so CI runs the same examples every time."""

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st

from pyrt import reference as ref
from scenes_for_tests import KINDS, TRANSFORM, single

SCENES = {(kind, xf): single(kind, TRANSFORM if xf else None) for kind in KINDS
          for xf in (False, True)}

unit = st.tuples(*[st.floats(-1, 1, allow_nan=False)] * 3).filter(
    lambda v: 0.1 < np.linalg.norm(v))
ray = st.fixed_dictionaries({
    "towards": unit, "origin_dir": unit, "dist": st.floats(0.0, 60.0),
    "spread": st.floats(0.0, 1.5), "length": st.floats(0.01, 100.0),
    "tmin": st.sampled_from([0.0, 0.5]), "tmax": st.sampled_from([np.inf, 3.0, 40.0]),
})


def singular_points(obj) -> list[np.ndarray]:
    """Object-space points where the surface is not smooth, so that its normal there is not
    defined (each side gives its own): a pointed cone's apex, a spindle torus's cusps. Rays
    through them cross at a well-defined t (a ray inside the cone's angle enters or leaves at
    the apex; pyrt.reference polishes a cusp on g, where it is a simple root)."""
    p = obj.params
    if obj.kind == "cone":
        return [p[end] for end in ("base", "cap") if p[f"{end}_radius"] == 0]
    if obj.kind == "torus" and p["minor_radius"] > p["major_radius"]:
        y = np.sqrt(p["minor_radius"] ** 2 - p["major_radius"] ** 2)
        return [np.array([0.0, y, 0.0]), np.array([0.0, -y, 0.0])]
    return []


def near_a_singular_point(obj, p_world) -> bool:
    """Whether the world point lies within 1e-4 of the object's singular points (its size is
    about 1 in these scenes)."""
    m = np.linalg.inv(obj.transform) if obj.transform is not None else np.eye(4)
    p = m[:3, :3] @ p_world + m[:3, 3]
    return any(np.linalg.norm(p - q) < 1e-4 for q in singular_points(obj))


@pytest.mark.parametrize("transformed", [False, True], ids=["plain", "transformed"])
@pytest.mark.parametrize("kind", KINDS)
@settings(max_examples=40, deadline=None, derandomize=True)
@given(r=ray)
def test_single_rays_agree_with_the_reference(kind, transformed, r, cd):
    scene = SCENES[(kind, transformed)]
    o = np.array(r["origin_dir"]) / np.linalg.norm(r["origin_dir"]) * r["dist"]
    target = np.array(r["towards"]) * r["spread"]
    d = (target - o) if r["dist"] > 0 else np.array(r["towards"])
    if np.linalg.norm(d) == 0:
        return
    d = d / np.linalg.norm(d) * r["length"]
    o, d = o[None], d[None]
    ok, _ = ref.stable_rays(scene.objects, o, d, 1e-9)
    if not ok[0]:
        return  # within 1e-9 of grazing: either answer is right
    cr = ref.crossings(scene.objects, o, d)
    t_ref, g_ref, p_ref, n_ref = ref.closest(cr, 1, r["tmin"], r["tmax"])
    ts = np.sort(cr.t)
    if np.any(np.abs(ts[:, None] - np.array([r["tmin"], r["tmax"]])) <= 1e-9 * (1 + ts[:, None])):
        return  # a crossing on the window's edge
    h = scene.cast_rays(origins=o, directions=d, tmin=r["tmin"], tmax=r["tmax"],
                        dtype=np.float64, device=cd)
    assert h.geometry_ids[0] == g_ref[0]
    event("hit" if g_ref[0] >= 0 else "miss")
    if g_ref[0] < 0:
        assert h.t_hit[0] == np.inf
        return
    assert h.primitive_ids[0] == p_ref[0]
    np.testing.assert_allclose(h.t_hit[0], t_ref[0], rtol=1e-12)
    if near_a_singular_point(scene.objects[0], o[0] + t_ref[0] * d[0]):
        event("singular point")  # the normal there is either side's
        return
    np.testing.assert_allclose(h.primitive_normals[0], n_ref[0], atol=1e-9)
    assert h.front_face[0] == (np.dot(d[0], n_ref[0]) < 0)
