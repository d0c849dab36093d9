"""``python -m benchmarks.latency [--quick]``: what a query costs besides its rays, for callers
that cast small batches (a picking loop, a sensor's few hundred rays per step).

One sphere: ``cast_rays`` on 1,024 and 16,384 float32 rays, milliseconds a call, in turns with
numba's t-only kernel on the same rays (almost no fixed cost). Then microseconds a call for
1, 256 and 4,096 rays at a 1,280-face icosphere (``trimesh.creation.icosphere(3)``), float32:
pyrt's ``cast_rays`` (every output, and t and ids) and ``test_occlusions`` against Open3D's
``RaycastingScene.cast_rays`` and ``test_occlusions`` and embreex (``run``, one thread) on the
same mesh and rays. Medians over rounds of CALLS calls each, the workloads in turns; peers
missing from the ``bench`` extra are skipped with a note.
"""

from __future__ import annotations

import argparse

import numpy as np

import pyrt

from . import numba_baselines
from .intersect import interleaved_times, make_rays
from .mesh import embreex_workload, open3d_workload

SPHERE_CALLS = 100
CALLS = 200


def _calls(fn, n: int):
    return lambda: [fn() for _ in range(n)]


def sphere_calls(repeat: int) -> None:
    """``cast_rays`` on 1,024 and 16,384 rays at one sphere against numba (ms a call)."""
    scene = pyrt.Scene()
    scene.add_sphere([0, 0, 0], 1.0)
    print(f"\nsmall batches (one sphere, float32; ms a call, median of {repeat} rounds of "
          f"{SPHERE_CALLS} calls):")
    for n in (1024, 16384):
        o, d = make_rays(n, np.float32)
        out = np.empty(n, np.float32)
        work = {"cast_rays": _calls(lambda: scene.cast_rays(origins=o, directions=d),
                                    SPHERE_CALLS),
                "t,ids": _calls(lambda: scene.cast_rays(origins=o, directions=d,
                                                        surface=False), SPHERE_CALLS)}
        if numba_baselines.available():
            work["numba t"] = _calls(
                lambda: numba_baselines.sphere_t(o, d, (0, 0, 0), 1.0, out), SPHERE_CALLS)
        times = interleaved_times(work, repeat)
        print(f"  {n:6,d} rays: " + ", ".join(
            f"{name} {float(np.median(t)) * 1e3 / SPHERE_CALLS:.3f}"
            for name, t in times.items()), flush=True)


def mesh_calls(repeat: int) -> None:
    """Microseconds a call on a small mesh, pyrt and its peers in turns."""
    try:
        import trimesh
    except ImportError:
        print("\ntrimesh missing (the mesh extra): no small-mesh latencies")
        return
    m = trimesh.creation.icosphere(subdivisions=3)
    v, f = np.asarray(m.vertices), np.asarray(m.faces)
    scene = pyrt.Scene()
    scene.add_mesh(v, f)
    print(f"\nsmall batches at a {len(f):,}-face icosphere (float32; µs a call, median of "
          f"{repeat} rounds of {CALLS} calls):")
    rng = np.random.default_rng(3)
    notes = []
    for n in (1, 256, 4096):
        o = np.array([0.0, 0.0, -3.0], np.float32)
        d = (rng.normal(scale=0.3, size=(n, 3)) + [0, 0, 1]).astype(np.float32)
        work = {"cast_rays": lambda: scene.cast_rays(origins=o, directions=d),
                "t,ids": lambda: scene.cast_rays(origins=o, directions=d, surface=False),
                "test_occlusions": lambda: scene.test_occlusions(origins=o, directions=d)}
        for label, occlusion in (("open3d cast_rays", False), ("open3d test_occlusions", True)):
            fn, note = open3d_workload(v, f, o, d, occlusion=occlusion)
            if fn is None:
                notes.append(note)
            else:
                work[label] = fn
        fn, note = embreex_workload(v, f, o, d)
        if fn is None:
            notes.append(note)
        else:
            work["embreex"] = fn
        times = interleaved_times({k: _calls(w, CALLS) for k, w in work.items()}, repeat)
        print(f"  {n:5,d} rays: " + ", ".join(
            f"{name} {float(np.median(t)) * 1e6 / CALLS:.0f}" for name, t in times.items()),
            flush=True)
    for note in dict.fromkeys(notes):
        print(f"  skipped: {note}")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="3 rounds instead of 7")
    args = ap.parse_args(argv)
    repeat = 3 if args.quick else 7
    sphere_calls(repeat)
    mesh_calls(repeat)


if __name__ == "__main__":
    main()
