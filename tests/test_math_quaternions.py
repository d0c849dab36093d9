"""Quaternions against scipy.spatial.transform (which stores (x, y, z, w), scalar last)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import pyrt.math as pm


def to_scipy(q):
    return Rotation.from_quat(np.roll(q, -1, axis=-1))


def from_scipy(r):
    return np.roll(r.as_quat(), 1, axis=-1)


def same_rotation(q1, q2, atol=1e-14):
    """q and −q are one rotation."""
    d = np.minimum(np.abs(q1 - q2).max(axis=-1), np.abs(q1 + q2).max(axis=-1))
    return np.all(d < atol)


def test_product_matches_scipy_composition(rng):
    r1, r2 = Rotation.random(100, random_state=1), Rotation.random(100, random_state=2)
    got = pm.quat_multiply(from_scipy(r1), from_scipy(r2))
    assert same_rotation(got, from_scipy(r1 * r2))


def test_product_of_units_i_j_k():
    i, j, k = np.eye(4)[1], np.eye(4)[2], np.eye(4)[3]
    np.testing.assert_array_equal(pm.quat_multiply(i, j), k)
    np.testing.assert_array_equal(pm.quat_multiply(j, i), -k)
    np.testing.assert_array_equal(pm.quat_multiply(pm.quat_multiply(i, j), k), [-1, 0, 0, 0])


def test_conjugate_norm_inverse_of_non_unit_quaternion():
    q = np.array([1.0, 2.0, -3.0, 0.5])
    np.testing.assert_array_equal(pm.quat_conjugate(q), [1, -2, 3, -0.5])
    assert pm.quat_norm(q) == pytest.approx(np.sqrt(14.25))
    np.testing.assert_allclose(pm.quat_multiply(q, pm.quat_inverse(q)), [1, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(pm.quat_multiply(pm.quat_inverse(q), q), [1, 0, 0, 0], atol=1e-15)
    with pytest.raises(ValueError, match="q must be non-zero"):
        pm.quat_inverse([0, 0, 0, 0])


def test_axis_angle_both_ways_against_scipy(rng):
    axes = rng.normal(size=(50, 3))
    angles = rng.uniform(0, np.pi, 50)
    q = pm.quat_from_axis_angle(axes, angles)
    unit = axes / np.linalg.norm(axes, axis=1)[:, None]
    assert same_rotation(q, from_scipy(Rotation.from_rotvec(unit * angles[:, None])))
    axis, angle = pm.quat_to_axis_angle(q)
    np.testing.assert_allclose(angle, angles, atol=1e-13)
    np.testing.assert_allclose(axis, unit, atol=1e-13)


def test_rotating_vectors_matches_scipy_and_rotate_axis(rng):
    r = Rotation.random(30, random_state=3)
    v = rng.normal(size=(30, 3))
    q = from_scipy(r)
    np.testing.assert_allclose(pm.quat_rotate(q, v), r.apply(v), atol=1e-14)
    np.testing.assert_allclose(pm.quat_rotate(3.0 * q, v), r.apply(v), atol=1e-14)  # any norm
    q1 = pm.quat_from_axis_angle([1, 2, 3], 0.8)
    np.testing.assert_allclose(pm.quat_rotate(q1, v),
                               pm.transform_directions(pm.rotate_axis([1, 2, 3], 0.8), v),
                               atol=1e-14)


def test_matrix_both_ways_against_scipy_including_half_turns():
    r = Rotation.random(200, random_state=4)
    half_turns = Rotation.from_rotvec(np.pi * np.eye(3))  # w = 0: the trace pivot fails there
    r = Rotation.concatenate([r, half_turns, Rotation.identity()])
    q = from_scipy(r)
    np.testing.assert_allclose(pm.quat_to_matrix(q), r.as_matrix(), atol=1e-14)
    assert same_rotation(pm.quat_from_matrix(r.as_matrix()), q)
    m4 = np.zeros((len(r), 4, 4))
    m4[:, :3, :3] = r.as_matrix()
    m4[:, 3, 3] = 1
    assert same_rotation(pm.quat_from_matrix(m4), q)


def test_quat_from_matrix_rejects_non_rotations():
    with pytest.raises(ValueError, match="m must be a rotation matrix"):
        pm.quat_from_matrix(np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(ValueError, match="m must be a rotation matrix"):
        pm.quat_from_matrix(2 * np.eye(3))


def test_slerp_matches_scipy_and_handles_nearby_and_opposite_ends():
    from scipy.spatial.transform import Slerp

    ends = Rotation.random(2, random_state=5)
    ts = np.linspace(0, 1, 11)
    want = from_scipy(Slerp([0, 1], ends)(ts))
    q0, q1 = from_scipy(ends)
    got = pm.quat_slerp(q0, q1, ts)
    assert same_rotation(got, want, atol=1e-13)
    # −q1 is the same rotation: slerp takes the short way either way
    assert same_rotation(pm.quat_slerp(q0, -q1, ts), want, atol=1e-13)
    # nearly equal ends: unit results, no NaN
    near = pm.quat_slerp(q0, q0 + 1e-12, ts)
    np.testing.assert_allclose(np.linalg.norm(near, axis=1), 1, rtol=1e-15)


def test_euler_matches_scipy_intrinsic_yzx(rng):
    # the notes' R = Ry(heading)·Rz(attitude)·Rx(bank): scipy's intrinsic 'YZX'
    h = rng.uniform(-np.pi, np.pi, 300)
    a = rng.uniform(-np.pi / 2, np.pi / 2, 300)
    b = rng.uniform(-np.pi, np.pi, 300)
    q = pm.quat_from_euler(h, a, b)
    assert same_rotation(q, from_scipy(Rotation.from_euler("YZX", np.stack([h, a, b], 1))))
    np.testing.assert_allclose(
        pm.quat_to_matrix(q),
        pm.compose(pm.rotate_y(h), pm.rotate_z(a), pm.rotate_x(b))[:, :3, :3], atol=1e-14)


def test_euler_round_trip_is_exact_to_1e14(rng):
    h = rng.uniform(-np.pi, np.pi, 1000)
    a = rng.uniform(-1.5, 1.5, 1000)
    b = rng.uniform(-np.pi, np.pi, 1000)
    h2, a2, b2 = pm.quat_to_euler(pm.quat_from_euler(h, a, b))
    np.testing.assert_allclose(h2, h, atol=1e-13)
    np.testing.assert_allclose(a2, a, atol=1e-13)
    np.testing.assert_allclose(b2, b, atol=1e-13)


@pytest.mark.parametrize("pole", [np.pi / 2, -np.pi / 2])
def test_euler_at_both_poles_keeps_the_rotation(pole):
    q = pm.quat_from_euler(0.7, pole, 0.3)
    h, a, b = pm.quat_to_euler(q)
    assert a == pytest.approx(pole)
    assert b == 0.0
    # the heading absorbs the bank; the rotation itself is unchanged
    np.testing.assert_allclose(pm.quat_to_matrix(pm.quat_from_euler(h, a, b)),
                               pm.quat_to_matrix(q), atol=1e-14)
    assert h == pytest.approx(np.sign(pole) * 2 * np.arctan2(q[1], q[0]))
