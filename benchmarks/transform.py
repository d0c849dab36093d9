"""``python -m benchmarks.transform [--quick]``: the 4x4 transform kernel against numpy.

Prints Mpoints/s (medians) for numpy float32 ``p @ A.T + t``, pyrt.math in float64 and the
OpenCL kernel in both precisions, end to end from numpy arrays to numpy results, with each
one's largest error relative to pyrt.math's float64 result (scaled by the largest coordinate).
"""

from __future__ import annotations

import argparse

import numpy as np

from pyrt import math as pm
from pyrt.device import get_device
from pyrt.timing import median_seconds
from pyrt.transform_kernel import transform_points_cl


def run(n_points: int = 10_000_000, repeats: int = 7, device=None, out=print) -> dict:
    """Time each way of transforming ``n_points`` random points; returns
    ``{label: {"seconds": median, "max_rel_error": e}}``."""
    cd = get_device(device)
    rng = np.random.default_rng(2)
    points32 = rng.uniform(-10, 10, size=(n_points, 3)).astype(np.float32)
    points64 = points32.astype(np.float64)
    m = pm.povray_transform([{"scale": [1, 0.5, 2]}, {"rotate": [30, 45, 60]},
                             {"translate": [1, -2, 3]}])
    reference = pm.transform_points(m, points64)
    scale = np.abs(reference).max()
    a32, t32 = m[:3, :3].astype(np.float32), m[:3, 3].astype(np.float32)

    def error(result: np.ndarray) -> float:
        return float(np.abs(result - reference).max() / scale)

    out(f"device: {cd.name}")
    out(f"job: 4x4 transform of {n_points:,} points (POV-Ray scale, rotate, translate)")
    rows = [("numpy float32 (p @ A.T + t)",
             median_seconds(lambda: points32 @ a32.T + t32, repeats),
             error(points32 @ a32.T + t32)),
            ("numpy float64 (pyrt.math)",
             median_seconds(lambda: pm.transform_points(m, points64), repeats), 0.0)]
    for dt in [np.float32] + ([np.float64] if cd.has_fp64 else []):
        pts = points32 if dt == np.float32 else points64
        err = error(transform_points_cl(m, pts, dtype=dt, device=cd))
        t = median_seconds(lambda pts=pts, dt=dt: transform_points_cl(m, pts, dtype=dt, device=cd),
                           repeats)
        rows.append((f"OpenCL {np.dtype(dt).name} (transform.cl)", t, err))
    out(f"{'':32} {'Mpoints/s':>10} {'max rel. error':>15}")
    for label, t, err in rows:
        out(f"{label:32} {n_points / t / 1e6:10.1f} {err:15.2e}")
    return {label: {"seconds": t, "max_rel_error": err} for label, t, err in rows}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="10^6 points, 3 repeats")
    parser.add_argument("--device", default=None)
    args = parser.parse_args(argv)
    n, repeats = (1_000_000, 3) if args.quick else (10_000_000, 7)
    results = run(n_points=n, repeats=repeats, device=args.device)
    base = results["numpy float32 (p @ A.T + t)"]["seconds"]
    print("\nspeed-up over numpy float32:")
    for label, r in results.items():
        print(f"  {label:32} {base / r['seconds']:6.2f}x")


if __name__ == "__main__":
    main()
