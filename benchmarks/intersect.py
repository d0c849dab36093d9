"""``python -m benchmarks.intersect [--quick] [--rays N] [--repeat R]``: batch closest-hit
throughput per primitive and precision, with baselines run in the same process.

For every primitive: pyrt's kernel time (the launch over numpy arrays already in memory) and
end-to-end ``Scene.cast_rays`` (validation, launch, every output key), against the numpy
reference (pyrt.reference, float64/long double, what the tests trust). For the sphere also:
``cast_rays(surface=False)`` (t and ids), numba ``prange`` on all cores (t only, and the same
outputs as cast_rays; the ``bench`` extra), a lean float32 numpy sphere (t only), and the
streaming ceilings (kernels/streaming.cl: the same bytes in and out with no arithmetic), all
timed in turns so that the machine's drift hits them alike. Rays start 5 radii away, aimed so
that about half hit. Figures are medians of R runs; this machine is noisy, so compare ratios.
Then what a small query costs (``cast_rays`` on 1,024 and 16,384 rays, milliseconds a call)
and the torus section of issue 4 (benchmarks/torus.py).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import pyrt
from pyrt import buffers, queries
from pyrt import reference as ref
from pyrt.device import get_device
from pyrt.programs import get_program
from pyrt.timing import median_seconds

from . import numba_baselines

PRIMITIVES = {
    "sphere": lambda s: s.add_sphere([0, 0, 0], 1.0),
    "plane": lambda s: s.add_plane([0.2, 1.0, -0.1], 0.1),
    "box": lambda s: s.add_box([-1, -0.8, -0.9], [0.9, 0.8, 1.0]),
    "cylinder": lambda s: s.add_cylinder([0, -1, 0], [0.2, 1, 0.1], 0.8),
    "cone": lambda s: s.add_cone([0, -1, 0], 1.0, [0.1, 1, 0], 0.3),
    "disc": lambda s: s.add_disc([0, 0, 0], [0.2, 1, 0.3], 1.0, 0.2),
    "triangle": lambda s: s.add_triangle([-1, -0.9, 0], [1, -0.8, 0.1], [0, 1, -0.1]),
    "torus": lambda s: s.add_torus(1.0, 0.25),
}


def make_rays(n: int, dtype, seed: int = 1):
    rng = np.random.default_rng(seed)
    u = rng.normal(size=(n, 3))
    o = u / np.linalg.norm(u, axis=1)[:, None] * 5.0
    d = rng.normal(scale=0.8, size=(n, 3)) - o
    return np.ascontiguousarray(o, dtype), np.ascontiguousarray(d, dtype)


def median_rate(fn, n: int, repeat: int) -> float:
    """Mrays/s: n rays over the median of `repeat` timed calls after one warm-up."""
    return n / median_seconds(fn, repeat) / 1e6


def hit_outputs(n: int, dt) -> list[np.ndarray]:
    """Arrays for the baselines (t, geom, prim, uv, normal): scene_closest_hit's outputs
    (queries._hit_arrays) less its hit and front flags."""
    t, geom, prim, _, uv, normal, _ = queries._hit_arrays(n, dt)[0]
    return [t, geom, prim, uv, normal]


def pyrt_workloads(scene, o, d, surface: bool = True) -> tuple:
    """(kernel launch, end-to-end cast_rays) callables; surface=False: t and ids only."""
    n, dt = len(o), o.dtype
    job = queries._Launch(scene, None, o, d, 0.0, np.inf, dt, None, None)
    outs = queries._hit_arrays(n, dt)[0]

    def launch():
        for s, e in job.chunks():
            job.run("scene_closest_hit", s, e, [a[s:e] for a in outs], surface=surface)

    def e2e():
        scene.cast_rays(origins=o, directions=d, dtype=dt, surface=surface)
    return launch, e2e


def pyrt_rates(scene, o, d, repeat, surface: bool = True):
    """(kernel, end to end) Mrays/s of cast_rays; surface=False: t and ids only."""
    launch, e2e = pyrt_workloads(scene, o, d, surface)
    return median_rate(launch, len(o), repeat), median_rate(e2e, len(o), repeat)


# An untimed pause before each timed call: numba's OpenMP workers busy-wait for a while after
# a parallel loop returns and take a core from whatever runs next (measured: the torus kernel
# timed right after numba's quartic ran 57 Mrays/s, 70 after a 50 ms pause).
SETTLE_SECONDS = 0.1


def interleaved_times(workloads: dict, repeat: int) -> dict:
    """Seconds of each callable per round, timed in turns (one call of each per round,
    `repeat` rounds after a warm-up round), so that the machine's drift hits them all alike;
    each call starts after SETTLE_SECONDS of quiet."""
    for fn in workloads.values():
        fn()
    times: dict = {name: [] for name in workloads}
    for _ in range(repeat):
        for name, fn in workloads.items():
            time.sleep(SETTLE_SECONDS)
            start = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - start)
    return times


def interleaved_rates(workloads: dict, n: int, repeat: int, times: dict | None = None) -> dict:
    """Mrays/s of each callable (medians of interleaved_times, or of `times` given)."""
    times = interleaved_times(workloads, repeat) if times is None else times
    return {name: n / float(np.median(t)) / 1e6 for name, t in times.items()}


def paired_ratio(times: dict, fast: str, slow: str) -> float:
    """The median over rounds of slow's time / fast's time in the same round: fast's speed as
    a fraction of slow's, with the drift between rounds cancelled."""
    return float(np.median(np.asarray(times[slow]) / np.asarray(times[fast])))


def numpy_reference_rate(scene, o, d, repeat):
    m = min(len(o), 1 << 17)
    o, d = o[:m].astype(np.float64), d[:m].astype(np.float64)
    return median_rate(lambda: ref.closest(ref.crossings(scene.objects, o, d), m), m,
                       max(1, repeat // 2))


def numpy_lean_sphere(o, d):
    """The sphere as a numpy user writes it: float32 arrays, t only (a callable)."""
    def run():
        a = np.einsum("ij,ij->i", d, d)
        h = np.einsum("ij,ij->i", d, o)
        c = np.einsum("ij,ij->i", o, o) - o.dtype.type(1)
        disc = h * h - a * c
        s = np.sqrt(np.maximum(disc, 0))
        t1, t2 = (-h - s) / a, (-h + s) / a
        t = np.where(t1 > 0, t1, np.where(t2 > 0, t2, np.inf))
        return np.where(disc > 0, t, np.inf)
    return run


def streaming(o, d, ids_only: bool = False):
    """The streaming-ceiling kernel over the same arrays (a callable)."""
    cd = get_device(None)
    dt = o.dtype
    precision = "float64" if dt == np.float64 else "float32"
    lanes = queries.lanes(cd, precision)
    program = get_program(cd, "streaming", precision,
                          ("-D", f"PYRT_HAS_FP64={int(cd.has_fp64)}", "-D", f"PYRT_LANES={lanes}"))
    kernel = program.kernel("stream_ids" if ids_only else "stream_hits")
    n = len(o)
    outs = queries._hit_arrays(n, dt)[0][:4 if ids_only else 7]  # scene_closest_hit's arrays

    def run():
        ins = [buffers.input_buffer(cd, a) for a in (o, d)]
        out_bufs = [buffers.output_buffer(cd, a) for a in outs]
        kernel(cd.queue, (buffers.global_size(-(-n // lanes), queries.LOCAL_SIZE),),
               (queries.LOCAL_SIZE,), *ins, *out_bufs, np.uint64(n))
        buffers.read_back_all(cd, list(zip(out_bufs, outs)))
    return run


def numba_workloads(o, d) -> dict:
    """numba's sphere kernels with preallocated outputs (to compare with kernel time) and with
    fresh ones (to compare end to end); {} without numba."""
    if not numba_baselines.available():
        return {}
    n, dt = len(o), o.dtype
    t = np.empty(n, dt)
    outs = hit_outputs(n, dt)
    c = [0, 0, 0]
    return {
        "numba t": lambda: numba_baselines.sphere_t(o, d, c, 1.0, t),
        "numba t e2e": lambda: numba_baselines.sphere_t(o, d, c, 1.0, np.empty(n, dt)),
        "numba hits": lambda: numba_baselines.sphere_hits(o, d, c, 1.0, outs),
        "numba hits e2e": lambda: numba_baselines.sphere_hits(o, d, c, 1.0,
                                                              hit_outputs(n, dt)),
    }


def verdict(ok: bool) -> str:
    return "met" if ok else "NOT met"


COLUMNS = ["kernel", "e2e", "t,ids kernel", "t,ids e2e", "numba t", "numba t e2e",
           "numba hits", "numba hits e2e", "numpy f32 t", "streaming", "streaming ids"]


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="2^20 rays, 3 repeats")
    parser.add_argument("--rays", type=int, default=None, help="rays per run (default 2^22)")
    parser.add_argument("--repeat", type=int, default=None, help="timed runs (default 5)")
    args = parser.parse_args(argv)
    n = args.rays or (1 << 20 if args.quick else 1 << 22)
    repeat = args.repeat or (3 if args.quick else 5)
    cd = get_device(None)
    print(f"device: {cd.name}; {n} rays, median of {repeat}; Mrays/s")
    print(f"{'primitive':9} {'dtype':7} {'kernel':>8} {'e2e':>8} {'numpy ref':>9} "
          f"{'kernel/ref':>10}")
    worst_ref_ratio = np.inf
    sphere = {}
    for kind, add in PRIMITIVES.items():
        scene = pyrt.Scene()
        add(scene)
        for dt in (np.float32, np.float64):
            o, d = make_rays(n, dt)
            kernel, e2e = pyrt_rates(scene, o, d, repeat)
            numpy_ref = numpy_reference_rate(scene, o, d, repeat)
            worst_ref_ratio = min(worst_ref_ratio, kernel / numpy_ref)
            print(f"{kind:9} {np.dtype(dt).name:7} {kernel:8.1f} {e2e:8.1f} {numpy_ref:9.2f} "
                  f"{kernel / numpy_ref:9.0f}x", flush=True)
            if kind == "sphere":
                sphere[np.dtype(dt).name] = (scene, o, d)
    print("\nsphere, same rays, every workload timed in turns; 't,ids' is "
          "cast_rays(surface=False), 'e2e' allocates fresh outputs:")
    print(f"{'dtype':7} " + " ".join(f"{c:>{max(7, len(c))}}" for c in COLUMNS))
    f32, f32_times = {}, {}
    for name, (scene, o, d) in sphere.items():
        full_k, full_e = pyrt_workloads(scene, o, d)
        lean_k, lean_e = pyrt_workloads(scene, o, d, surface=False)
        work = {"kernel": full_k, "e2e": full_e, "t,ids kernel": lean_k, "t,ids e2e": lean_e,
                **numba_workloads(o, d), "numpy f32 t": numpy_lean_sphere(o, d),
                "streaming": streaming(o, d), "streaming ids": streaming(o, d, ids_only=True)}
        times = interleaved_times(work, max(repeat, 9))
        r = interleaved_rates(work, len(o), repeat, times)
        print(f"{name:7} " + " ".join(f"{r.get(c, float('nan')):>{max(7, len(c))}.1f}"
                                      for c in COLUMNS), flush=True)
        if name == "float32":
            f32, f32_times = r, times
    r = f32
    print("\nissue 3 targets (sphere, float32), like for like:")
    if "numba t" in r:
        print(f"  kernel >= 1.5x numba: t and ids {r['t,ids kernel'] / r['numba t']:.2f}x numba "
              f"t-only ({verdict(r['t,ids kernel'] >= 1.5 * r['numba t'])}); every output "
              f"{r['kernel'] / r['numba hits']:.2f}x numba with the same outputs "
              f"({verdict(r['kernel'] >= 1.5 * r['numba hits'])})")
        print(f"  end to end >= 1.0x numba (fresh outputs both): t and ids "
              f"{r['t,ids e2e'] / r['numba t e2e']:.2f}x "
              f"({verdict(r['t,ids e2e'] >= r['numba t e2e'])}); every output "
              f"{r['e2e'] / r['numba hits e2e']:.2f}x ({verdict(r['e2e'] >= r['numba hits e2e'])})")
    else:
        print("  numba: not installed (pip install 'pyrt-opencl[bench]'); numba ratios skipped")
    full = paired_ratio(f32_times, "kernel", "streaming")
    lean = paired_ratio(f32_times, "t,ids kernel", "streaming ids")
    print(f"  kernel >= 0.7x its streaming ceiling (the same bytes in and out; median of the "
          f"per-round ratios): every output {full:.2f}x ({verdict(full >= 0.7)}); t and ids "
          f"{lean:.2f}x ({verdict(lean >= 0.7)})")
    print(f"  every primitive >= 5x the numpy reference: worst {worst_ref_ratio:.0f}x "
          f"({verdict(worst_ref_ratio >= 5)})")
    from .latency import sphere_calls  # (it imports from here)

    sphere_calls(repeat)
    from . import torus  # the torus section of issue 4, side by side in the same run
    m = max(torus.MIN_RAYS, n // 4)
    print(f"\ntorus (R = 1, r = 0.25), {m} rays aimed at its bounding box:")
    torus.report(m, repeat)


if __name__ == "__main__":
    main()
