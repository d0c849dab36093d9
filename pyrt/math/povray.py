"""POV-Ray 3.7's transform semantics as 4x4 column-vector matrices.

POV-Ray multiplies row vectors, ``p' = [x y z 1]·M``; pyrt uses column vectors, ``p' = A·p``,
so a POV-Ray matrix is the transpose of pyrt's. Angles are degrees, as in SDL.

- ``rotate <a, b, c>`` rotates about x by a, then y by b, then z by c:
  ``A = Rz(c)·Ry(b)·Rx(a)`` with the textbook matrices; ``rotate y*90`` sends +x to −z and
  ``rotate z*90`` sends +x to +y.
- ``matrix <m00, m01, m02, …, m30, m31, m32>`` fills the row-vector matrix row by row, so the
  last three numbers are the translation.
- Transforms apply in the order written: :func:`povray_transform` chains a list of them.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

import numpy as np

from ._validate import as_real_array
from .transforms import chain, rotate_x, rotate_y, rotate_z, scale, translate


def povray_rotate(angles_deg) -> np.ndarray:
    """SDL ``rotate <a, b, c>`` (degrees): x first, then y, then z."""
    a = as_real_array("angles_deg", angles_deg, last=(3,))
    r = np.radians(a)
    return chain(rotate_x(r[..., 0]), rotate_y(r[..., 1]), rotate_z(r[..., 2]))


def povray_scale(s) -> np.ndarray:
    """SDL ``scale <sx, sy, sz>`` or ``scale s``. POV-Ray silently turns a zero factor into 1
    with a warning; pyrt refuses it instead (ValueError), since either reading is a guess."""
    arr = as_real_array("s", s)
    if np.any(arr == 0):
        raise ValueError("s must have no zero component (POV-Ray would change it to 1)")
    return scale(arr)


def povray_translate(t) -> np.ndarray:
    """SDL ``translate <tx, ty, tz>``."""
    return translate(t)


def from_povray_matrix(numbers) -> np.ndarray:
    """The 4x4 column-vector matrix of SDL ``matrix <12 numbers>``."""
    v = as_real_array("numbers", numbers, last=(12,))
    rows = v.reshape(*v.shape[:-1], 4, 3)  # POV-Ray's M[i][j], i = 0..3, j = 0..2
    m = np.zeros((*v.shape[:-1], 4, 4))
    m[..., :3, :3] = np.swapaxes(rows[..., :3, :], -1, -2)
    m[..., :3, 3] = rows[..., 3, :]
    m[..., 3, 3] = 1.0
    return m


def to_povray_matrix(m) -> np.ndarray:
    """The 12 numbers of SDL ``matrix < … >`` for an affine 4x4 ``m`` (ValueError otherwise):
    the transpose of the 3x3 part row by row, then the translation."""
    m = as_real_array("m", m, last=(4, 4))
    if not np.all(m[..., 3, :] == [0.0, 0.0, 0.0, 1.0]):
        raise ValueError("m must be affine (last row [0 0 0 1]) to be written as a POV-Ray matrix")
    rows = np.concatenate([np.swapaxes(m[..., :3, :3], -1, -2), m[..., None, :3, 3]], axis=-2)
    return rows.reshape(*m.shape[:-2], 12)


_STEPS = {
    "scale": povray_scale,
    "rotate": povray_rotate,
    "translate": povray_translate,
    "matrix": from_povray_matrix,
}


def povray_transform(steps: Iterable[Mapping[str, object]]) -> np.ndarray:
    """Chain SDL-style steps in written order, e.g.
    ``[{"scale": [1, .5, 1]}, {"rotate": [0, 45, 0]}, {"translate": [1, 0, 0]}]``.
    Each step is a mapping with exactly one key: scale, rotate, translate or matrix."""
    mats = []
    for k, step in enumerate(steps):
        if not isinstance(step, Mapping) or len(step) != 1:
            raise ValueError(f"steps[{k}] must be a mapping with exactly one of {sorted(_STEPS)}")
        (name, value), = step.items()
        if name not in _STEPS:
            raise ValueError(f"steps[{k}] has unknown transform {name!r}; "
                             f"expected one of {sorted(_STEPS)}")
        try:
            mats.append(_STEPS[name](value))
        except (TypeError, ValueError) as exc:
            raise type(exc)(f"steps[{k}].{name}: {exc}") from exc
    return chain(*mats)
