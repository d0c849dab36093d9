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
from .mesh import embreex_workload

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


def _open3d(v, f, o, d):
    """(cast, occlusions) callables on Open3D's RaycastingScene, or None."""
    try:
        import open3d as o3d
    except Exception:  # noqa: BLE001 - a missing peer is a note, never a failure
        return None
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.core.Tensor(v.astype(np.float32)),
                        o3d.core.Tensor(f.astype(np.uint32)))
    rays = np.ascontiguousarray(np.concatenate([np.broadcast_to(o, d.shape), d], axis=1),
                                np.float32)

    def cast():  # the caller's numpy rays in, numpy results out, as pyrt's calls
        hits = scene.cast_rays(o3d.core.Tensor(rays))
        return hits["t_hit"].numpy(), hits["geometry_ids"].numpy()

    def occluded():
        return scene.test_occlusions(o3d.core.Tensor(rays)).numpy()

    return cast, occluded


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
        o3d = _open3d(v, f, o, d)
        if o3d is None:
            notes.append("open3d unavailable")
        else:
            work["open3d cast_rays"], work["open3d test_occlusions"] = o3d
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
