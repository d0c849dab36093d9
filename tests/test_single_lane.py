"""The one-ray-per-work-item build (PYRT_LANES=1) that GPUs run (queries.lanes): every query and
the renderer must give the packet build's answers. No GPU here, so the CPU device runs it with
queries.lanes patched to 1; besides the GPU path, this is the build incoherent batches in BVH
scenes use, which the other tests reach only through meshes."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import pyrt
import pyrt.renderer as pr
from pyrt import queries
from pyrt.math.povray import povray_rotate, povray_translate
from pyrt.math.transforms import scale

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _scene() -> pyrt.Scene:
    s = pyrt.Scene()
    s.add_sphere([-3, 0, 0], 1.0)
    s.add_sphere([0, 0, 0], 0.5, transform=scale([1, 2, 1]))
    s.add_plane([0.2, 1.0, -0.1], -2.5)
    s.add_box([-1, -0.8, -0.9], [0.9, 0.8, 1.0], transform=povray_rotate([20, 30, 0]))
    s.add_cylinder([3, -1, 0], [3.2, 1, 0.1], 0.8)
    s.add_cone([0, -1, 3], 1.0, [0.1, 1, 3], 0.3, open=True)
    s.add_disc([0, 2, -3], [0.2, 1, 0.3], 1.0, 0.2)
    s.add_triangle([-1, -0.9, -3], [1, -0.8, -2.9], [0, 1, -3.1])
    s.add_torus(1.0, 0.25, transform=povray_translate([0, 0, 6]) @ scale([1.5, 1.5, 1.5]))
    s.add_torus(0.5, 0.8, transform=povray_translate([-3, 0, -4]))  # a spindle torus
    s.add_infinite_cylinder([5, 0, 5], [0, 1, 0.2], 0.4)
    s.add_infinite_cone([-5, 0, 5], [0, 1, 0], 20.0)
    import trimesh

    m = trimesh.creation.icosphere(subdivisions=2)
    k = s.add_mesh(np.asarray(m.vertices) * 1.2 + [4, 2, -3], np.asarray(m.faces))
    s.add_instance(k, povray_translate([-8, 0, 0]))
    return s


def _rays(rng, n: int = 3000):
    u = rng.normal(size=(n, 3))
    o = u / np.linalg.norm(u, axis=1)[:, None] * 15.0
    d = rng.normal(scale=3.0, size=(n, 3)) - o
    return o, d


def _one_lane(monkeypatch):
    monkeypatch.setattr(queries, "lanes", lambda cd, precision="float32": 1)
    monkeypatch.setattr(pr, "lanes", lambda cd, precision="float32": 1)


def test_every_query_gives_the_packet_builds_answers(dtype, rng, monkeypatch):
    scene = _scene()
    o, d = _rays(rng)
    camera = rng.normal(scale=0.3, size=(16, 24, 3)) + [0, 0, 1]  # image-shaped: tiles

    def answers():
        out = {f"cast {key}": value for key, value in
               scene.cast_rays(origins=o, directions=d, dtype=dtype).items()}
        out.update({f"camera {key}": value for key, value in scene.cast_rays(
            origins=[0, 0.5, -12], directions=camera, dtype=dtype, surface=False).items()})
        out["count"] = scene.count_intersections(origins=o, directions=d, dtype=dtype)
        out["occluded"] = scene.test_occlusions(origins=o, directions=d, dtype=dtype,
                                                tmin=1e-3, tmax=20.0)
        listed = scene.list_intersections(origins=o[:500], directions=d[:500], dtype=dtype)
        out.update({f"list {key}": value for key, value in listed.items()})
        return out

    def lanes_used():
        return queries._Launch(scene, None, o, d, 0.0, np.inf, dtype, None, None).lanes

    packets = answers()
    assert lanes_used() > 1
    assert packets["cast hit"].mean() > 0.3
    assert packets["count"].max() >= 4
    _one_lane(monkeypatch)
    assert lanes_used() == 1
    single = answers()
    assert packets.keys() == single.keys()
    for key in packets:
        np.testing.assert_array_equal(single[key], packets[key], err_msg=key)


def test_renders_give_the_packet_builds_image(monkeypatch):
    desc = pyrt.load_scene(EXAMPLES / "torus.toml")
    packets = pyrt.render(desc, 64, 48)
    _one_lane(monkeypatch)
    single = pyrt.render(desc, 64, 48)
    np.testing.assert_array_equal(single.geometry_id, packets.geometry_id)
    np.testing.assert_array_equal(single.primitive_id, packets.primitive_id)
    # the same hits; the shading differs by rounding at most (measured: 1 value of 9,216 by
    # 1.5e-8, one float32 ulp)
    np.testing.assert_allclose(single.beauty, packets.beauty, rtol=0, atol=1e-6)
    assert pr.Renderer(desc)._lanes() == 1  # the patch reached the renderer
