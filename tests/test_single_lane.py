"""The one-ray-per-work-item build (PYRT_LANES=1) that GPUs run (queries.lanes): every query and
the renderer must give the packet build's answers. No GPU here, so the CPU device runs it with
queries.lanes patched to 1; besides the GPU path, this is the build incoherent batches in BVH
scenes use, which the other tests reach only through meshes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pyrt
import pyrt.renderer as pr
from pyrt import pack, queries, reference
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


@pytest.mark.parametrize("path", [EXAMPLES / "torus.toml",
                                  EXAMPLES.parent / "tests" / "scenes" / "spherical.toml"],
                         ids=["torus", "spherical-camera"])
def test_renders_give_the_packet_builds_image(monkeypatch, path):
    desc = pyrt.load_scene(path)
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
    """Rays at a lone mesh that test the kernels' early exit (scene.cl,
    pyrt_misses_everything): most miss its box; some run in the planes of the box's faces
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


@pytest.mark.parametrize("placed", [False, True], ids=["as is", "transformed"])
def test_a_lone_meshs_early_exit(dtype, rng, monkeypatch, placed):
    """Work-items whose rays all miss a lone mesh's bounding sphere, or an untransformed one's
    root box, store misses before the walk's set-up: every query must answer as for the same
    mesh beside a far, never-met sphere (two objects: no exit), in the packet and the one-lane
    build, and as the float64 reference does."""
    import trimesh

    m = trimesh.creation.icosphere(subdivisions=2)
    vertices = np.asarray(m.vertices) * [1.5, 1.0, 0.7] + [0.3, -0.2, 0.5]
    xf = povray_rotate([20, 35, -10]) @ scale([1.2, 0.8, 1.0]) if placed else None
    scene = pyrt.Scene()
    scene.add_mesh(vertices, np.asarray(m.faces), transform=xf)
    no_exit = pyrt.Scene()
    no_exit.add_mesh(vertices, np.asarray(m.faces), transform=xf)
    no_exit.add_sphere([1e4, 1e4, 1e4], 1e-3)
    world = vertices if xf is None else vertices @ xf[:3, :3].T + xf[:3, 3]
    o, d = _lone_mesh_rays(world, rng)
    far = np.full(len(o), 20.0)  # windows that start after the mesh
    first = scene.cast_rays(origins=o, directions=d, dtype=dtype, surface=False)
    just = np.where(first.hit, first.t_hit * 1.0001, 1.0)  # windows ending just past the hit

    def answers(s):
        out = {f"cast {k}": v for k, v in
               s.cast_rays(origins=o, directions=d, dtype=dtype).items()}
        out.update({f"ids {k}": v for k, v in s.cast_rays(
            origins=o, directions=d, dtype=dtype, surface=False).items()})
        out["occluded"] = s.test_occlusions(origins=o, directions=d, dtype=dtype)
        out["count"] = s.count_intersections(origins=o, directions=d, dtype=dtype)
        out["before"] = s.cast_rays(origins=o, directions=d, dtype=dtype, tmax=0.5,
                                    surface=False).hit
        out["after"] = s.test_occlusions(origins=o, directions=d, dtype=dtype, tmin=far)
        out["just"] = s.cast_rays(origins=o, directions=d, dtype=dtype, tmax=just,
                                  surface=False).hit
        return out

    runs = [answers(scene), answers(no_exit)]
    _one_lane(monkeypatch)
    runs += [answers(scene), answers(no_exit)]
    assert not (runs[1]["ids geometry_ids"] == 1).any()  # the far sphere is never met
    for run in runs[1:]:
        for key in runs[0]:
            np.testing.assert_array_equal(run[key], runs[0][key], err_msg=key)
    single = runs[2]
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
    top level) may still be met. Answers as the loop over the objects (no top level, no exit)
    and the reference give."""
    centres = rng.uniform(-3, 3, (300, 3))
    u = rng.normal(size=(5000, 3))
    o = u / np.linalg.norm(u, axis=1)[:, None] * 8.0
    d = np.where(rng.random((5000, 1)) < 0.5, rng.normal(size=(5000, 3)),
                 rng.normal(scale=2.0, size=(5000, 3)) - o)  # half random, half aimed in

    def scenes():
        spheres, with_plane = pyrt.Scene(), pyrt.Scene()
        for s in (spheres, with_plane):
            s.add_spheres(centres, 0.2)
        with_plane.add_plane([0, 1, 0], -5)  # below the spheres' box
        return spheres, with_plane

    def answers(s):
        hits = s.cast_rays(origins=o, directions=d, dtype=dtype, surface=False)
        return {**{k: hits[k] for k in ("t_hit", "geometry_ids", "primitive_ids", "hit")},
                "occluded": s.test_occlusions(origins=o, directions=d, dtype=dtype),
                "count": s.count_intersections(origins=o, directions=d, dtype=dtype,
                                               tmax=12.0)}

    top = scenes()
    runs = [[answers(s) for s in top]]
    assert top[0].stats()["bvh_nodes"] > 0  # the top level
    _one_lane(monkeypatch)
    runs.append([answers(s) for s in top])
    monkeypatch.setattr(pack, "TOP_LEVEL_MIN", 10**9)  # the plain loop: no exit
    loop = scenes()
    runs.append([answers(s) for s in loop])
    assert loop[0].stats()["bvh_nodes"] == 0
    for run in runs[1:]:
        for mine, theirs in zip(run, runs[0], strict=True):
            for key in theirs:
                np.testing.assert_array_equal(mine[key], theirs[key], err_msg=key)
    hit, t = runs[1][0]["hit"], runs[1][0]["t_hit"]
    stable, (t_ref, geom_ref, _, _) = reference.stable_rays(top[0].objects, o, d, 1e-6)
    assert 500 < hit.sum() < 4000
    np.testing.assert_array_equal(hit[stable], (geom_ref >= 0)[stable])
    np.testing.assert_allclose(t[stable & hit], t_ref[stable & hit], rtol=1e-5)
    # the plane catches rays that miss every sphere's box and go down
    plane_hits = runs[1][1]["geometry_ids"] == 300
    assert plane_hits.sum() > 500 and not hit[plane_hits].all()


def test_a_rays_answer_does_not_depend_on_its_packet(rng):
    """The float32 face test redoes its edge functions in double where one rounds to 0 (a ray
    through a vertex or an edge): only in the lanes that need it, so that a ray's t and uv are
    the same beside such a ray as without it (they differed by an ulp before, and so from the
    one-lane build's)."""
    import trimesh

    m = trimesh.creation.icosphere(subdivisions=2)
    scene = pyrt.Scene()
    scene.add_mesh(np.asarray(m.vertices) * [1.3, 0.9, 1.1] + [0.1, 0.2, 0.3], np.asarray(m.faces))
    v = scene.objects[0].params["vertices"]
    front = v[v[:, 2] < -0.2]  # vertices that rays along +z meet first
    # packets of 16 rays along +z: lane 0 exactly through a vertex (an edge function 0), the
    # others a little beside it, meeting the faces around it
    offsets = np.concatenate([[[0, 0]], rng.uniform(-0.05, 0.05, (15, 2))])
    o = np.repeat(front, 16, axis=0)
    o[:, :2] += np.tile(offsets, (len(front), 1))
    o[:, 2] = -3.0
    d = np.broadcast_to([0.0, 0.0, 1.0], o.shape)
    beside = np.arange(len(o)) % 16 != 0
    together = scene.cast_rays(origins=o, directions=d)
    apart = scene.cast_rays(origins=o[beside], directions=d[beside])
    assert together.hit[beside].all()
    for key in ("t_hit", "primitive_ids", "primitive_uvs"):
        np.testing.assert_array_equal(together[key][beside], apart[key], err_msg=key)
