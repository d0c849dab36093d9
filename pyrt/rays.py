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
    # what the kernels still subtract from the origins (Scene.world_shift), None: nothing
    shift: np.ndarray | None = None


def _numeric(name: str, value, dtype) -> np.ndarray:
    """``value`` as a real array in ``dtype`` (None: its own dtype, checked)."""
    if isinstance(value, (str, bytes)):
        raise TypeError(f"{name} must be a numeric array, not {type(value).__name__}")
    try:
        arr = np.asarray(value)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{name} must be a rectangular numeric array ({exc})") from exc
    if arr.dtype.kind not in "iuf":  # integers and reals (not bool, complex, object, …)
        raise TypeError(f"{name} must hold real numbers, got dtype {arr.dtype}")
    return arr if dtype is None else arr.astype(dtype, copy=False)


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


# rows _shifted's float64 buffer holds at a time (it stays in cache: a whole (N, 3) float64
# copy and its cast cost 14 ms for 2^20 rays, against 6.6 ms for a query of them at a sphere)
_SHIFT_ROWS = 1 << 14


def _exact_in(arr: np.ndarray, dtype) -> bool:
    """Whether ``arr`` converts to ``dtype`` without rounding (then the kernels move its
    origins, in wide: the numbers the host's float64 would give, without a pass over them)."""
    return arr.dtype == dtype or (arr.dtype == np.float32 and np.dtype(dtype) == np.float64)


def _shifted(arr: np.ndarray, shift: np.ndarray, dtype, columns=slice(None)) -> np.ndarray:
    """``arr`` in ``dtype``, its ``columns`` of the last axis less ``shift``, computed in
    float64 and rounded once (Scene.world_shift): blocks of the flat array less a repeating
    pattern, through one float64 buffer (2.9 ms for 2^20 rays' origins against 1.8 ms for the
    plain cast; numpy's loop over a last axis of 3 ran at a third of that speed)."""
    k = arr.shape[-1]
    flat_in = np.ascontiguousarray(arr).reshape(-1)
    rows = max(1, min(_SHIFT_ROWS, len(flat_in) // k))  # a small batch: small buffers
    pattern = np.zeros(k)
    pattern[columns] = shift
    step = k * rows
    pattern = np.tile(pattern, rows)
    out = np.empty(arr.shape, dtype)
    flat_out, tmp = out.reshape(-1), np.empty(step)
    for i in range(0, len(flat_in), step):
        j = min(len(flat_in), i + step)
        np.subtract(flat_in[i:j], pattern[:j - i], out=tmp[:j - i])
        flat_out[i:j] = tmp[:j - i]
    return out


def _moved(arr: np.ndarray, shift: np.ndarray | None, dtype, columns=slice(None)
           ) -> tuple[np.ndarray, np.ndarray | None]:
    """(``arr`` as the kernels read it, the shift they still subtract): origins that round
    on their way to ``dtype`` are moved here first (in float64), the others by the kernels."""
    if shift is None:
        return arr.astype(dtype, copy=False), None
    if _exact_in(arr, dtype):
        return arr.astype(dtype, copy=False), shift
    return _shifted(arr, shift, dtype, columns), None


def _masked(window: Source, active, shape: tuple[int, ...], dtype) -> Source:
    """The windows' ends with the rays where ``active`` is False closed (−inf: such a ray
    meets nothing, so it gets the miss outputs and no walk)."""
    a = np.asarray(active)
    if a.dtype != np.bool_:
        raise TypeError(f"active must be a bool array of the rays' shape {shape}, got dtype "
                        f"{a.dtype}")
    try:
        a = np.broadcast_to(a, shape)
    except ValueError:
        raise ValueError(f"active must be a bool scalar or an array of the rays' shape {shape}, "
                         f"got shape {a.shape}") from None
    ends = window.rows[0] if window.stride == 0 else window.rows.reshape(shape)
    closed = np.where(a, ends, np.asarray(-np.inf, dtype)).astype(dtype, copy=False)
    return Source(np.ascontiguousarray(closed.reshape(-1)), 1, 0)


def ray_batch(rays, origins, directions, tmin, tmax, dtype,
              shift: np.ndarray | None = None, active=None) -> RayBatch:
    """Validate and pack the ray arguments (see Scene.cast_rays); origins less ``shift``
    (the scene's world_shift), as computed in float64 (here or by the kernels); ``active``
    (None or bools of the rays' shape): the rays to trace, the others miss."""
    as_given = dtype if shift is None else None  # with a shift, _moved converts
    if rays is not None:
        if origins is not None or directions is not None:
            raise ValueError("pass either rays or origins and directions, not both")
        r = _numeric("rays", rays, as_given)
        if r.ndim < 1 or r.shape[-1] != 6:
            raise ValueError(f"rays must have shape (..., 6), got {r.shape}")
        shape = r.shape[:-1]
        r, left = _moved(r, shift, dtype, slice(0, 3))
        rows = np.ascontiguousarray(r.reshape(-1, 6))
        o_src, d_src = Source(rows, 2, 0), Source(rows, 2, 1)
    else:
        if origins is None or directions is None:
            raise ValueError("pass rays of shape (..., 6), or both origins and directions")
        o = _numeric("origins", origins, as_given)
        d = _numeric("directions", directions, dtype)
        for name, arr in (("origins", o), ("directions", d)):
            if arr.ndim < 1 or arr.shape[-1] != 3:
                raise ValueError(f"{name} must have shape (..., 3), got {arr.shape}")
        try:
            shape = np.broadcast_shapes(o.shape[:-1], d.shape[:-1])
        except ValueError:
            raise ValueError(f"origins {o.shape} and directions {d.shape} do not broadcast "
                             "together") from None
        o, left = _moved(o, shift, dtype)
        o_src, d_src = _vectors("origins", o, shape), _vectors("directions", d, shape)
    n = math.prod(shape)
    t_min, t_max = _window("tmin", tmin, shape, dtype), _window("tmax", tmax, shape, dtype)
    if t_min.stride == 0 and t_max.stride == 0 and t_min.rows[0] > t_max.rows[0]:
        # one empty window for every ray is a slip (swapped ends), not a way to trace nothing;
        # per-ray arrays may close some rays' windows on purpose, as `active` does
        raise ValueError(f"tmin ({float(t_min.rows[0])!r}) is greater than tmax "
                         f"({float(t_max.rows[0])!r}): every ray would miss; expected "
                         "tmin <= tmax (hits are reported for tmin < t < tmax)")
    if active is not None:
        t_max = _masked(t_max, active, shape, dtype)
    return RayBatch(shape, n, o_src, d_src, t_min, t_max, left)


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
                    wide(batch.tmin, np.inf), wide(batch.tmax, -np.inf), batch.shift)
