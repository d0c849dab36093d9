"""``python -m benchmarks.objects [--quick]``: many objects, the top-level BVH against the plain
loop (issue 7): N random spheres (radius 0.05–0.3 in a 20-unit cube), 2^18 random rays through
the cube, closest hit t and ids, medians of 3. The loop is the same kernels with the top level
switched off (pack.TOP_LEVEL_MIN), so both run the same per-object code."""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import pyrt
from pyrt import pack


def spheres(n: int, seed: int = 0) -> pyrt.Scene:
    rng = np.random.default_rng(seed)
    scene = pyrt.Scene()
    scene.add_spheres(rng.uniform(-10, 10, (n, 3)), rng.uniform(0.05, 0.3, n))
    return scene


def rate(scene, o, d, repeat=3) -> float:
    scene.cast_rays(origins=o, directions=d, surface=False)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        scene.cast_rays(origins=o, directions=d, surface=False)
        times.append(time.perf_counter() - t0)
    return len(o) / statistics.median(times) / 1e6


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="up to 10^4 objects")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(1)
    n_rays = 1 << 18
    o = rng.uniform(-12, 12, (n_rays, 3)).astype(np.float32)
    d = (rng.uniform(-10, 10, (n_rays, 3)) - o).astype(np.float32)
    sizes = [100, 1000, 10_000] + ([] if args.quick else [100_000, 1_000_000])
    print(f"{'objects':>9} {'BVH Mrays/s':>12} {'loop Mrays/s':>13} {'speed-up':>9}  "
          f"{'pack s':>7}")
    default = pack.TOP_LEVEL_MIN
    for n in sizes:
        scene = spheres(n)
        t0 = time.perf_counter()
        scene.stats()
        t_pack = time.perf_counter() - t0
        with_bvh = rate(scene, o, d)
        loop = float("nan")
        if n <= 100_000:
            pack.TOP_LEVEL_MIN = 10**12
            try:
                plain = spheres(n)
                sub = slice(0, n_rays if n <= 10_000 else n_rays // 64)
                loop = rate(plain, o[sub], d[sub], repeat=1 if n > 10_000 else 3)
            finally:
                pack.TOP_LEVEL_MIN = default
        bar = "#" * max(1, int(round(4 * np.log10(max(with_bvh, 1e-3)) + 8)))
        print(f"{n:9,d} {with_bvh:12.1f} {loop:13.3f} {with_bvh / loop:8.0f}x  {t_pack:7.2f}  "
              f"{bar}")


if __name__ == "__main__":
    main()
