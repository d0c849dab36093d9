"""The one-ray-per-work-item build (PYRT_LANES=1) that GPUs run (queries.lanes): every query and
the renderer must give the packet build's answers. No GPU here, so the CPU device runs it with
queries.lanes patched to 1; besides the GPU path, this is the build incoherent batches in BVH
scenes use, which the other tests reach only through meshes."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import pyrt
import pyrt.renderer as pr
from pyrt import queries, reference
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


def _lone_mesh_rays(vertices: np.ndarray, rng) -> tuple[np.ndarray, np.ndarray]:
    """Rays at a lone mesh that test the one-lane build's early exit (scene.cl,
    pyrt_single_ray_misses_all): most miss its box; some run in the planes of the box's faces
    through the vertices that touch them (the box is widened by a few ulps only); some are
    invalid."""
    centre = vertices.mean(axis=0)
    u = rng.normal(size=(4000, 3))
    o = centre + u / np.linalg.norm(u, axis=1)[:, None] * 6.0
    d = rng.normal(size=(4000, 3))  # random: few meet the box
    d[2000:] = centre + rng.normal(scale=0.8, size=(2000, 3)) - o[2000:]  # aimed near it
    touching_o, touching_d = [], []
    for axis in range(3):
        for v in (vertices[np.argmax(vertices[:, axis])], vertices[np.argmin(vertices[:, axis])]):
            for along in {0, 1, 2} - {axis}:
                step = np.zeros(3)
                step[along] = 1.0
                touching_o += [v - 4 * step, v + 4 * step]
                touching_d += [step, -step]
    invalid_o = [[np.nan, 0, 0], centre + [0, 0, -5], [np.inf, 0, 0]]
    invalid_d = [[0, 0, 1], [0, 0, 0], [0, 0, 1]]
    return (np.concatenate([o, touching_o, invalid_o]),
            np.concatenate([d, touching_d, invalid_d]))


def test_a_lone_meshs_early_exit_gives_the_packet_builds_answers(dtype, rng, monkeypatch):
    """One-lane work-items whose ray misses a lone untransformed mesh's root box store the miss
    without the walk's set-up: every query must still answer as the packet build (which has
    no such exit) and the float64 reference."""
    import trimesh

    m = trimesh.creation.icosphere(subdivisions=2)
    vertices = np.asarray(m.vertices) * [1.5, 1.0, 0.7] + [0.3, -0.2, 0.5]
    scene = pyrt.Scene()
    scene.add_mesh(vertices, np.asarray(m.faces))
    o, d = _lone_mesh_rays(vertices, rng)
    # the same rays with windows that end before the mesh or start after it
    far = np.full(len(o), 20.0)

    def answers():
        out = {f"cast {k}": v for k, v in
               scene.cast_rays(origins=o, directions=d, dtype=dtype).items()}
        out.update({f"ids {k}": v for k, v in scene.cast_rays(
            origins=o, directions=d, dtype=dtype, surface=False).items()})
        out["occluded"] = scene.test_occlusions(origins=o, directions=d, dtype=dtype)
        out["count"] = scene.count_intersections(origins=o, directions=d, dtype=dtype)
        out["before"] = scene.cast_rays(origins=o, directions=d, dtype=dtype, tmax=0.5,
                                        surface=False).hit
        out["after"] = scene.test_occlusions(origins=o, directions=d, dtype=dtype, tmin=far)
        # windows that end just past each hit: the exit must not cut them short
        out["just"] = scene.cast_rays(origins=o, directions=d, dtype=dtype, tmax=just,
                                      surface=False).hit
        return out

    first = scene.cast_rays(origins=o, directions=d, dtype=dtype, surface=False)
    just = np.where(first.hit, first.t_hit * 1.0001, 1.0)

    packets = answers()
    _one_lane(monkeypatch)
    single = answers()
    for key in packets:
        np.testing.assert_array_equal(single[key], packets[key], err_msg=key)
    # and the reference: the same hit or miss wherever a ray is not within 1e-6 of grazing
    valid = slice(0, len(o) - 3)  # the reference's perturbed rays need valid ones
    stable, (t_ref, geom_ref, _, _) = reference.stable_rays(scene.objects, o[valid], d[valid],
                                                            1e-6)
    hit = single["ids hit"][valid]
    assert 100 < hit.sum() < len(o) - 1000  # hits, and many misses for the exit to take
    np.testing.assert_array_equal(hit[stable], (geom_ref >= 0)[stable])
    np.testing.assert_allclose(single["ids t_hit"][valid][stable & hit],
                               t_ref[stable & hit], rtol=1e-5)
    assert not single["before"].any() and not single["after"].any()
    np.testing.assert_array_equal(single["just"], first.hit)
    touching = slice(4000, len(o) - 3)
    assert single["ids hit"][touching].sum() > 0  # rays in the box's face planes do hit
    assert not single["ids hit"][-3:].any()  # invalid rays miss


def test_the_early_exit_over_a_top_level_bvh(dtype, rng, monkeypatch):
    """The same exit over a top-level BVH (256 bounded objects or more): rays that miss the
    objects' union box store misses at once, unless an unbounded object (a plane, outside the
    top level) may still be met."""
    centres = rng.uniform(-3, 3, (300, 3))
    scene = pyrt.Scene()
    scene.add_spheres(centres, 0.2)
    u = rng.normal(size=(5000, 3))
    o = u / np.linalg.norm(u, axis=1)[:, None] * 8.0
    d = np.where(rng.random((5000, 1)) < 0.5, rng.normal(size=(5000, 3)),
                 rng.normal(scale=2.0, size=(5000, 3)) - o)  # half random, half aimed in

    def answers(s):
        return {"ids": s.cast_rays(origins=o, directions=d, dtype=dtype, surface=False),
                "occluded": s.test_occlusions(origins=o, directions=d, dtype=dtype),
                "count": s.count_intersections(origins=o, directions=d, dtype=dtype,
                                               tmax=12.0)}

    with_plane = pyrt.Scene()
    with_plane.add_spheres(centres, 0.2)
    with_plane.add_plane([0, 1, 0], -5)  # below the spheres' box
    packets = [answers(scene), answers(with_plane)]
    _one_lane(monkeypatch)
    assert scene.stats()["bvh_nodes"] > 0
    single = [answers(scene), answers(with_plane)]
    for p, s in zip(packets, single, strict=True):
        for key in ("t_hit", "geometry_ids", "primitive_ids", "hit"):
            np.testing.assert_array_equal(s["ids"][key], p["ids"][key], err_msg=key)
        np.testing.assert_array_equal(s["occluded"], p["occluded"])
        np.testing.assert_array_equal(s["count"], p["count"])
    hit, t = single[0]["ids"].hit, single[0]["ids"].t_hit
    stable, (t_ref, geom_ref, _, _) = reference.stable_rays(scene.objects, o, d, 1e-6)
    assert 500 < hit.sum() < 4000
    np.testing.assert_array_equal(hit[stable], (geom_ref >= 0)[stable])
    np.testing.assert_allclose(t[stable & hit], t_ref[stable & hit], rtol=1e-5)
    # the plane catches rays that miss every sphere's box and go down
    plane_hits = single[1]["ids"].geometry_ids == 300
    assert plane_hits.sum() > 500 and not hit[plane_hits].all()
