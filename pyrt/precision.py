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


# From this minor/major ratio on (near-horn, horn and spindle tori), a torus's float32 quartic
# loses crossings of rays that pass near its axis: there the tube's two factors g and h
# (torus.cl) differ by 4·R·ρ, so their roots cluster, and float32 Ferrari splits the cluster
# wrongly (seeded sweeps: at r/R 0.99 to 3, rays through the spindle's cusps or the horn's
# centre missed a pair of crossings, or the torus, in about 1 of 10^4 such rays, t off by up to
# 100x; at 0.9 to 0.98 none lost; float64 none anywhere; tests/test_torus.py keeps such rays).
FLOAT32_TORUS_RATIO = 0.95


def needs_float64(objects) -> bool:
    """Whether a float32 query of these objects must run the float64 kernels to be right: a
    torus with minor_radius ≥ FLOAT32_TORUS_RATIO · major_radius."""
    return any(o.kind == "torus" and
               float(o.params["minor_radius"]) >= FLOAT32_TORUS_RATIO *
               float(o.params["major_radius"]) for o in objects)


def kernel_precision(precision: str, scene, has_fp64: bool) -> str:
    """The kernels' precision for a query (not a render) of `scene` (a pyrt.Scene) asked in
    `precision`: float64 for a float32 query of a scene that needs it (needs_float64) on a
    device that has fp64, else `precision`. The results keep the asked dtype (the float64
    answers rounded once)."""
    if precision == "float32" and has_fp64 and scene.needs_float64():
        return "float64"
    return precision
