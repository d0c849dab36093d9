"""``pyrt demo``: the main job as it stands, run on the default OpenCL device.

Now: the 4x4 transform kernel applied to 10⁷ points in float32 and float64, checked against
pyrt.math's float64 numpy evaluation, with the throughput of each beside numpy's own.
"""

from __future__ import annotations

import numpy as np

from . import math as pm
from .device import get_device
from .timing import median_seconds
from .transform_kernel import transform_points_cl


def run(n_points: int = 10_000_000, repeats: int = 3, device=None, out=print) -> dict:
    cd = get_device(device)
    rng = np.random.default_rng(2)
    points64 = rng.uniform(-10, 10, size=(n_points, 3))
    points32 = points64.astype(np.float32)
    m = pm.povray_transform([{"scale": [1, 0.5, 2]}, {"rotate": [30, 45, 60]},
                             {"translate": [1, -2, 3]}])
    reference = pm.transform_points(m, points32.astype(np.float64))
    scale = np.abs(reference).max()
    a32, t32 = m[:3, :3].astype(np.float32), m[:3, 3].astype(np.float32)

    out(f"device: {cd.name}")
    out(f"job: 4x4 transform of {n_points:,} points (POV-Ray scale, rotate, translate)")
    rows = []
    t = median_seconds(lambda: points32 @ a32.T + t32, repeats)
    err = np.abs((points32 @ a32.T + t32) - reference).max() / scale
    rows.append(("numpy float32 (p @ A.T + t)", t, err))
    t = median_seconds(lambda: pm.transform_points(m, points64), repeats)
    rows.append(("numpy float64 (pyrt.math)", t, 0.0))
    dtypes = [np.float32] + ([np.float64] if cd.has_fp64 else [])
    for dt in dtypes:
        pts = points32 if dt == np.float32 else points32.astype(np.float64)
        result = transform_points_cl(m, pts, dtype=dt, device=cd)
        err = np.abs(result - reference).max() / scale
        t = median_seconds(lambda pts=pts, dt=dt: transform_points_cl(m, pts, dtype=dt, device=cd),
                           repeats)
        rows.append((f"OpenCL {np.dtype(dt).name} (transform.cl)", t, err))
    out(f"{'':32} {'Mpoints/s':>10} {'max rel. error':>15}")
    for label, t, err in rows:
        out(f"{label:32} {n_points / t / 1e6:10.1f} {err:15.2e}")
    return {label: {"seconds": t, "max_rel_error": err} for label, t, err in rows}
