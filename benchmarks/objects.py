"""``python -m benchmarks.objects [--quick]``: many objects, the top-level BVH against the plain
loop (issue 7): N random spheres (radius 0.05–0.3 in a 20-unit cube), 2^18 random rays through
the cube, closest hit t and ids, medians of 3. The loop is the same kernels with the top level
switched off (pack.TOP_LEVEL_MIN), so both run the same per-object code; the "BVH" column is
pyrt's default, which up to coherence.LOOP_TRY_OBJECTS objects takes the loop instead where
its probes find it faster; for the largest
scenes it traces a subset of the rays (at most ~1.2e9 ray-object tests a size, a few tenths of
a second). ``--plot PATH.svg`` draws both rates against the number of objects (log-log, needs
matplotlib from the bench extra; skipped with a note without it)."""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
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


LOOP_TESTS = 1.2e9  # ray-object tests the loop may take a size (the loop runs ~0.43 ns each)


def sizes(quick: bool) -> list[int]:
    """Half decades from 10^2 to 10^6 (quick: to 10^4)."""
    top = 4 if quick else 6
    return [int(round(10 ** (k / 2))) for k in range(4, 2 * top + 1)]


def measure(n: int, o, d) -> tuple[float, float, float]:
    """(top-level BVH Mrays/s, loop Mrays/s, packing seconds) for n random spheres."""
    scene = spheres(n)
    t0 = time.perf_counter()
    scene.stats()
    t_pack = time.perf_counter() - t0
    with_bvh = rate(scene, o, d)
    default = pack.TOP_LEVEL_MIN
    pack.TOP_LEVEL_MIN = 10**12
    try:
        m = int(min(len(o), max(1024, LOOP_TESTS // n))) // 16 * 16
        loop = rate(spheres(n), o[:m], d[:m], repeat=1 if n * m > 1e8 else 3)
    finally:
        pack.TOP_LEVEL_MIN = default
    return with_bvh, loop, t_pack


def scaling_plot(rows: list[tuple[int, float, float, float]], path: str) -> str:
    """Both rates against the number of objects, log-log, as SVG at `path` (written through a
    temporary file beside it, then renamed: never half a file); a note where it could not."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return "plot skipped: matplotlib not installed (the bench extra)"
    n = [r[0] for r in rows]
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    ax.loglog(n, [r[1] for r in rows], "o-", label="top-level BVH")
    ax.loglog(n, [r[2] for r in rows], "s--", label="loop over every object")
    ax.axvline(pack.TOP_LEVEL_MIN, color="0.7", lw=0.8)
    ax.annotate("top level from here", (pack.TOP_LEVEL_MIN, ax.get_ylim()[0]),
                xytext=(4, 4), textcoords="offset points", fontsize=8, color="0.4")
    ax.set_xlabel("random spheres in the scene")
    ax.set_ylabel("closest hit, t and ids (Mrays/s)")
    ax.set_title("pyrt, 2^18 random rays, float32, PoCL on 2 cores", fontsize=10)
    ax.grid(True, which="both", lw=0.3)
    ax.legend()
    fig.tight_layout()
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(suffix=".svg", dir=folder)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 is for secrets, not for a figure
    try:
        fig.savefig(tmp, format="svg", metadata={"Date": None})
        os.replace(tmp, path)
    finally:
        plt.close(fig)
        if os.path.exists(tmp):
            os.unlink(tmp)
    return f"plot written to {path}"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="up to 10^4 objects")
    ap.add_argument("--plot", metavar="PATH.svg", help="draw the scaling as SVG")
    args = ap.parse_args(argv)
    if args.plot is not None and not os.path.isdir(os.path.dirname(os.path.abspath(args.plot))):
        ap.error(f"--plot {args.plot!r}: its folder does not exist")
    rng = np.random.default_rng(1)
    n_rays = 1 << 18
    o = rng.uniform(-12, 12, (n_rays, 3)).astype(np.float32)
    d = (rng.uniform(-10, 10, (n_rays, 3)) - o).astype(np.float32)
    print(f"{'objects':>9} {'BVH Mrays/s':>12} {'loop Mrays/s':>13} {'speed-up':>9}  "
          f"{'pack s':>7}")
    rows = []
    # an untimed pass of the first size: the first timings of a process ran up to 1.6x slow on
    # the AVX2 host (100 spheres: 13.4 Mrays/s against 21.3 for the same loop timed next)
    measure(sizes(args.quick)[0], o, d)
    for n in sizes(args.quick):
        with_bvh, loop, t_pack = measure(n, o, d)
        rows.append((n, with_bvh, loop, t_pack))
        print(f"{n:9,d} {with_bvh:12.3f} {loop:13.4f} {with_bvh / loop:8.1f}x  {t_pack:7.2f}",
              flush=True)
    if args.plot:
        print(scaling_plot(rows, args.plot))


if __name__ == "__main__":
    main()
