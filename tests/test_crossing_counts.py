"""count_intersections and list_intersections on meshes: a ray through a shared edge or vertex
crosses the surface once there, not once per face that holds the point (trimesh#2317-style
double counts break inside/outside parity). References: the exact geometry of the cases
(rays from a sphere's centre cross it once; a line through a convex solid crosses twice; a
ray touching a ridge from outside never enters it) and an analytic point-in-sphere test."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import pyrt
from pyrt import queries


@pytest.fixture(params=["packets", "one lane"])
def lanes(request, monkeypatch):
    """Both builds: the CPU's packets and the one-ray-per-work-item build GPUs run."""
    if request.param == "one lane":
        monkeypatch.setattr(queries, "lanes", lambda cd, precision="float32": 1)
    return request.param


def _mesh_scene(mesh) -> pyrt.Scene:
    s = pyrt.Scene()
    s.add_mesh(np.asarray(mesh.vertices), np.asarray(mesh.faces))
    return s


def _counts_and_lists(scene, o, d, dtype, cd):
    n = scene.count_intersections(origins=o, directions=d, dtype=dtype, device=cd)
    listed = scene.list_intersections(origins=o, directions=d, dtype=dtype, device=cd)
    np.testing.assert_array_equal(np.diff(listed.ray_splits), n.reshape(-1))
    return n, listed


def test_rays_through_vertices_and_edges_cross_once(dtype, cd, lanes):
    m = trimesh.creation.icosphere(subdivisions=2)
    scene = _mesh_scene(m)
    v, e = np.asarray(m.vertices), np.asarray(m.edges_unique)
    targets = np.concatenate([v, (v[e[:, 0]] + v[e[:, 1]]) / 2])  # 162 vertices, 480 edges
    # from the centre: one crossing, at the vertex (5 or 6 faces hold it) or the edge (2)
    n, listed = _counts_and_lists(scene, np.zeros(3), targets, dtype, cd)
    assert (n == 1).all()
    np.testing.assert_allclose(listed.t_hit, 1.0, rtol=0.03)  # |target| 0.95 .. 1 of |d|
    # through the whole solid: in at the vertex or edge, out at the opposite side
    n, listed = _counts_and_lists(scene, -2 * targets, targets, dtype, cd)
    assert (n == 2).all()
    t = listed.t_hit.reshape(-1, 2)
    assert (t[:, 0] < 2).all()
    assert (t[:, 1] > 2).all()
    # the closest hit is unchanged: every face that holds the point may report it
    assert scene.cast_rays(origins=-2 * targets, directions=targets, dtype=dtype,
                           device=cd).hit.all()


def test_cube_diagonals_corners_and_ridges(dtype, cd, lanes):
    box = trimesh.creation.box(extents=(1, 1, 1))
    box.apply_translation([0.5, 0.5, 0.5])  # [0, 1]^3, each face split along a diagonal
    scene = _mesh_scene(box)
    # vertical rays through the z faces' interiors, both diagonals among them: one of them is
    # the edge the two triangles of each face share (exact coordinates: edge functions 0)
    g = np.arange(1, 16) / 16
    diagonals = np.concatenate([np.stack([g, g], 1), np.stack([g, 1 - g], 1)])
    interior = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    xy = np.concatenate([diagonals, interior])
    o = np.concatenate([xy, np.full((len(xy), 1), -1.0)], 1)
    for d in ([0, 0, 1], [0, 0, 3]):  # any length
        n, _ = _counts_and_lists(scene, o, np.array([d], float), dtype, cd)
        assert (n == 2).all()
    # the same on the x and y faces
    n, _ = _counts_and_lists(scene, o[:, [2, 0, 1]], [[1, 0, 0]], dtype, cd)
    assert (n == 2).all()
    n, _ = _counts_and_lists(scene, o[:, [1, 2, 0]], [[0, 1, 0]], dtype, cd)
    assert (n == 2).all()
    # the body diagonals, in at one corner (3 faces, up to 6 triangles meet) and out at the
    # opposite one
    corners = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    far = 1 - corners
    n, listed = _counts_and_lists(scene, corners - (far - corners), far - corners, dtype, cd)
    assert (n == 2).all()
    np.testing.assert_allclose(listed.t_hit.reshape(-1, 2), [[1, 2]] * 4, rtol=1e-6)
    # a ray that touches a ridge (the edge x = y = 1) from outside never enters: an even count
    n, _ = _counts_and_lists(scene, [[2, 0, 0.5], [2, 0, 0.25]], [[-1, 1, 0]], dtype, cd)
    assert (n % 2 == 0).all()


def test_crossing_parity_tells_inside_from_outside(dtype, cd, lanes, rng):
    """Rays aimed exactly at the mesh's vertices from points inside and outside it: an odd
    count exactly for the points inside (the sphere's radius 1, points kept away from the
    band between the facets and the sphere)."""
    m = trimesh.creation.icosphere(subdivisions=3)
    scene = _mesh_scene(m)
    v = np.asarray(m.vertices)
    p = rng.uniform(-1.6, 1.6, size=(400, 3))
    r = np.linalg.norm(p, axis=1)
    p = p[(r < 0.95) | (r > 1.05)]
    inside = np.linalg.norm(p, axis=1) < 1
    aim = v[rng.integers(0, len(v), size=len(p))]
    n, _ = _counts_and_lists(scene, p, aim - p, dtype, cd)
    np.testing.assert_array_equal(n % 2 == 1, inside)
    assert inside.sum() > 20
    assert (~inside).sum() > 20
