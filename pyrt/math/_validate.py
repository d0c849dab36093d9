"""Argument checks shared by pyrt.math: every error names the argument and what was expected."""

from __future__ import annotations

import numbers

import numpy as np


def as_real_array(name: str, value, *, last: tuple[int, ...] | None = None,
                  finite: bool = True, dtype=np.float64) -> np.ndarray:
    """``value`` as a ``dtype`` (float64) array whose trailing shape is ``last`` (e.g. (3,)
    or (4, 4)); no copy when it already is one.

    TypeError for non-numeric input, ValueError for a wrong shape or a non-finite value.
    """
    if isinstance(value, (str, bytes)):
        raise TypeError(f"{name} must be numeric, not {type(value).__name__}")
    try:
        arr = np.asarray(value)
    except (ValueError, TypeError) as exc:  # ragged nested lists
        raise ValueError(f"{name} must be a rectangular array of numbers ({exc})") from exc
    kind = arr.dtype.kind  # b bool, i/u integers, f floats, c complex (np.issubdtype's
    if kind not in "biufc":  # cost was most of a Scene.add_* call's)
        raise TypeError(f"{name} must be numeric, got dtype {arr.dtype}")
    if kind == "c":
        raise TypeError(f"{name} must be real, got dtype {arr.dtype}")
    arr = arr.astype(dtype, copy=False)
    if last is not None:
        n = len(last)
        if arr.ndim < n or arr.shape[arr.ndim - n:] != tuple(last):
            want = "(..., " + ", ".join(map(str, last)) + ")"
            raise ValueError(f"{name} must have shape {want}, got {arr.shape}")
    if finite and not np.isfinite(arr).all():
        raise ValueError(f"{name} must be finite (it holds NaN or Inf)")
    return arr


def as_scalar(name: str, value, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (numbers.Real, np.floating, np.integer)):
        if isinstance(value, np.ndarray) and value.shape == ():
            value = value.item()
        else:
            raise TypeError(f"{name} must be a real number, not {type(value).__name__}")
    v = float(value)
    if not np.isfinite(v):
        raise ValueError(f"{name} must be finite, got {v}")
    if positive and v <= 0:
        raise ValueError(f"{name} must be > 0, got {v}")
    return v


def as_angles(name: str, value) -> np.ndarray:
    """A scalar or array of angles as float64, finite."""
    return as_real_array(name, value)


def nonzero_norm(name: str, v: np.ndarray) -> np.ndarray:
    """The norms of ``v`` along its last axis; ValueError if any is zero."""
    n = np.sqrt(np.sum(v * v, axis=-1))
    if np.any(n == 0):
        raise ValueError(f"{name} must be non-zero (a zero-length vector has no direction)")
    return n
