"""``python -m benchmarks.intersect [--quick] [--rays N] [--repeat R]``: batch closest-hit
throughput per primitive and precision, with baselines run in the same process.

For every primitive: pyrt's kernel time (the launch over numpy arrays already in memory) and
end-to-end ``Scene.cast_rays`` (validation, launch, every output key), against the numpy
reference (pyrt.reference, float64/long double, what the tests trust). For the sphere also:
numba ``prange`` on all cores (t only, and the same outputs as cast_rays; the ``bench``
extra), a lean float32 numpy sphere (t only), and the streaming ceiling (kernels/streaming.cl:
the same bytes in and out with no arithmetic). Rays start 5 radii away, aimed so that about
half hit. Figures are medians of R runs; this machine is noisy, so compare ratios.
"""

from __future__ import annotations

import argparse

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


def hit_outputs(n: int, dt, front: bool = True) -> list[np.ndarray]:
    outs = [np.empty(n, dt), np.empty(n, np.int32), np.empty(n, np.int32),
            np.empty((n, 2), dt), np.empty((n, 3), dt)]
    return outs + [np.empty(n, np.uint8)] if front else outs


def pyrt_rates(scene, o, d, repeat, surface: bool = True):
    """(kernel, end to end) Mrays/s of cast_rays; surface=False: t and ids only."""
    n, dt = len(o), o.dtype
    job = queries._Launch(scene, None, o, d, 0.0, np.inf, dt, None, None)
    outs = hit_outputs(n, dt)
    flag = [np.int32(int(surface))]

    def launch():
        for s, e in job.chunks():
            job.run("scene_closest_hit", s, e, [a[s:e] for a in outs], tail=flag)
    kernel = median_rate(launch, n, repeat)
    e2e = median_rate(lambda: scene.cast_rays(origins=o, directions=d, dtype=dt,
                                              surface=surface), n, repeat)
    return kernel, e2e


def numpy_reference_rate(scene, o, d, repeat):
    m = min(len(o), 1 << 17)
    o, d = o[:m].astype(np.float64), d[:m].astype(np.float64)
    return median_rate(lambda: ref.closest(ref.crossings(scene.objects, o, d), m), m,
                       max(1, repeat // 2))


def numpy_lean_sphere_rate(o, d, repeat):
    """The sphere as a numpy user writes it: float32 arrays, t only."""
    def run():
        a = np.einsum("ij,ij->i", d, d)
        h = np.einsum("ij,ij->i", d, o)
        c = np.einsum("ij,ij->i", o, o) - o.dtype.type(1)
        disc = h * h - a * c
        s = np.sqrt(np.maximum(disc, 0))
        t1, t2 = (-h - s) / a, (-h + s) / a
        t = np.where(t1 > 0, t1, np.where(t2 > 0, t2, np.inf))
        return np.where(disc > 0, t, np.inf)
    return median_rate(run, len(o), repeat)


def streaming_rate(o, d, repeat, ids_only: bool = False):
    cd = get_device(None)
    dt = o.dtype
    precision = "float64" if dt == np.float64 else "float32"
    lanes = queries.lanes(cd, dt)
    program = get_program(cd, "streaming", precision,
                          ("-D", f"PYRT_HAS_FP64={int(cd.has_fp64)}", "-D", f"PYRT_LANES={lanes}"))
    kernel = program.kernel("stream_ids" if ids_only else "stream_hits")
    n = len(o)
    outs = hit_outputs(n, dt, front=False)[:3 if ids_only else 5]

    def run():
        ins = [buffers.input_buffer(cd, a) for a in (o, d)]
        out_bufs = [buffers.output_buffer(cd, a) for a in outs]
        kernel(cd.queue, (buffers.global_size(-(-n // lanes), queries.LOCAL_SIZE),),
               (queries.LOCAL_SIZE,), *ins, *out_bufs, np.uint64(n))
        for buf, arr in zip(out_bufs, outs):
            buffers.read_back(cd, buf, arr)
    return median_rate(run, n, repeat)


def numba_rates(o, d, repeat):
    if not numba_baselines.available():
        return None
    n, dt = len(o), o.dtype
    # end to end, as cast_rays: fresh output arrays every call
    return (median_rate(lambda: numba_baselines.sphere_t(o, d, [0, 0, 0], 1.0, np.empty(n, dt)),
                        n, repeat),
            median_rate(lambda: numba_baselines.sphere_hits(o, d, [0, 0, 0], 1.0,
                                                            hit_outputs(n, dt, front=False)),
                        n, repeat))


def verdict(ok: bool) -> str:
    return "met" if ok else "NOT met"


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
                lean = pyrt_rates(scene, o, d, repeat, surface=False)
                sphere[np.dtype(dt).name] = (kernel, e2e, o, d, lean)
    print("\nsphere baselines (same rays); pyrt 't, ids' is cast_rays(surface=False):")
    print(f"{'dtype':7} {'kernel':>7} {'e2e':>6} {'t,ids k':>8} {'t,ids e2e':>9} "
          f"{'numba t':>8} {'numba hits':>10} {'numpy f32 t':>11} {'streaming':>9} {'str. ids':>9}")
    for name, (kernel, e2e, o, d, (lean_k, lean_e)) in sphere.items():
        nb = numba_rates(o, d, repeat)
        lean = numpy_lean_sphere_rate(o, d, repeat)
        stream = streaming_rate(o, d, repeat)
        stream_ids = streaming_rate(o, d, repeat, ids_only=True)
        nb_t, nb_hits = nb if nb else (float("nan"), float("nan"))
        print(f"{name:7} {kernel:7.1f} {e2e:6.1f} {lean_k:8.1f} {lean_e:9.1f} {nb_t:8.1f} "
              f"{nb_hits:10.1f} {lean:11.1f} {stream:9.1f} {stream_ids:9.1f}", flush=True)
        if name == "float32":
            f32 = (kernel, e2e, lean_k, lean_e, nb, stream, stream_ids)
    kernel, e2e, lean_k, lean_e, nb, stream, stream_ids = f32
    print("\nissue 3 targets (sphere, float32), like for like:")
    if nb:
        nb_t, nb_hits = nb
        print(f"  kernel >= 1.5x numba: t and ids {lean_k / nb_t:.2f}x numba t-only "
              f"({verdict(lean_k >= 1.5 * nb_t)}); every output {kernel / nb_hits:.2f}x numba "
              f"with the same outputs ({verdict(kernel >= 1.5 * nb_hits)})")
        print(f"  end to end >= 1.0x numba: t and ids {lean_e / nb_t:.2f}x "
              f"({verdict(lean_e >= nb_t)}); every output {e2e / nb_hits:.2f}x "
              f"({verdict(e2e >= nb_hits)})")
    else:
        print("  numba: not installed (pip install 'pyrt-opencl[bench]'); numba ratios skipped")
    print(f"  kernel >= 0.7x its streaming ceiling (the same bytes in and out): every output "
          f"{kernel / stream:.2f}x ({verdict(kernel >= 0.7 * stream)}); t and ids "
          f"{lean_k / stream_ids:.2f}x ({verdict(lean_k >= 0.7 * stream_ids)})")
    print(f"  every primitive >= 5x the numpy reference: worst {worst_ref_ratio:.0f}x "
          f"({verdict(worst_ref_ratio >= 5)})")
    from . import torus  # the torus section of issue 4, side by side in the same run
    m = max(1 << 16, n // 4)
    print(f"\ntorus (R = 1, r = 0.25), {m} rays aimed at its bounding box:")
    torus.report(m, repeat)


if __name__ == "__main__":
    main()
