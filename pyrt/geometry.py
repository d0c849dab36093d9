"""The primitives a Scene holds, validated at ``add_*`` time (POV-Ray's parameters).

Each record is plain data: the primitive's kind, its parameters in object space as float64,
the object-to-world transform (or None) and an optional name. Nothing here touches OpenCL.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .math import _validate

KINDS = ("sphere", "plane", "box", "cylinder", "cone", "disc", "torus", "triangle", "mesh",
         "infinite_cylinder", "infinite_cone")


@dataclass(frozen=True, eq=False)
class Geometry:
    """One object of a scene. ``params`` maps parameter names to float64 arrays or scalars."""

    kind: str
    params: dict = field(repr=False)
    transform: np.ndarray | None = field(default=None, repr=False)
    name: str | None = None


def point(name: str, value) -> np.ndarray:
    v = _validate.as_real_array(name, value, last=(3,))
    if v.shape != (3,):
        raise ValueError(f"{name} must be one point of shape (3,), got {v.shape}")
    return v


def positive(name: str, value) -> float:
    return _validate.as_scalar(name, value, positive=True)


def non_negative(name: str, value) -> float:
    v = _validate.as_scalar(name, value)
    if v < 0:
        raise ValueError(f"{name} must be >= 0, got {v}")
    return v


def unit_vector(name: str, value) -> np.ndarray:
    v = point(name, value)
    n = float(np.linalg.norm(v))
    if n == 0:
        raise ValueError(f"{name} must be non-zero (it gives the direction)")
    return v / n


def transform_matrix(value) -> np.ndarray | None:
    """A 4x4 affine, finite, invertible object-to-world matrix, or None."""
    if value is None:
        return None
    m = _validate.as_real_array("transform", value, last=(4, 4))
    if m.shape != (4, 4):
        raise ValueError(f"transform must be one 4x4 matrix, got shape {m.shape}")
    if not np.array_equal(m[3], [0.0, 0.0, 0.0, 1.0]):
        raise ValueError("transform must be affine (last row [0 0 0 1])")
    cond = np.linalg.cond(m[:3, :3])
    if not np.isfinite(cond) or cond > 1e12:
        raise ValueError("transform is singular (its 3x3 part has no usable inverse)")
    return m


def name_of(value) -> str | None:
    if value is None or isinstance(value, str):
        return value
    raise TypeError(f"name must be a string or None, not {type(value).__name__}")


def distinct_points(name_a: str, a: np.ndarray, name_b: str, b: np.ndarray) -> None:
    if np.array_equal(a, b):
        raise ValueError(f"{name_a} and {name_b} must differ (the shape would be degenerate)")


def triangle_area_ok(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> bool:
    cr = np.cross(b - a, c - a)
    scale = max(np.dot(b - a, b - a), np.dot(c - a, c - a), np.dot(c - b, c - b))
    return bool(np.dot(cr, cr) > (1e-14 * scale) ** 2) if scale > 0 else False


def mesh_arrays(vertices, faces) -> tuple[np.ndarray, np.ndarray]:
    v = _validate.as_real_array("vertices", vertices, last=(3,))
    if v.ndim != 2:
        raise ValueError(f"vertices must have shape (V, 3), got {v.shape}")
    f = np.asarray(faces)
    if f.dtype == object or not (np.issubdtype(f.dtype, np.integer) or f.size == 0):
        raise TypeError(f"faces must be an integer array, got dtype {f.dtype}")
    if f.ndim != 2 or f.shape[1] != 3:
        raise ValueError(f"faces must have shape (F, 3), got {f.shape}")
    f = f.astype(np.int64)
    if f.size and (f.min() < 0 or f.max() >= len(v)):
        bad = int(np.argmax((f < 0).any(axis=1) | (f >= len(v)).any(axis=1)))
        raise ValueError(f"faces[{bad}] = {f[bad].tolist()} indexes outside the "
                         f"{len(v)} vertices")
    if len(v) > np.iinfo(np.int32).max:
        raise ValueError("vertices: more than 2**31 - 1 vertices are not supported")
    return v, f.astype(np.int32)
