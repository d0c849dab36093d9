"""The 4x4 transform on an OpenCL device: batches of points, directions and normals.

The same maps as :func:`pyrt.math.transform_points`, :func:`~pyrt.math.transform_directions`
and :func:`~pyrt.math.transform_normals`, computed by ``kernels/transform.cl`` in float32 or
float64. Instancing uses it to move rays between world and object space.
"""

from __future__ import annotations

import numpy as np

from . import buffers
from .device import DeviceLike, get_device
from .math import _validate
from .math.transforms import normal_matrix
from .precision import resolve_dtype
from .programs import get_program

_POINT, _VECTOR = 0, 1


def _run(matrix: np.ndarray, values, kind: int, name: str, dtype, device) -> np.ndarray:
    dt, precision = resolve_dtype(dtype)
    vals = _validate.as_real_array(name, values, last=(3,), finite=False, dtype=dt)
    flat = np.ascontiguousarray(vals.reshape(-1, 3))
    out = np.empty_like(flat)
    if flat.shape[0] == 0:
        return out.reshape(vals.shape)
    cd = get_device(device)
    program = get_program(cd, "transform", precision)
    m = np.ascontiguousarray(matrix, dtype=dt)
    b_in = buffers.input_buffer(cd, flat)
    b_out = buffers.output_buffer(cd, out)
    b_m = buffers.input_buffer(cd, m)
    n = flat.shape[0]
    buffers.launch(cd, program.kernel("transform_apply"), n, 64,
                   [b_in, b_out, b_m, np.int32(kind), np.uint64(n)], [(b_out, out)])
    return out.reshape(vals.shape)


def _matrix(m) -> np.ndarray:
    m = _validate.as_real_array("matrix", m, last=(4, 4))
    if m.shape != (4, 4):
        raise ValueError(f"matrix must be one 4x4 matrix, got shape {m.shape}")
    return m


def transform_points_cl(matrix, points, *, dtype=np.float32, device: DeviceLike = None):
    """``M·[p, 1]`` (divided by w) for points of shape ``(..., 3)``; returns ``dtype``."""
    return _run(_matrix(matrix), points, _POINT, "points", dtype, device)


def transform_directions_cl(matrix, directions, *, dtype=np.float32, device: DeviceLike = None):
    """``A·d`` (no translation) for directions of shape ``(..., 3)``."""
    return _run(_matrix(matrix), directions, _VECTOR, "directions", dtype, device)


def transform_normals_cl(matrix, normals, *, dtype=np.float32, device: DeviceLike = None):
    """``(A⁻¹)ᵀ·n``, not normalised, for normals of shape ``(..., 3)``; the inverse transpose
    is formed on the host in float64."""
    m = np.eye(4)
    m[:3, :3] = normal_matrix(_matrix(matrix))
    return _run(m, normals, _VECTOR, "normals", dtype, device)
