"""The ``dtype=`` argument: float32 (default) or float64 kernels."""

from __future__ import annotations

import numpy as np

_NAMES = {np.dtype(np.float32): "float32", np.dtype(np.float64): "float64"}


def resolve_dtype(dtype) -> tuple[np.dtype, str]:
    """(numpy dtype, precision name) for ``dtype``; TypeError for anything but float32/64."""
    try:
        dt = np.dtype(dtype)
    except TypeError as exc:
        raise TypeError(f"dtype must be numpy.float32 or numpy.float64, not {dtype!r}") from exc
    if dt not in _NAMES:
        raise TypeError(f"dtype must be numpy.float32 or numpy.float64, not {dt}")
    return dt, _NAMES[dt]
