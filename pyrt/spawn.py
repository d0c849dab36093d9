"""Origins for rays that leave a surface (shadow, reflection, view-factor and solar rays),
moved off it so that the query does not find that surface again at t ≈ 0.

pyrt adds no hidden epsilon to its queries (``tmin`` is exact), so a ray started at a hit point
``o + t·d`` can meet the very surface it starts on: the point is rounded, and so is its t.
:func:`offset_ray_origins` moves such points along the surface's normal, to the side the new
rays go to, by a bound on both roundings: the scale-aware offset of Wächter and Binder (Ray
Tracing Gems, ch. 6: a fixed number of units in the last place of the point's coordinates, and
a fixed distance near the world origin), and, given the distance the point was found at, the
error of a ``dtype`` query's t over that distance.
"""

from __future__ import annotations

import numpy as np

from .math import _validate
from .precision import resolve_dtype

# Offsets, as fractions (float32, float64): 256 units in the last place of a point's largest
# coordinate (Wächter & Binder's int_scale), at least their float_scale / 32 near the origin,
# and 16 of the query's t rounding over the distance the point was found at (pyrt's t is good
# to a few units: README, Accuracy).
_ULPS = {np.float32: 2.0 ** -15, np.float64: 2.0 ** -44}
_FLOOR = {np.float32: 2.0 ** -21, np.float64: 2.0 ** -50}
_T_ERROR = {np.float32: 2.0 ** -19, np.float64: 2.0 ** -48}


def offset_ray_origins(points, normals, directions, *, distances=None,
                       dtype=np.float32, scene=None) -> np.ndarray:
    """Ray origins just off a surface: ``points`` (..., 3) on it, moved along its
    ``normals`` (..., 3; any length) toward the side ``directions`` (..., 3) point to (a
    direction along the surface counts as the normal's side), all three broadcast together.

    The move is ``δ = 2^-15 · max|p| + 2^-21`` for a float32 query (``2^-44 · max|p| +
    2^-50`` for float64): what rounding leaves of a point's position, 256 units in the last
    place of its largest coordinate, a fixed distance near the origin. Where the points were
    computed as ``o + t·d`` far from where the rays started, pass ``distances`` (..., the
    length ``t·|d|`` of each, e.g. ``hits.t_hit * np.linalg.norm(d, axis=-1)``): δ then grows
    by ``2^-19 · distance`` (float32; ``2^-48`` for float64), the query's t error over that
    length. Pass the ``scene`` the rays are for where it lies far from the origin: its queries
    trace relative to :meth:`Scene.world_shift`, so ``|p|`` is measured from there (a unit
    sphere 1e3 out: δ 3e-5 instead of 0.03). Returns float64 origins (round them to nothing
    narrower than ``dtype``).

    Points, normals or distances that are not finite (a missed ray's, whose normal is 0 too)
    give NaN origins, whose rays miss everything: a whole batch can be passed without a
    mask. A ray started from the result does not meet the surface it leaves at t near 0
    for points on it within δ (tested for spheres, boxes, meshes and tori, near the origin and
    1e3 away); it still meets that surface where the surface really lies ahead (inside a
    sphere, a concave mesh), and any surface closer than δ.
    """
    dt, _ = resolve_dtype(dtype)
    p = _validate.as_real_array("points", points, last=(3,), finite=False)
    n = _validate.as_real_array("normals", normals, last=(3,), finite=False)
    d = _validate.as_real_array("directions", directions, last=(3,), finite=False)
    try:
        shape = np.broadcast_shapes(p.shape, n.shape, d.shape)
    except ValueError:
        raise ValueError(f"points {p.shape}, normals {n.shape} and directions {d.shape} do not "
                         "broadcast together") from None
    kind = dt.type
    shift = None if scene is None else scene.world_shift()
    local = p if shift is None else p - shift
    with np.errstate(invalid="ignore", divide="ignore"):
        length = np.linalg.norm(n, axis=-1, keepdims=True)
        unit = n / length  # NaN for a zero normal: its origin becomes NaN
        side = np.where(np.sum(d * n, axis=-1, keepdims=True) < 0, -1.0, 1.0)
        delta = _ULPS[kind] * np.max(np.abs(local), axis=-1, keepdims=True) + _FLOOR[kind]
        if distances is not None:
            dist = _validate.as_real_array("distances", distances, finite=False)
            try:
                dist = np.broadcast_to(dist[..., None], (*shape[:-1], 1))
            except ValueError:
                raise ValueError(f"distances {dist.shape} must broadcast to the rays' shape "
                                 f"{shape[:-1]}") from None
            if np.any(dist < 0):
                raise ValueError("distances must be >= 0 (lengths t·|d|)")
            delta = delta + _T_ERROR[kind] * dist
        out = p + side * delta * unit
    return np.broadcast_to(np.where(np.isfinite(out).all(axis=-1, keepdims=True), out,
                                    np.nan), shape).copy()
