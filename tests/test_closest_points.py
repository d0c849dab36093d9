"""Scene.compute_closest_points / compute_distance / compute_signed_distance against a float64
brute force written another way (the plane projection where it falls inside the face, else
the nearest of the three edge segments, over every face) and against analytic boxes."""

from __future__ import annotations

import numpy as np
import pytest
from test_bvh import icosphere

import pyrt
from pyrt.math import chain, rotate_axis, scale, translate

TOL = {np.float32: 2e-6, np.float64: 1e-13}


def _segment_closest(p, a, b):
    ab = b - a
    t = np.clip(np.einsum("...k,...k", p - a, ab) / np.einsum("...k,...k", ab, ab), 0, 1)
    return a + t[..., None] * ab


def brute_force(points, triangles):
    """(distance, face) of the nearest of ``triangles`` (F, 3, 3) for each point, float64."""
    a, b, c = (triangles[None, :, k] for k in range(3))
    p = points[:, None, :]
    n = np.cross(b - a, c - a)
    n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    proj = p - np.einsum("...k,...k", p - a, n)[..., None] * n
    # inside when proj is on the inner side of all three edges
    inside = np.ones(proj.shape[:2], bool)
    for u, v in ((a, b), (b, c), (c, a)):
        inside &= np.einsum("...k,...k", np.cross(v - u, proj - u), n) >= 0
    best = np.where(inside[..., None], proj, np.nan)
    d = np.where(inside, np.linalg.norm(p - proj, axis=-1), np.inf)
    for u, v in ((a, b), (b, c), (c, a)):
        q = _segment_closest(p, u, v)
        dq = np.linalg.norm(p - q, axis=-1)
        best = np.where((dq < d)[..., None], q, best)
        d = np.minimum(d, dq)
    face = np.argmin(d, axis=1)
    return d[np.arange(len(points)), face], face


def world_triangles(v, f, m=None):
    tri = np.asarray(v, float)[np.asarray(f)]
    if m is not None:
        tri = tri @ m[:3, :3].T + m[:3, 3]
    return tri


@pytest.fixture(scope="module")
def sphere_mesh():
    return icosphere(2)  # 320 faces


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_transformed_meshes_and_instances_equal_the_brute_force(dtype, sphere_mesh, rng):
    v, f = sphere_mesh
    m0 = chain(scale([2.0, 0.5, 1.0]), rotate_axis([1, 2, 3], 40), translate([1, 0, 0]))
    m1 = chain(scale([0.3, 0.3, 1.7]), rotate_axis([0, 1, 0], 75), translate([-3, 1, 2]))
    scene = pyrt.Scene()
    g0 = scene.add_mesh(v, f, transform=m0)
    m2 = chain(scale(2.5), rotate_axis([3, -1, 2], 110), translate([0, -4, 1]))
    g1 = scene.add_instance(g0, m1)  # maps the mesh's own vertices, not m0's
    g2 = scene.add_instance(g0, m2)  # a similarity: searched in the mesh's frame
    tris = [world_triangles(v, f, m) for m in (m0, m1, m2)]
    # points near, inside and far from both
    q = np.concatenate([rng.normal(size=(300, 3)) * 2,
                        rng.normal(size=(100, 3)) * 40,
                        tris[1][rng.integers(0, len(f), 100)].mean(axis=1),
                        tris[2][rng.integers(0, len(f), 100)].mean(axis=1)])
    got = scene.compute_closest_points(q, dtype=dtype)

    want = np.min([brute_force(q, t)[0] for t in tris], axis=0)
    np.testing.assert_allclose(got["distance"], want, rtol=TOL[dtype], atol=TOL[dtype])
    assert set(np.unique(got["geometry_ids"])) == {g0, g1, g2}
    # ties at shared edges and vertices may name either face: check the one reported instead
    tri_all = np.stack(tris)
    mine = tri_all[got["geometry_ids"], got["primitive_ids"]]
    w = 1 - got["primitive_uvs"].sum(axis=1)
    from_uv = (w[:, None] * mine[:, 0] + got["primitive_uvs"][:, :1] * mine[:, 1]
               + got["primitive_uvs"][:, 1:] * mine[:, 2])
    scale_ = 1 + np.abs(q).max(axis=1)
    tol = 50 * np.finfo(dtype).eps * scale_
    assert np.all(np.linalg.norm(from_uv - got["points"], axis=1) < tol)
    assert np.all(got["primitive_uvs"] >= -tol[:, None])
    assert np.all(w >= -tol)
    d_face = np.array([brute_force(q[i:i + 1], mine[i:i + 1])[0][0] for i in range(len(q))])
    np.testing.assert_allclose(d_face, want, rtol=TOL[dtype], atol=TOL[dtype])
    np.testing.assert_allclose(np.linalg.norm(got["points"] - q, axis=1), got["distance"],
                               rtol=TOL[dtype], atol=TOL[dtype])
    n = np.cross(mine[:, 1] - mine[:, 0], mine[:, 2] - mine[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    np.testing.assert_allclose(got["primitive_normals"], n, atol=10 * np.finfo(dtype).eps)
    assert got["points"].dtype == dtype and got["distance"].dtype == dtype


def test_distance_and_its_sign_to_a_rotated_box_are_analytic(rng):
    """A box mesh (trimesh's, 12 faces) scaled by h and rotated: inside −(distance to the
    nearest face), outside |max(|p| − h, 0)| in the box's frame."""
    trimesh = pytest.importorskip("trimesh")
    box = trimesh.creation.box(extents=[2, 2, 2])
    h = np.array([1.0, 0.5, 2.0])
    rot = rotate_axis([1, 1, 0], 30)
    scene = pyrt.Scene()
    scene.add_mesh(box.vertices, box.faces, transform=chain(scale(h), rot, translate([0, 1, 0])))
    q = rng.uniform(-4, 4, size=(2000, 3))
    local = (q - [0, 1, 0]) @ rot[:3, :3]  # the inverse rotation (orthogonal)
    out = np.linalg.norm(np.maximum(np.abs(local) - h, 0), axis=1)
    inner = np.min(h - np.abs(local), axis=1)
    want = np.where(inner > 0, -inner, out)
    got = scene.compute_signed_distance(q, dtype=np.float64)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(scene.compute_distance(q), np.abs(want), rtol=2e-6, atol=2e-6)


def test_a_far_scene_keeps_float32_accuracy(sphere_mesh, rng):
    """A mesh 10^5 away from the origin: float32 distances relative to the mesh's size, as
    the scene's shift keeps them, not to its distance from the origin."""
    v, f = sphere_mesh
    far = np.array([1e5, -2e5, 3e5])
    scene = pyrt.Scene()
    scene.add_mesh(v, f, transform=translate(far))
    q = far + rng.normal(size=(200, 3)) * 1.5
    want, _ = brute_force(q, world_triangles(v, f, translate(far)))
    got = scene.compute_distance(q)
    np.testing.assert_allclose(got, want, atol=1e-3)  # 1e5 * float32 eps ~ 0.01 without it


def test_single_triangles_and_chunks(rng):
    scene = pyrt.Scene()
    a, b, c = [0.0, 0, 0], [1.0, 0, 0], [0.0, 1, 0]
    scene.add_triangle(a, b, c)
    q = rng.normal(size=(500, 3))
    want, _ = brute_force(q, np.array([[a, b, c]]))
    for chunk in (None, 7):
        got = scene.compute_closest_points(q, dtype=np.float64, chunk_size=chunk)
        np.testing.assert_allclose(got["distance"], want, rtol=1e-13, atol=1e-13)
        assert np.all(got["geometry_ids"] == 0) and np.all(got["primitive_ids"] == 0)


def test_shapes_and_an_empty_scene():
    scene = pyrt.Scene()
    q = np.zeros((4, 5, 3))
    got = scene.compute_closest_points(q)
    assert got["points"].shape == (4, 5, 3) and got["distance"].shape == (4, 5)
    assert np.all(np.isinf(got["distance"])) and np.all(got["geometry_ids"] == -1)
    assert np.all(got["primitive_ids"] == -1)
    scene.add_triangle([0, 0, 1], [1, 0, 1], [0, 1, 1])
    got = scene.compute_distance(q)
    assert got.shape == (4, 5)
    np.testing.assert_allclose(got, 1.0, rtol=1e-6)
    assert scene.compute_distance(np.zeros((0, 3))).shape == (0,)


def test_bad_input_is_a_clear_error():
    scene = pyrt.Scene()
    scene.add_triangle([0, 0, 1], [1, 0, 1], [0, 1, 1])
    with pytest.raises(ValueError, match="points"):
        scene.compute_distance(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="points"):
        scene.compute_distance([[0, 0, np.nan]])
    with pytest.raises((TypeError, ValueError), match="points"):
        scene.compute_distance("origin")
    scene.add_sphere([0, 0, 0], 1)
    with pytest.raises(ValueError, match="geometry 1 is a sphere"):
        scene.compute_closest_points(np.zeros((1, 3)))
