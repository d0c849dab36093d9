"""Every ERRATA.md row for the notes' chapters 1–4. Each test checks pyrt against the correct
math and also shows that the notes' printed version would have failed the same check."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import pyrt.math as pm

X, Y, Z = np.eye(3)


# --- Vectors and matrices -----------------------------------------------------------------

def test_cross_table_z_cross_y_is_minus_x():
    np.testing.assert_array_equal(pm.cross(Z, Y), -X)
    assert not np.array_equal(pm.cross(X, Y), -X)  # printed: "x × y = −x"


def test_frame_u_cross_v_is_w_not_a_dot_product():
    u, v, w = pm.orthonormal_frame([0.3, -1, 2], [0, 1, 0])
    np.testing.assert_allclose(pm.cross(u, v), w, atol=1e-15)
    assert abs(pm.dot(u, v)) < 1e-15  # printed "u • v = w": a scalar 0 is no unit vector w


def test_perpendicular_third_component():
    v1 = np.array([2.0, -3.0, 4.0])
    v2 = pm.complete_perpendicular(v1, 1.5, 2.5)
    assert pm.dot(v1, v2) == pytest.approx(0, abs=1e-14)
    # printed: v2c = −v1a·v2a + v1b·v2b·v1c (or times v1c): not perpendicular
    for printed in (-v1[0] * 1.5 + v1[1] * 2.5 * v1[2], (-v1[0] * 1.5 + v1[1] * 2.5) * v1[2]):
        assert abs(pm.dot(v1, [1.5, 2.5, printed])) > 1


def test_transpose_of_product_reverses_the_order(rng):
    a, b = rng.normal(size=(2, 4, 4))
    ab = pm.compose(a, b)
    np.testing.assert_allclose(ab.T, pm.compose(b.T, a.T), rtol=1e-13)
    assert not np.allclose(ab.T, pm.compose(a.T, b.T))  # printed (AB)ᵀ = AᵀBᵀ


def test_dot_product_as_matrices_is_a_scalar():
    a, b = np.array([1.0, 2.0, 3.0]), np.array([4.0, -5.0, 6.0])
    assert np.ndim(pm.dot(a, b)) == 0
    assert pm.dot(a, b) == (a[None, :] @ b[:, None]).item() == 12
    assert not np.array_equal(np.atleast_1d(pm.dot(a, b)), a * b)  # printed: [xaxb yayb zazb]


def test_mirror_about_the_y_axis():
    m = pm.scale([-1, 1, 1])[:2, :2]
    np.testing.assert_array_equal(m, [[-1, 0], [0, 1]])
    printed = np.array([[-1, 0], [1, 1]])
    p = np.array([2.0, 3.0])
    assert np.array_equal(m @ p, [-2, 3])  # the mirror keeps y
    assert not np.array_equal(printed @ p, [-2, 3])


def test_3d_scale_uses_sz_on_the_third_axis():
    np.testing.assert_array_equal(np.diag(pm.scale([2, 3, 5])), [2, 3, 5, 1])
    np.testing.assert_array_equal(pm.transform_points(pm.scale([2, 3, 5]), [1, 1, 1]), [2, 3, 5])


def test_change_of_frame_uses_whole_vector_dot_products(rng):
    u, v, w = pm.orthonormal_frame(rng.normal(size=3), rng.normal(size=3))
    p = rng.normal(size=3)
    got = pm.change_of_basis(u, v, w) @ p
    np.testing.assert_allclose(got, [u @ p, v @ p, w @ p], rtol=1e-14)
    printed = np.array([u[0] * p[0], v[1] * p[1], w[2] * p[2]])  # "u•xp, v•yp, w•zp"
    assert not np.allclose(got, printed)


@pytest.mark.parametrize("make", [lambda: pm.translate([1, 2, 3]), lambda: pm.rotate_axis(
    [1, 1, 1], 0.4), lambda: pm.scale([2, 3, 4]), lambda: pm.povray_rotate([10, 20, 30])])
def test_affine_last_row_is_0001(make):
    np.testing.assert_array_equal(make()[3], [0, 0, 0, 1])  # printed: [0 0 0 0]
    assert pm.is_affine(make())


def test_rotation_after_translation_block_form():
    r = pm.rotate_axis([0.2, 1, -0.4], 0.9)
    t = np.array([1.0, -2.0, 3.0])
    m = pm.compose(r, pm.translate(t))  # first translate, then rotate
    np.testing.assert_allclose(m[:3, 3], r[:3, :3] @ t, rtol=1e-14)
    np.testing.assert_array_equal(m[3], [0, 0, 0, 1])  # a 1x3 zero row, then 1


@pytest.mark.parametrize("w", [2.0, 0.5, -3.0])
def test_homogeneous_point_scaled_by_any_nonzero_w_is_the_same_point(w):
    p = np.array([1.0, -2.0, 4.0])
    np.testing.assert_allclose(pm.from_homogeneous(w * pm.to_homogeneous(p)), p, rtol=1e-15)


def test_homogeneous_w_zero_is_rejected():
    with pytest.raises(ValueError, match="h has w = 0"):
        pm.from_homogeneous([1, 2, 3, 0])


# --- Camera and projection ----------------------------------------------------------------

def test_look_at_translates_by_minus_eye():
    eye = np.array([3.0, 1.0, -2.0])
    m = pm.look_at(eye, [0, 0, 0], [0, 1, 0])
    np.testing.assert_allclose(pm.transform_points(m, eye), 0, atol=1e-15)
    # printed: translation +eye before the rotation
    rot = m.copy()
    rot[:3, 3] = 0
    printed = rot @ pm.translate(eye)
    assert not np.allclose(pm.transform_points(printed, eye), 0)
    # the final matrix of the notes (−u·e, −v·e, −w·e) is right
    np.testing.assert_allclose(m[:3, 3], -(m[:3, :3] @ eye), rtol=1e-15)


def test_glortho_translation_divides_by_the_widths():
    l, r, b, t, n, f = 1.0, 5.0, -1.0, 3.0, 2.0, 12.0
    m = pm.ortho(l, r, b, t, n, f)
    np.testing.assert_allclose(m[:3, 3], [-(r + l) / (r - l), -(t + b) / (t - b),
                                         -(f + n) / (f - n)])
    assert m[2, 2] == -2 / (f - n)
    printed = [-(r + l) / 2, -(t + b) / 2, -(f + n) / 2]
    assert not np.allclose(m[:3, 3], printed)


def test_gluperspective_entries():
    m = pm.perspective(90, 1, 1, 3)
    np.testing.assert_allclose(m, [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, -2, -3], [0, 0, -1, 0]],
                               atol=1e-15)


# --- Quaternions --------------------------------------------------------------------------

def test_product_real_part_in_one_naming(rng):
    q1, q2 = rng.normal(size=(2, 4))
    a1, a2, a3, a4 = q1
    b1, b2, b3, b4 = q2
    real = pm.quat_multiply(q1, q2)[0]
    assert real == pytest.approx(a1 * b1 - a2 * b2 - a3 * b3 - a4 * b4, rel=1e-14)
    # scipy as an independent check of the whole product (for unit quaternions)
    u1, u2 = q1 / np.linalg.norm(q1), q2 / np.linalg.norm(q2)
    s = (Rotation.from_quat(np.roll(u1, -1)) * Rotation.from_quat(np.roll(u2, -1))).as_quat()
    got = pm.quat_multiply(u1, u2)
    assert np.allclose(got, np.roll(s, 1)) or np.allclose(got, -np.roll(s, 1))
    printed_mixed = a1 * a2 - b1 * b2 - a3 * b3 - a4 * b4  # the first naming mixed in
    assert not np.isclose(real, printed_mixed)


def test_inverse_is_conjugate_over_squared_norm():
    q = np.array([0.5, 1.0, -2.0, 3.0])
    np.testing.assert_allclose(pm.quat_multiply(q, pm.quat_inverse(q)), [1, 0, 0, 0], atol=1e-15)
    printed = q / np.sum(q * q)  # a / n(a)²
    assert not np.allclose(pm.quat_multiply(q, printed), [1, 0, 0, 0])


def test_heading_formula_needs_2qd_squared(rng):
    h = rng.uniform(-3, 3, 200)
    a = rng.uniform(-1.4, 1.4, 200)
    b = rng.uniform(-3, 3, 200)
    q = pm.quat_from_euler(h, a, b)
    h2, _, _ = pm.quat_to_euler(q)
    np.testing.assert_allclose(h2, h, atol=1e-13)
    w, x, y, z = q.T
    printed = np.arctan2(2 * y * w - 2 * x * z, 1 - 2 * y**2 - z**2)
    assert np.abs(printed - h).max() > 0.1


@pytest.mark.parametrize("sign", [1, -1])
def test_poles_heading_is_twice_atan2_of_qb_qa_and_bank_zero(sign):
    q = pm.quat_from_euler(0.4, sign * np.pi / 2, 0.9)
    h, a, b = pm.quat_to_euler(q)
    assert b == 0
    assert h == pytest.approx(sign * 2 * np.arctan2(q[1], q[0]), abs=1e-14)
    np.testing.assert_allclose(pm.quat_to_matrix(pm.quat_from_euler(h, a, b)),
                               pm.quat_to_matrix(q), atol=1e-14)


def test_rotation_of_a_vector_is_q_v_qbar():
    q = pm.quat_from_axis_angle([0, 1, 0], np.pi / 2)
    v = np.array([1.0, 0.0, 0.0])
    pure = np.concatenate([[0.0], v])
    by_hand = pm.quat_multiply(pm.quat_multiply(q, pure), pm.quat_conjugate(q))[1:]
    np.testing.assert_allclose(pm.quat_rotate(q, v), by_hand, atol=1e-15)
    np.testing.assert_allclose(by_hand, [0, 0, -1], atol=1e-15)  # right-hand rule about +y
