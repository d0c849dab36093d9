"""Vectors (notes 1.2): dot, cross, norms, angles, projections, perpendiculars and frames.

Every function takes one vector ``(3,)`` or a batch ``(..., 3)`` (broadcasting like numpy) and
returns float64. The cross product is the ordinary formula ``a × b = (ay bz − az by, …)``: in a
right-handed world it follows the right-hand rule, in POV-Ray's left-handed world the left-hand
rule, with the same numbers.
"""

from __future__ import annotations

import numpy as np

from ._validate import as_real_array, nonzero_norm


def dot(a, b) -> np.ndarray:
    """``a·b = ax bx + ay by + az bz`` along the last axis (a scalar per pair, ERRATA 2)."""
    a = as_real_array("a", a, last=(3,))
    b = as_real_array("b", b, last=(3,))
    return np.sum(a * b, axis=-1)


def cross(a, b) -> np.ndarray:
    """``a × b``; ``x × y = z``, ``y × z = x``, ``z × x = y`` and ``z × y = −x`` (ERRATA 1.2)."""
    a = as_real_array("a", a, last=(3,))
    b = as_real_array("b", b, last=(3,))
    return np.cross(a, b)


def norm(v) -> np.ndarray:
    """Euclidean length ``‖v‖``."""
    v = as_real_array("v", v, last=(3,))
    return np.sqrt(np.sum(v * v, axis=-1))


def normalize(v) -> np.ndarray:
    """``v / ‖v‖``; ValueError for a zero vector (it has no direction)."""
    v = as_real_array("v", v, last=(3,))
    return v / nonzero_norm("v", v)[..., None]


def angle_between(a, b) -> np.ndarray:
    """The angle in radians, in [0, π], computed as ``atan2(‖a×b‖, a·b)``: accurate for
    nearly parallel vectors, where ``acos`` of a dot product loses half the digits."""
    a = as_real_array("a", a, last=(3,))
    b = as_real_array("b", b, last=(3,))
    nonzero_norm("a", a)
    nonzero_norm("b", b)
    c = np.cross(a, b)
    return np.arctan2(np.sqrt(np.sum(c * c, axis=-1)), np.sum(a * b, axis=-1))


def project(b, a) -> np.ndarray:
    """The projection of b on a: ``(a·b / ‖a‖²) a`` (notes 1.2); ValueError for a zero ``a``."""
    a = as_real_array("a", a, last=(3,))
    b = as_real_array("b", b, last=(3,))
    n = nonzero_norm("a", a)
    return (np.sum(a * b, axis=-1) / (n * n))[..., None] * a


def complete_perpendicular(v1, v2a, v2b) -> np.ndarray:
    """The notes' construction of a vector perpendicular to ``v1``: choose its first two
    components ``v2a``, ``v2b`` and solve ``v1·v2 = 0`` for the third,
    ``v2c = −(v1a v2a + v1b v2b) / v1c`` (ERRATA 1.2). Needs ``v1c ≠ 0``."""
    v1 = as_real_array("v1", v1, last=(3,))
    v2a = as_real_array("v2a", v2a)
    v2b = as_real_array("v2b", v2b)
    if np.any(v1[..., 2] == 0):
        raise ValueError("v1 must have a non-zero third component (v1c) for this construction")
    v2c = -(v1[..., 0] * v2a + v1[..., 1] * v2b) / v1[..., 2]
    return np.stack(np.broadcast_arrays(v2a, v2b, v2c), axis=-1)


def perpendicular(v) -> np.ndarray:
    """A unit vector perpendicular to ``v``, for any non-zero ``v``: the cross product with
    the coordinate axis least aligned with ``v``, which never degenerates."""
    v = as_real_array("v", v, last=(3,))
    nonzero_norm("v", v)
    axis = np.zeros_like(v)
    np.put_along_axis(axis, np.argmin(np.abs(v), axis=-1)[..., None], 1.0, axis=-1)
    p = np.cross(v, axis)
    return p / np.sqrt(np.sum(p * p, axis=-1))[..., None]


def orthonormal_frame(look, up) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The frame (u, v, w) of notes 1.2 from a direction ``look`` (a) and an ``up`` (b):

    ``w = a/‖a‖``, ``u = b×w / ‖b×w‖``, ``v = w×u``; unit, mutually orthogonal, ``u × v = w``.
    With POV-Ray's camera (a = look direction, b = sky) u is the right vector and v the up
    vector; gluLookAt passes ``a = eye − center``. ValueError if ``up`` is parallel to ``look``.
    """
    a = as_real_array("look", look, last=(3,))
    b = as_real_array("up", up, last=(3,))
    w = a / nonzero_norm("look", a)[..., None]
    bw = np.cross(b, w)
    n = np.sqrt(np.sum(bw * bw, axis=-1))
    if np.any(n <= 1e-12 * np.sqrt(np.sum(b * b, axis=-1))):
        raise ValueError("up must not be parallel to look (the frame is undefined)")
    u = bw / n[..., None]
    v = np.cross(w, u)
    return u, v, w


def change_of_basis(u, v, w) -> np.ndarray:
    """``R_uvw``: the 3x3 matrix whose rows are u, v, w, so ``R_uvw·p = (u·p, v·p, w·p)``
    are p's coordinates in an orthonormal frame (notes 4.2.1, ERRATA)."""
    u = as_real_array("u", u, last=(3,))
    v = as_real_array("v", v, last=(3,))
    w = as_real_array("w", w, last=(3,))
    return np.stack(np.broadcast_arrays(u, v, w), axis=-2)
