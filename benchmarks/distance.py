"""``python -m benchmarks.distance [--quick]``: point-to-mesh distance queries
(``Scene.compute_distance``) against Open3D's ``RaycastingScene.compute_distance`` on
``trimesh.creation.icosphere(6)`` (81,920 triangles, unit radius).

Two point sets of 2^18 (2^16 with --quick): "near", points within 0.1 of the surface (a
signed-distance field's narrow band, collision margins), and "volume", uniform in the cube
[−1.5, 1.5]^3 (a whole grid; points near the centre are nearly equidistant from every face,
the worst case of any BVH search). Mpoints/s, medians of rounds timed in turns, and the
largest difference from pyrt's float64 answer. Open3D missing from the ``bench`` extra is
skipped with a note.
"""

from __future__ import annotations

import argparse

import numpy as np

import pyrt

from .intersect import interleaved_rates


def point_sets(n: int, rng: np.random.Generator) -> dict:
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    near = u * rng.uniform(0.9, 1.1, size=(n, 1))
    volume = rng.uniform(-1.5, 1.5, size=(n, 3))
    return {"near": near.astype(np.float32), "volume": volume.astype(np.float32)}


def open3d_distance(v, f):
    try:
        import open3d as o3d
    except Exception as exc:  # noqa: BLE001 - a missing peer is a note, never a failure
        return None, f"open3d unavailable ({type(exc).__name__}: {exc})"
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.core.Tensor(v.astype(np.float32)),
                        o3d.core.Tensor(f.astype(np.uint32)))
    return (lambda q: scene.compute_distance(o3d.core.Tensor(q)).numpy()), ""


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="2^16 points, 3 rounds")
    args = ap.parse_args(argv)
    try:
        import trimesh
    except ImportError:
        print("trimesh missing (the mesh extra): no distance benchmark")
        return
    n, repeat = (1 << 16, 3) if args.quick else (1 << 18, 5)
    mesh = trimesh.creation.icosphere(subdivisions=6)
    v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    scene = pyrt.Scene()
    scene.add_mesh(v, f)
    o3d_fn, why = open3d_distance(v, f)
    if o3d_fn is None:
        print(f"  (Open3D skipped: {why})")
    print(f"point-to-mesh distance, icosphere(6), {n:,d} points, Mpoints/s "
          f"(median of {repeat} rounds) and max |error| against pyrt float64:")
    for name, q in point_sets(n, np.random.default_rng(7)).items():
        exact = scene.compute_distance(q, dtype=np.float64)
        work = {"pyrt float32": lambda q=q: scene.compute_distance(q),
                "pyrt float64": lambda q=q: scene.compute_distance(q, dtype=np.float64)}
        if o3d_fn is not None:
            work["Open3D"] = lambda q=q: o3d_fn(q)
        rates = interleaved_rates(work, n, repeat)
        errors = {k: float(np.max(np.abs(fn() - exact))) for k, fn in work.items()}
        print(f"  {name:6s}: " + ", ".join(f"{k} {rates[k]:.3f} ({errors[k]:.1e})"
                                          for k in work), flush=True)
        if o3d_fn is not None:
            print(f"          pyrt float32 / Open3D {rates['pyrt float32'] / rates['Open3D']:.2f}×")


if __name__ == "__main__":
    main()
