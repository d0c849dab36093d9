"""Turning the queries' ray arguments into what the kernels read, without copies where
possible: an (N, 6) array is read in place with stride 2; one origin for many directions is
read with stride 0; tmin/tmax scalars likewise."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass
class Source:
    """Rows of 3-vectors (or of two, for (N, 6) rays) read at ``row·stride + offset``."""

    rows: np.ndarray  # (R, 3) or (R, 6) contiguous
    stride: int       # in units of 3 reals: 0 (broadcast), 1, or 2 for (N, 6)
    offset: int

    def chunk(self, start: int, stop: int) -> np.ndarray:
        return self.rows if self.stride == 0 else self.rows[start:stop]


@dataclass
class RayBatch:
    shape: tuple[int, ...]
    n: int
    origins: Source
    directions: Source
    tmin: Source
    tmax: Source


def _numeric(name: str, value, dtype) -> np.ndarray:
    if isinstance(value, (str, bytes)):
        raise TypeError(f"{name} must be a numeric array, not {type(value).__name__}")
    try:
        arr = np.asarray(value)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{name} must be a rectangular numeric array ({exc})") from exc
    if arr.dtype.kind not in "iuf":  # integers and reals (not bool, complex, object, …)
        raise TypeError(f"{name} must hold real numbers, got dtype {arr.dtype}")
    return arr.astype(dtype, copy=False)


def _vectors(name: str, arr: np.ndarray, shape: tuple[int, ...]) -> Source:
    if arr.shape[:-1] == shape:
        return Source(np.ascontiguousarray(arr.reshape(-1, 3)), 1, 0)
    if arr.size == 3:
        return Source(np.ascontiguousarray(arr.reshape(1, 3)), 0, 0)
    return Source(np.ascontiguousarray(np.broadcast_to(arr, (*shape, 3)).reshape(-1, 3)), 1, 0)


def _window(name: str, value, shape: tuple[int, ...], dtype) -> Source:
    arr = _numeric(name, value, dtype)
    if arr.ndim == 0 or arr.size == 1 and arr.ndim <= len(shape):
        # one window for every ray: NaN would make them all miss without a word (a NaN in an
        # array of windows only empties its own ray's, as NaN in a ray makes it miss)
        if np.isnan(arr).any():
            raise ValueError(f"{name} is NaN; expected a number (or an array of the rays' "
                             f"shape {shape}, where a NaN makes its ray miss)")
        return Source(np.ascontiguousarray(arr.reshape(1)), 0, 0)
    try:
        full = np.broadcast_to(arr, shape)
    except ValueError:
        raise ValueError(f"{name} must be a scalar or an array of the rays' shape {shape}, "
                         f"got shape {arr.shape}") from None
    return Source(np.ascontiguousarray(full.reshape(-1)), 1, 0)


def _shifted(arr: np.ndarray, shift: np.ndarray | None, dtype, columns=slice(None)):
    """``arr`` (float64 or narrower) in ``dtype``, its ``columns`` of the last axis less
    ``shift``, computed in float64 and rounded once (Scene.world_shift)."""
    if shift is None:
        return arr.astype(dtype, copy=False)
    out = arr.astype(np.float64)  # a copy: the caller's array is left alone
    out[..., columns] -= shift
    return out.astype(dtype, copy=False)


def ray_batch(rays, origins, directions, tmin, tmax, dtype,
              shift: np.ndarray | None = None) -> RayBatch:
    """Validate and pack the ray arguments (see Scene.cast_rays); origins less ``shift``
    (the scene's world_shift), in float64."""
    wide = dtype if shift is None else np.float64
    if rays is not None:
        if origins is not None or directions is not None:
            raise ValueError("pass either rays or origins and directions, not both")
        r = _numeric("rays", rays, wide)
        if r.ndim < 1 or r.shape[-1] != 6:
            raise ValueError(f"rays must have shape (..., 6), got {r.shape}")
        shape = r.shape[:-1]
        r = _shifted(r, shift, dtype, slice(0, 3))
        rows = np.ascontiguousarray(r.reshape(-1, 6))
        o_src, d_src = Source(rows, 2, 0), Source(rows, 2, 1)
    else:
        if origins is None or directions is None:
            raise ValueError("pass rays of shape (..., 6), or both origins and directions")
        o = _numeric("origins", origins, wide)
        d = _numeric("directions", directions, dtype)
        for name, arr in (("origins", o), ("directions", d)):
            if arr.ndim < 1 or arr.shape[-1] != 3:
                raise ValueError(f"{name} must have shape (..., 3), got {arr.shape}")
        try:
            shape = np.broadcast_shapes(o.shape[:-1], d.shape[:-1])
        except ValueError:
            raise ValueError(f"origins {o.shape} and directions {d.shape} do not broadcast "
                             "together") from None
        o = _shifted(o, shift, dtype)
        o_src, d_src = _vectors("origins", o, shape), _vectors("directions", d, shape)
    n = math.prod(shape)
    return RayBatch(shape, n, o_src, d_src, _window("tmin", tmin, shape, dtype),
                    _window("tmax", tmax, shape, dtype))


def widened(batch: RayBatch, dtype) -> RayBatch:
    """The same rays in a wider dtype, exactly (every float32 is a float64), for a float32
    query run through float64 kernels (precision.kernel_precision). Each window is narrowed by
    one float32 step at both ends, so that every crossing found rounds to a float32 t strictly
    inside the asked window (tmin < t < tmax, as the float32 kernels report) and none beyond
    the float32 range (it would round to inf while counted as a hit). Sources that share one
    array (the two halves of (N, 6) rays) still do."""
    done: dict[tuple, np.ndarray] = {}

    def wide(src: Source, toward: float = 0.0) -> Source:
        key = (id(src.rows), toward)
        if key not in done:
            rows = src.rows if toward == 0.0 else np.nextafter(src.rows,
                                                               src.rows.dtype.type(toward))
            done[key] = rows.astype(dtype)
        return Source(done[key], src.stride, src.offset)
    return RayBatch(batch.shape, batch.n, wide(batch.origins), wide(batch.directions),
                    wide(batch.tmin, np.inf), wide(batch.tmax, -np.inf))
