"""``python -m benchmarks.torus_accuracy [--rays N]``: issue 4's accuracy table for the torus.

Random rays from 5 to 500 (R + r) away aimed into the bounding box, for r/R in
{0.01, 0.25, 0.9} and R in {1e-3, 1, 1e4}, against pyrt.reference (companion-matrix roots
polished in long double), leaving out the rays within a relative 1e-5 (float32) or 1e-12
(float64) of tangency anywhere along the ray. Prints, per precision and configuration, the
median, 99.9th percentile and max relative error of t, wrong hit/miss decisions and the
99.9th percentile of the normal's angle error.
"""

from __future__ import annotations

import argparse

import numpy as np

import pyrt

from .accuracy import error_stats


def sweep_rays(rng, n, big, small):
    rb = big + small
    dist = rng.uniform(5, 500, n) * rb
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    o = u * dist[:, None]
    return o, rng.uniform(-1, 1, (n, 3)) * [rb, small, rb] - o


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rays", type=int, default=20_000, help="rays per configuration")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(11)
    print(f"{'R':>6} {'r/R':>5} {'dtype':8} {'kept':>7} {'wrong':>5} {'t med':>9} "
          f"{'t 99.9%':>9} {'t max':>9} {'n 99.9% rad':>11} {'hits':>6}")
    for big in (1e-3, 1.0, 1e4):
        for ratio in (0.01, 0.25, 0.9):
            scene = pyrt.Scene()
            scene.add_torus(big, big * ratio)
            o, d = sweep_rays(rng, args.rays, big, big * ratio)
            for dt, rel in ((np.float32, 1e-5), (np.float64, 1e-12)):
                s = error_stats(scene, o.astype(dt), d.astype(dt), dt, rel, same_count=True)
                print(f"{big:6.0e} {ratio:5} {np.dtype(dt).name:8} {s['kept']:7.2%} "
                      f"{s['wrong']:5d} {s['t_median']:9.1e} {s['t_999']:9.1e} "
                      f"{s['t_max']:9.1e} {s['normal_999']:11.1e} {s['hits']:6d}", flush=True)


if __name__ == "__main__":
    main()
