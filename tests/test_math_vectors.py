import numpy as np
import pytest

import pyrt.math as pm


def test_dot_and_cross_of_batches_match_numpy(rng):
    a, b = rng.normal(size=(2, 50, 3))
    np.testing.assert_allclose(pm.dot(a, b), np.einsum("ij,ij->i", a, b), rtol=1e-15)
    # cross product by its defining determinant, written out
    want = np.stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
                     a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                     a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]], axis=1)
    np.testing.assert_allclose(pm.cross(a, b), want, rtol=1e-15)


def test_dot_broadcasts_one_against_many(rng):
    b = rng.normal(size=(7, 3))
    assert pm.dot([1, 0, 0], b).shape == (7,)
    np.testing.assert_array_equal(pm.dot([1, 0, 0], b), b[:, 0])


def test_norm_and_normalize():
    assert pm.norm([3, 4, 12]) == 13
    np.testing.assert_allclose(pm.normalize([[0, 0, 5], [3, 4, 0]]), [[0, 0, 1], [0.6, 0.8, 0]])


def test_normalize_zero_vector_names_argument():
    with pytest.raises(ValueError, match="v must be non-zero"):
        pm.normalize([[1, 0, 0], [0, 0, 0]])


@pytest.mark.parametrize("bad", [[1, 2], [[1, 2, 3, 4]], "abc", [1, np.nan, 0], [np.inf, 0, 0]])
def test_bad_vectors_are_rejected(bad):
    with pytest.raises((ValueError, TypeError), match="v "):
        pm.normalize(bad)


def test_angle_between_is_accurate_for_nearly_parallel_vectors():
    eps = 1e-9
    assert pm.angle_between([1, 0, 0], [1, eps, 0]) == pytest.approx(eps, rel=1e-12)
    assert pm.angle_between([1, 0, 0], [-1, 0, 0]) == pytest.approx(np.pi)
    assert pm.angle_between([0, 2, 0], [0, 0, 3]) == pytest.approx(np.pi / 2)


def test_project_b_on_a():
    # ‖b→a‖ = ‖b‖ cos θ along â (notes 1.2)
    np.testing.assert_allclose(pm.project([3, 4, 5], [2, 0, 0]), [3, 0, 0])
    a = np.array([1.0, 2.0, 2.0])
    b = np.array([4.0, -1.0, 3.0])
    p = pm.project(b, a)
    assert abs(np.dot(b - p, a)) < 1e-12  # the remainder is perpendicular to a


def test_perpendicular_is_unit_and_orthogonal_even_along_axes(rng):
    vs = np.concatenate([np.eye(3), -np.eye(3), rng.normal(size=(100, 3)), [[1e-30, 0, 0]]])
    p = pm.perpendicular(vs)
    np.testing.assert_allclose(np.linalg.norm(p, axis=1), 1, rtol=1e-14)
    assert np.all(np.abs(np.einsum("ij,ij->i", p, vs / np.linalg.norm(vs, axis=1)[:, None]))
                  < 1e-14)


def test_orthonormal_frame_is_orthonormal_and_right_handed(rng):
    look = rng.normal(size=(200, 3))
    up = rng.normal(size=(200, 3))
    u, v, w = pm.orthonormal_frame(look, up)
    for x in (u, v, w):
        np.testing.assert_allclose(np.linalg.norm(x, axis=1), 1, rtol=1e-14)
    for x, y in ((u, v), (v, w), (w, u)):
        assert np.abs(np.einsum("ij,ij->i", x, y)).max() < 1e-14
    np.testing.assert_allclose(np.cross(u, v), w, atol=1e-14)
    # w lies along look, v in the plane of look and up, on up's side
    np.testing.assert_allclose(w, look / np.linalg.norm(look, axis=1)[:, None], rtol=1e-14)
    assert np.all(np.einsum("ij,ij->i", v, up) > -1e-12)


def test_orthonormal_frame_povray_camera_axes():
    # POV-Ray's default camera looks along +z with sky +y: right is +x, up is +y.
    u, v, w = pm.orthonormal_frame([0, 0, 1], [0, 1, 0])
    np.testing.assert_array_equal(u, [1, 0, 0])
    np.testing.assert_array_equal(v, [0, 1, 0])


def test_orthonormal_frame_rejects_parallel_up():
    with pytest.raises(ValueError, match="up must not be parallel"):
        pm.orthonormal_frame([0, 2, 0], [0, 1, 0])


def test_change_of_basis_gives_frame_coordinates(rng):
    u, v, w = pm.orthonormal_frame([1, 2, 3], [0, 1, 0])
    r = pm.change_of_basis(u, v, w)
    p = rng.normal(size=3)
    np.testing.assert_allclose(r @ p, [u @ p, v @ p, w @ p], rtol=1e-15)
    # p = (p·u)u + (p·v)v + (p·w)w (notes 1.2)
    np.testing.assert_allclose(r.T @ (r @ p), p, rtol=1e-14)
