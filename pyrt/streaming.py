"""Scene.iter_cast_rays: a batch of rays traced in slices of its first axis, for batches whose
outputs should go to disk (np.memmap, zarr) rather than all be held at once.

Each slice is an ordinary ``cast_rays`` call on views of the inputs (np.memmap rows are read
when their slice is traced), so its answers are the ones the whole batch gets (tested).
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np

from .hits import Hits

# rays a slice holds by default: about 40 MB of every output in float32
DEFAULT_CHUNK_RAYS = 1 << 20


def _shape_of(name: str, value, last: int) -> tuple[int, ...]:
    shape = np.shape(value)
    if len(shape) < 1 or shape[-1] != last:
        raise ValueError(f"{name} must have shape (..., {last}), got {shape}")
    return shape[:-1]


def _batch_shape(rays, origins, directions) -> tuple[int, ...]:
    if rays is not None:
        if origins is not None or directions is not None:
            raise ValueError("pass either rays or origins and directions, not both")
        return _shape_of("rays", rays, 6)
    if origins is None or directions is None:
        raise ValueError("pass rays of shape (..., 6), or both origins and directions")
    so, sd = _shape_of("origins", origins, 3), _shape_of("directions", directions, 3)
    try:
        return np.broadcast_shapes(so, sd)
    except ValueError:
        raise ValueError(f"origins {np.shape(origins)} and directions {np.shape(directions)} "
                         "do not broadcast together") from None


def _sliceable(name: str, value, shape: tuple[int, ...], tail: tuple[int, ...] = ()):
    """``value`` as a view of shape ``shape + tail`` (a broadcast costs no memory), or a
    scalar as it is (each slice's query checks and broadcasts it)."""
    if value is None or np.ndim(value) == 0:
        return value
    arr = value if isinstance(value, np.ndarray) else np.asarray(value)
    if arr.shape == (*shape, *tail):
        return arr
    try:
        return np.broadcast_to(arr, (*shape, *tail))
    except ValueError:
        raise ValueError(f"{name} must be a scalar or broadcast to the rays' shape "
                         f"{(*shape, *tail)}, got shape {arr.shape}") from None


def _rows_per_slice(chunk_size, shape: tuple[int, ...]) -> int:
    if chunk_size is None:
        chunk_size = DEFAULT_CHUNK_RAYS
    if isinstance(chunk_size, (bool, np.bool_)) or not isinstance(chunk_size,
                                                                  (int, np.integer)):
        raise TypeError(f"chunk_size must be a positive int (rays a slice), not "
                        f"{type(chunk_size).__name__}")
    if chunk_size < 1:
        raise ValueError(f"chunk_size must be at least 1 ray a slice, got {chunk_size}")
    per_row = math.prod(shape[1:])
    return max(1, int(chunk_size) // per_row) if per_row else max(1, shape[0])


def iter_cast_rays(scene, rays, origins, directions, tmin, tmax, dtype, device, chunk_size,
                   surface: bool, active, return_points: bool) -> Iterator[tuple[slice, Hits]]:
    """Check the batch's shapes now, then return the generator of ``(slice, Hits)``."""
    shape = _batch_shape(rays, origins, directions)
    if not shape:
        raise ValueError("iter_cast_rays splits the rays' first axis, and a single ray has "
                         "none: use cast_rays")
    rows = _rows_per_slice(chunk_size, shape)
    if rays is not None:
        inputs = {"rays": _sliceable("rays", rays, shape, (6,))}
    else:
        inputs = {"origins": _sliceable("origins", origins, shape, (3,)),
                  "directions": _sliceable("directions", directions, shape, (3,))}
    windows = {name: _sliceable(name, value, shape)
               for name, value in (("tmin", tmin), ("tmax", tmax), ("active", active))}

    def slices() -> Iterator[tuple[slice, Hits]]:
        for start in range(0, shape[0], rows):
            part = slice(start, min(start + rows, shape[0]))
            args = {k: v[part] for k, v in inputs.items()}
            for name, value in windows.items():
                args[name] = value if value is None or np.ndim(value) == 0 else value[part]
            yield part, scene.cast_rays(**args, dtype=dtype, device=device, surface=surface,
                                        return_points=return_points)
    return slices()
