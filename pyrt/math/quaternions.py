"""Quaternions ``q = w + x i + y j + z k`` stored as ``(..., 4)`` arrays in (w, x, y, z) order.

Hamilton's convention (``i² = j² = k² = ijk = −1``): for a unit q, the rotation of a vector v is
``q·(0, v)·q̄``, the right-hand-rule rotation of :func:`pyrt.math.rotate_axis` about the same
axis by the same angle. Angles are radians.

Euler angles follow the notes: heading about y, attitude about z, bank about x, with
``R = Ry(heading)·Rz(attitude)·Rx(bank)`` (ERRATA: the heading formula has ``2qd²``; at the
poles heading = ±2·atan2(qb, qa) and bank = 0).
"""

from __future__ import annotations

import numpy as np

from ._validate import as_real_array, nonzero_norm

# Gimbal lock: within this of ±1/2, x·y + z·w is treated as a pole. Far enough from 1/2 that
# the general formulas' atan2 arguments, which vanish there, still hold most of their digits.
POLE_TOLERANCE = 1e-12


def _q(name: str, q) -> np.ndarray:
    return as_real_array(name, q, last=(4,))


def quat_multiply(q1, q2) -> np.ndarray:
    """The Hamilton product ``q1·q2``: real part ``w1w2 − x1x2 − y1y2 − z1z2`` (ERRATA),
    vector part ``w1 v2 + w2 v1 + v1 × v2``."""
    a = _q("q1", q1)
    b = _q("q2", q2)
    w1, v1 = a[..., 0], a[..., 1:]
    w2, v2 = b[..., 0], b[..., 1:]
    w = w1 * w2 - np.sum(v1 * v2, axis=-1)
    v = w1[..., None] * v2 + w2[..., None] * v1 + np.cross(v1, v2)
    return np.concatenate([w[..., None], v], axis=-1)


def quat_conjugate(q) -> np.ndarray:
    """``q̄ = w − x i − y j − z k``."""
    q = _q("q", q)
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quat_norm(q) -> np.ndarray:
    """``n(q) = √(q̄ q) = √(w² + x² + y² + z²)``."""
    q = _q("q", q)
    return np.sqrt(np.sum(q * q, axis=-1))


def quat_normalize(q) -> np.ndarray:
    q = _q("q", q)
    return q / nonzero_norm("q", q)[..., None]


def quat_inverse(q) -> np.ndarray:
    """``q⁻¹ = q̄ / n(q)²`` (ERRATA: the conjugate over the squared norm); ValueError for 0."""
    q = _q("q", q)
    n = nonzero_norm("q", q)
    return quat_conjugate(q) / (n * n)[..., None]


def quat_from_axis_angle(axis, angle) -> np.ndarray:
    """``(cos θ/2, n̂ sin θ/2)``, the rotation by ``angle`` radians about ``axis``."""
    a = as_real_array("axis", axis, last=(3,))
    a = a / nonzero_norm("axis", a)[..., None]
    half = as_real_array("angle", angle)[..., None] / 2
    v = np.sin(half) * a
    w = np.broadcast_to(np.cos(half), (*v.shape[:-1], 1))
    return np.concatenate([w, v], axis=-1)


def quat_to_axis_angle(q) -> tuple[np.ndarray, np.ndarray]:
    """(unit axis, angle in [0, π]) of the rotation of q (normalised first). The identity
    gets the axis +x. ``2·atan2(‖v‖, |w|)`` keeps small angles accurate."""
    q = quat_normalize(q)
    q = np.where(q[..., :1] < 0, -q, q)  # q and −q are the same rotation
    v = q[..., 1:]
    s = np.sqrt(np.sum(v * v, axis=-1))
    angle = 2 * np.arctan2(s, q[..., 0])
    safe = np.where(s[..., None] > 0, v / np.where(s > 0, s, 1)[..., None], [1.0, 0.0, 0.0])
    return safe, angle


def quat_rotate(q, v) -> np.ndarray:
    """``q·(0, v)·q⁻¹``: v rotated by q (q need not be unit; its norm cancels)."""
    q = _q("q", q)
    v = as_real_array("v", v, last=(3,))
    pure = np.concatenate([np.zeros((*v.shape[:-1], 1)), v], axis=-1)
    return quat_multiply(quat_multiply(q, pure), quat_inverse(q))[..., 1:]


def quat_to_matrix(q) -> np.ndarray:
    """The 3x3 rotation matrix of q (normalised first)."""
    w, x, y, z = np.moveaxis(quat_normalize(q), -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def quat_from_matrix(m) -> np.ndarray:
    """The unit quaternion (w ≥ 0) of a rotation matrix ``(..., 3, 3)`` or the 3x3 part of a
    ``(..., 4, 4)``. Shepperd's method: pivot on the largest of w², x², y², z², so no branch
    divides by a small number. ValueError if the matrix is not a rotation (to 1e-6)."""
    m = as_real_array("m", m)
    if m.shape[-2:] == (4, 4):
        m = m[..., :3, :3]
    if m.shape[-2:] != (3, 3):
        raise ValueError(f"m must have shape (..., 3, 3) or (..., 4, 4), got {m.shape}")
    err = np.abs(np.swapaxes(m, -1, -2) @ m - np.eye(3)).max(axis=(-1, -2))
    if np.any(err > 1e-6) or np.any(np.linalg.det(m) <= 0):
        raise ValueError("m must be a rotation matrix (orthonormal, determinant +1)")
    tr = m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2]
    cands = np.stack([
        np.stack([1 + tr, m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0],
                  m[..., 1, 0] - m[..., 0, 1]], -1),
        np.stack([m[..., 2, 1] - m[..., 1, 2], 1 + 2 * m[..., 0, 0] - tr,
                  m[..., 0, 1] + m[..., 1, 0], m[..., 0, 2] + m[..., 2, 0]], -1),
        np.stack([m[..., 0, 2] - m[..., 2, 0], m[..., 0, 1] + m[..., 1, 0],
                  1 + 2 * m[..., 1, 1] - tr, m[..., 1, 2] + m[..., 2, 1]], -1),
        np.stack([m[..., 1, 0] - m[..., 0, 1], m[..., 0, 2] + m[..., 2, 0],
                  m[..., 1, 2] + m[..., 2, 1], 1 + 2 * m[..., 2, 2] - tr], -1),
    ], -2)  # row k is 4·q_k·q, whose k-th entry is 4·q_k²
    pivot = np.argmax(np.stack([1 + tr, 1 + 2 * m[..., 0, 0] - tr, 1 + 2 * m[..., 1, 1] - tr,
                                1 + 2 * m[..., 2, 2] - tr], -1), axis=-1)
    q = np.take_along_axis(cands, pivot[..., None, None], axis=-2)[..., 0, :]
    q = q / np.sqrt(np.sum(q * q, axis=-1))[..., None]
    return np.where(q[..., :1] < 0, -q, q)


def quat_slerp(q0, q1, t) -> np.ndarray:
    """Spherical linear interpolation from q0 (t = 0) to q1 (t = 1) along the shorter arc,
    at constant angular speed. Both are normalised first; nearly equal ends fall back to a
    normalised lerp, where slerp's ``sin θ`` denominator would vanish."""
    a = quat_normalize(_q("q0", q0))
    b = quat_normalize(_q("q1", q1))
    t = as_real_array("t", t)[..., None]
    d = np.sum(a * b, axis=-1, keepdims=True)
    b = np.where(d < 0, -b, b)
    d = np.abs(d)
    theta = np.arccos(np.clip(d, -1.0, 1.0))
    s = np.sin(theta)
    close = s < 1e-8
    safe_s = np.where(close, 1.0, s)
    wa = np.where(close, 1 - t, np.sin((1 - t) * theta) / safe_s)
    wb = np.where(close, t, np.sin(t * theta) / safe_s)
    out = wa * a + wb * b
    return out / np.sqrt(np.sum(out * out, axis=-1, keepdims=True))


def quat_from_euler(heading, attitude, bank) -> np.ndarray:
    """The notes' Euler → quaternion (radians): heading about y, attitude about z, bank about x,
    ``R = Ry(heading)·Rz(attitude)·Rx(bank)``."""
    h = as_real_array("heading", heading) / 2
    a = as_real_array("attitude", attitude) / 2
    b = as_real_array("bank", bank) / 2
    c1, s1 = np.cos(h), np.sin(h)
    c2, s2 = np.cos(a), np.sin(a)
    c3, s3 = np.cos(b), np.sin(b)
    w = c1 * c2 * c3 - s1 * s2 * s3
    x = s1 * s2 * c3 + c1 * c2 * s3
    y = s1 * c2 * c3 + c1 * s2 * s3
    z = c1 * s2 * c3 - s1 * c2 * s3
    return np.stack(np.broadcast_arrays(w, x, y, z), axis=-1)


def quat_to_euler(q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(heading, attitude, bank) in radians of q (normalised first), the inverse of
    :func:`quat_from_euler`; attitude in [−π/2, π/2]. At the poles (x·y + z·w = ±1/2) the
    heading absorbs the bank: heading = ±2·atan2(x, w), bank = 0."""
    w, x, y, z = np.moveaxis(quat_normalize(q), -1, 0)
    test = x * y + z * w
    heading = np.arctan2(2 * y * w - 2 * x * z, 1 - 2 * y * y - 2 * z * z)
    attitude = np.arcsin(np.clip(2 * test, -1.0, 1.0))
    bank = np.arctan2(2 * x * w - 2 * y * z, 1 - 2 * x * x - 2 * z * z)
    north = test > 0.5 - POLE_TOLERANCE
    south = test < -0.5 + POLE_TOLERANCE
    heading = np.where(north, 2 * np.arctan2(x, w), np.where(south, -2 * np.arctan2(x, w), heading))
    attitude = np.where(north, np.pi / 2, np.where(south, -np.pi / 2, attitude))
    bank = np.where(north | south, 0.0, bank)
    return heading, attitude, bank
