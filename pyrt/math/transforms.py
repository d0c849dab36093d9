"""4x4 affine transforms (notes ch. 2–4) in the column-vector convention ``p' = M·p``.

Matrices are float64 arrays of shape ``(4, 4)`` or batches ``(..., 4, 4)``; the last row of an
affine matrix is ``[0 0 0 1]`` (ERRATA, homogeneous coordinates). Angles are in radians here
(POV-Ray's degree-based helpers are in :mod:`pyrt.math.povray`). Rotations are the textbook
right-hand ones (``rotate_z`` sends +x toward +y); the same numbers are POV-Ray's rotations in
its left-handed world.

``compose(A, B, C)`` is the matrix product ``A·B·C`` (C applied first); ``chain(A, B, C)``
applies A first, then B, then C, the order in which POV-Ray SDL reads.
"""

from __future__ import annotations

import numpy as np

from ._validate import as_real_array, nonzero_norm

IDENTITY = np.eye(4)


def _affine(linear: np.ndarray, offset: np.ndarray | None = None) -> np.ndarray:
    shape = np.broadcast_shapes(linear.shape[:-2], () if offset is None else offset.shape[:-1])
    m = np.zeros((*shape, 4, 4))
    m[..., :3, :3] = linear
    if offset is not None:
        m[..., :3, 3] = offset
    m[..., 3, 3] = 1.0
    return m


def translate(t) -> np.ndarray:
    """Translation by ``t = (tx, ty, tz)``."""
    t = as_real_array("t", t, last=(3,))
    return _affine(np.broadcast_to(np.eye(3), (*t.shape[:-1], 3, 3)), t)


def scale(s) -> np.ndarray:
    """Non-uniform scale ``diag(sx, sy, sz)`` (ERRATA 4.1: the third entry is sz); a scalar
    scales uniformly. Negative factors mirror; ``scale([-1, 1, 1])`` mirrors about the y–z
    plane (x → −x)."""
    s = as_real_array("s", s)
    if s.ndim == 0:
        s = np.full(3, float(s))
    if s.shape[-1:] != (3,):
        raise ValueError(f"s must be a number or have shape (..., 3), got {s.shape}")
    linear = np.zeros((*s.shape[:-1], 3, 3))
    for i in range(3):
        linear[..., i, i] = s[..., i]
    return _affine(linear)


def shear(xy: float = 0.0, xz: float = 0.0, yx: float = 0.0, yz: float = 0.0,
          zx: float = 0.0, zy: float = 0.0) -> np.ndarray:
    """Shear: ``x' = x + xy·y + xz·z``, ``y' = yx·x + y + yz·z``, ``z' = zx·x + zy·y + z``."""
    vals = {"xy": xy, "xz": xz, "yx": yx, "yz": yz, "zx": zx, "zy": zy}
    for k, v in vals.items():
        as_real_array(k, v)
    linear = np.array([[1.0, xy, xz], [yx, 1.0, yz], [zx, zy, 1.0]], dtype=np.float64)
    return _affine(linear)


def _axis_rotation(angle, i: int, j: int) -> np.ndarray:
    a = as_real_array("angle", angle)
    c, s = np.cos(a), np.sin(a)
    linear = np.broadcast_to(np.eye(3), (*a.shape, 3, 3)).copy()
    linear[..., i, i] = c
    linear[..., j, j] = c
    linear[..., i, j] = -s
    linear[..., j, i] = s
    return _affine(linear)


def rotate_x(angle) -> np.ndarray:
    """Rotation by ``angle`` radians about x: ``y' = y cos − z sin``, ``z' = y sin + z cos``."""
    return _axis_rotation(angle, 1, 2)


def rotate_y(angle) -> np.ndarray:
    """Rotation about y: ``z' = z cos − x sin``, ``x' = z sin + x cos``."""
    return _axis_rotation(angle, 2, 0)


def rotate_z(angle) -> np.ndarray:
    """Rotation about z: ``x' = x cos − y sin``, ``y' = x sin + y cos``."""
    return _axis_rotation(angle, 0, 1)


def rotate_axis(axis, angle) -> np.ndarray:
    """The notes' R(a, θ) (4.2.2): ``I cos θ + a aᵀ (1 − cos θ) + A* sin θ`` for the unit axis a
    (``axis`` is normalised first; a zero axis is a ValueError) and A* its cross-product
    matrix, so that ``R·b`` rotates b by θ radians about a by the right-hand rule."""
    a = as_real_array("axis", axis, last=(3,))
    a = a / nonzero_norm("axis", a)[..., None]
    theta = as_real_array("angle", angle)
    c = np.cos(theta)[..., None, None]
    s = np.sin(theta)[..., None, None]
    x, y, z = a[..., 0], a[..., 1], a[..., 2]
    zero = np.zeros_like(x)
    star = np.stack([np.stack([zero, -z, y], -1),
                     np.stack([z, zero, -x], -1),
                     np.stack([-y, x, zero], -1)], -2)
    outer = a[..., :, None] * a[..., None, :]
    return _affine(np.eye(3) * c + outer * (1 - c) + star * s)


def compose(*matrices) -> np.ndarray:
    """The matrix product ``M1·M2·…·Mn`` (so Mn acts first on a column vector). Any
    conforming shapes, batches broadcasting."""
    if not matrices:
        return IDENTITY.copy()
    out = as_real_array("matrices[0]", matrices[0])
    for k, m in enumerate(matrices[1:], start=1):
        m = as_real_array(f"matrices[{k}]", m)
        if out.ndim < 2 or m.ndim < 2 or out.shape[-1] != m.shape[-2]:
            raise ValueError(f"matrices[{k}] of shape {m.shape} does not conform with the "
                             f"product so far, of shape {out.shape}")
        out = out @ m
    return out


def chain(*matrices) -> np.ndarray:
    """Transforms applied in the order written: ``chain(A, B)`` is A then B, i.e. ``B·A``."""
    return compose(*reversed(matrices))


def invert(m) -> np.ndarray:
    """The inverse of a 4x4 transform; ValueError if ``m`` is singular or ill-conditioned
    (condition number above 1e12, where the inverse would have lost most of its digits)."""
    m = as_real_array("m", m, last=(4, 4))
    cond = np.linalg.cond(m)
    if np.any(~np.isfinite(cond)) or np.any(cond > 1e12):
        raise ValueError("m is singular (or nearly: condition number above 1e12) and has no "
                         "usable inverse")
    return np.linalg.inv(m)


def is_affine(m, tol: float = 0.0) -> bool:
    """True when every matrix's last row is ``[0 0 0 1]`` (to ``tol``)."""
    m = as_real_array("m", m, last=(4, 4))
    return bool(np.all(np.abs(m[..., 3, :] - [0, 0, 0, 1]) <= tol))


def normal_matrix(m) -> np.ndarray:
    """The 3x3 inverse transpose of ``m``'s linear part: what transforms normals."""
    m = as_real_array("m", m, last=(4, 4))
    lin = m[..., :3, :3]
    cond = np.linalg.cond(lin)
    if np.any(~np.isfinite(cond)) or np.any(cond > 1e12):
        raise ValueError("m has a singular linear part: normals cannot be transformed")
    return np.swapaxes(np.linalg.inv(lin), -1, -2)


def transform_points(m, p) -> np.ndarray:
    """``M·[p, 1]`` divided by its w (w = 1 exactly for affine M): points move and translate."""
    m = as_real_array("m", m, last=(4, 4))
    p = as_real_array("p", p, last=(3,))
    q = np.einsum("...ij,...j->...i", m[..., :3, :3], p) + m[..., :3, 3]
    w = np.einsum("...j,...j->...", m[..., 3, :3], p) + m[..., 3, 3]
    if np.all(w == 1.0):
        return q
    return q / w[..., None]


def transform_directions(m, d) -> np.ndarray:
    """``A·d`` with A the 3x3 part: directions rotate and scale but do not translate."""
    m = as_real_array("m", m, last=(4, 4))
    d = as_real_array("d", d, last=(3,))
    return np.einsum("...ij,...j->...i", m[..., :3, :3], d)


def transform_normals(m, n) -> np.ndarray:
    """``(A⁻¹)ᵀ·n``: normals stay perpendicular to transformed surfaces. Not normalised
    (POV-Ray normalises after transforming; call :func:`normalize` for unit normals)."""
    n = as_real_array("n", n, last=(3,))
    return np.einsum("...ij,...j->...i", normal_matrix(m), n)


def to_homogeneous(p) -> np.ndarray:
    """``(x, y, z) → (x, y, z, 1)``."""
    p = as_real_array("p", p, last=(3,))
    return np.concatenate([p, np.ones((*p.shape[:-1], 1))], axis=-1)


def from_homogeneous(h) -> np.ndarray:
    """``(x, y, z, w) → (x/w, y/w, z/w)``: any w ≠ 0 names the same point (ERRATA);
    ValueError for w = 0 (a point at infinity, i.e. a direction)."""
    h = as_real_array("h", h, last=(4,))
    w = h[..., 3]
    if np.any(w == 0):
        raise ValueError("h has w = 0: that is a direction, not a point")
    return h[..., :3] / w[..., None]
