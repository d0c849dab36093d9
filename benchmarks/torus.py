"""``python -m benchmarks.torus [--quick]``: torus throughput (issue 4), baselines in one run
(``python -m benchmarks.intersect`` runs the same section after its own table).

pyrt's torus (kernel time and end to end) against: pyrt's sphere on the same rays; numba
``prange`` with a textbook closed-form quartic (float64, and float32 with its error); Open3D's
``RaycastingScene`` on tessellated tori (128×32 and 512×128 quads, open3d-cpu, which needs
Debian's libusb-1.0-0; skipped with a note where absent) with its t error. Torus R = 1,
r = 0.25 in POV-Ray's x–z ring; rays from 5 sizes away, aimed at the bounding box.
"""

from __future__ import annotations

import argparse

import numpy as np

import pyrt
from pyrt import reference as ref

from . import numba_baselines
from .intersect import interleaved_rates, median_rate, pyrt_workloads

BIG, SMALL = 1.0, 0.25
# Fewer rays than this bias the float64 ratio toward pyrt: numba's call overhead, and its
# OpenMP workers' wake-up after the untimed pause, weigh on short batches (measured, 2^18 rays
# timed in turns with pyrt: numba 13.9 Mrays/s, alone 17.7; 2^20 rays: 20.0 and 20.1), so the
# quick run has fewer repeats, not fewer rays.
MIN_RAYS = 1 << 20


def torus_rays(n: int, dtype, seed: int = 4):
    rng = np.random.default_rng(seed)
    u = rng.normal(size=(n, 3))
    o = u / np.linalg.norm(u, axis=1)[:, None] * 5 * (BIG + SMALL)
    target = rng.uniform(-1, 1, (n, 3)) * [BIG + SMALL, SMALL, BIG + SMALL]
    return np.ascontiguousarray(o, dtype), np.ascontiguousarray(target - o, dtype)


def t_error(t, t_ref):
    """(wrong hit/miss, 99.9th percentile and max of the relative t error)."""
    both = np.isfinite(t) & np.isfinite(t_ref)
    wrong = int(np.sum(np.isfinite(t) != np.isfinite(t_ref)))
    err = np.abs(t[both] - t_ref[both]) / t_ref[both]
    return wrong, float(np.quantile(err, 0.999)), float(err.max())


def distance_error_in_r(t, t_ref, d):
    """The largest |Δt|·|d| over rays that both hit, in units of the tube radius r."""
    both = np.isfinite(t) & np.isfinite(t_ref)
    return float(np.max(np.abs(t[both] - t_ref[both]) * np.linalg.norm(d[both], axis=1))
                 / SMALL)


def open3d_rates(o, d, repeat, t_ref_sample, m):
    try:
        import open3d as o3d
    except (ImportError, OSError) as exc:
        return f"open3d not available ({exc.__class__.__name__}: {exc}); pip install open3d-cpu"
    rows = []
    for radial, tubular in ((128, 32), (512, 128)):
        mesh = o3d.geometry.TriangleMesh.create_torus(torus_radius=BIG, tube_radius=SMALL,
                                                      radial_resolution=radial,
                                                      tubular_resolution=tubular)
        # Open3D's ring lies in the x–y plane: turn it into POV-Ray's x–z ring
        mesh.rotate(np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]]), center=(0, 0, 0))
        scene = o3d.t.geometry.RaycastingScene()
        scene.add_triangles(o3d.t.geometry.TriangleMesh.from_legacy(mesh))
        rays = np.concatenate([o, d], axis=1).astype(np.float32)

        def run(rays=rays, scene=scene):
            return scene.cast_rays(o3d.core.Tensor(rays))["t_hit"].numpy()
        rate = median_rate(run, len(o), repeat)
        t = run()[:m].astype(np.float64)
        rows.append((f"{radial}x{tubular}", rate, t_error(t, t_ref_sample),
                     distance_error_in_r(t, t_ref_sample, d[:m].astype(np.float64))))
    return rows


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="3 repeats instead of 5")
    args = parser.parse_args(argv)
    n = MIN_RAYS
    repeat = 3 if args.quick else 5
    print(f"{n} rays, median of {repeat}; Mrays/s")
    report(n, repeat)


def report(n: int, repeat: int) -> None:
    """The torus comparisons and issue 4's targets (also run by benchmarks.intersect)."""
    torus, sphere = pyrt.Scene(), pyrt.Scene()
    torus.add_torus(BIG, SMALL)
    sphere.add_sphere([0, 0, 0], BIG + SMALL)
    m = min(n, 50_000)
    results = {}
    for dt in (np.float32, np.float64):
        o, d = torus_rays(n, dt)
        t_ref, _, _, _ = ref.closest(ref.crossings(torus.objects, o[:m], d[:m]), m)
        # torus, sphere and numba timed in turns, so that the machine's drift hits them alike
        tk, te = pyrt_workloads(torus, o, d)
        tk_t, _ = pyrt_workloads(torus, o, d, surface=False)
        sk, _ = pyrt_workloads(sphere, o, d)
        out = np.empty(n, dt)
        work = {"torus": tk, "torus e2e": te, "torus t": tk_t, "sphere": sk}
        if numba_baselines.available():
            work["numba"] = lambda o=o, d=d, out=out: numba_baselines.torus_t(o, d, BIG, SMALL,
                                                                             out)
        rates = interleaved_rates(work, n, repeat)
        k_t, e_t, k_s = rates["torus"], rates["torus e2e"], rates["sphere"]
        k_tt = rates["torus t"]
        t_got = torus.cast_rays(origins=o[:m], directions=d[:m], dtype=dt).t_hit.astype(float)
        wrong, q, worst = t_error(t_got, t_ref)
        name = np.dtype(dt).name
        results[name] = (k_t, k_s, o, d, t_ref, k_tt)
        print(f"pyrt torus {name}: kernel {k_t:.1f} (t and ids only {k_tt:.1f}), e2e "
              f"{e_t:.1f}; sphere kernel {k_s:.1f} (torus/sphere {k_t / k_s:.2f}); t rel. error "
              f"99.9% {q:.1e}, max {worst:.1e}, wrong hit/miss {wrong}", flush=True)
        if numba_baselines.available():
            rate = rates["numba"]
            wrong, q, worst = t_error(out[:m].astype(float), t_ref)
            results[name] += (rate,)
            print(f"  numba closed-form quartic {name} (t only): {rate:.1f} (pyrt t and ids / "
                  f"numba {k_tt / rate:.2f}, every output / numba {k_t / rate:.2f}); t rel. "
                  f"error 99.9% {q:.1e}, max {worst:.1e}, wrong hit/miss {wrong} of {m}",
                  flush=True)
        else:
            print("  numba: not installed (the bench extra); skipped")
    k32, s32, o32, d32, t_ref32 = results["float32"][:5]
    o3 = open3d_rates(o32, d32, repeat, t_ref32, m)
    if isinstance(o3, str):
        print(f"  {o3}")
    else:
        for label, rate, (wrong, q, worst), in_r in o3:
            print(f"  open3d RaycastingScene, torus {label}: {rate:.1f} (pyrt float32 / open3d "
                  f"{k32 / rate:.2f}); t rel. error 99.9% {q:.1e}, max {worst:.1e} "
                  f"({in_r:.1%} of r), wrong hit/miss {wrong} of {m}")
    print("\nissue 4 targets:")
    print(f"  torus float32 >= 0.4x sphere float32: {k32 / s32:.2f}x "
          f"({'met' if k32 >= 0.4 * s32 else 'NOT met'})")
    if len(results["float64"]) > 6:
        # numba computes t alone: pyrt's t-and-ids kernel is the like-for-like figure
        k64, nb64 = results["float64"][5], results["float64"][6]
        print(f"  torus float64 >= 3x numba float64 (t and ids vs t): {k64 / nb64:.2f}x "
              f"({'met' if k64 >= 3 * nb64 else 'NOT met'}; every output "
              f"{results['float64'][0] / nb64:.2f}x)")
    if not isinstance(o3, str):
        worst_ratio = min(k32 / rate for _, rate, _, _ in o3)
        print(f"  torus float32 >= 2x open3d: {worst_ratio:.2f}x at worst "
              f"({'met' if worst_ratio >= 2 else 'NOT met'})")


if __name__ == "__main__":
    main()
