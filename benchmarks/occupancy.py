"""``python -m benchmarks.occupancy [--quick]``: inside tests of points against a closed mesh,
``Scene.contains`` against Open3D's ``RaycastingScene.compute_occupancy`` and trimesh's
``Trimesh.contains`` (the bench extra's peers; a missing one is skipped with a note), timed in
turns, medians of 5 (quick: 3).

Mesh: ``trimesh.creation.icosphere(subdivisions=6)`` (81,920 faces, radius 1). Points: 2^20
uniform in [-1.3, 1.3]^3 (quick: 2^18), and the reference is the sphere they approximate
(|p| < 1), leaving out the band 0.995 < |p| < 1.005 that holds the facets. Then the hard
points: for every vertex, the point 0.3 before it along ``pyrt.occupancy.MESH_DIRECTION``
(inside or outside the sphere, as the vertex lies), whose parity ray for pyrt runs through
the vertex: what a count that counts a vertex once per face gets wrong. Peers ray along their own directions, so their hard points are only ordinary points
near vertices; the report gives each tool's wrong answers on both sets.
"""

from __future__ import annotations

import argparse

import numpy as np

import pyrt

from .intersect import interleaved_times


def _peers(v, f):
    out = {}
    try:
        import open3d as o3d

        scene = o3d.t.geometry.RaycastingScene()
        scene.add_triangles(o3d.core.Tensor(v.astype(np.float32)),
                            o3d.core.Tensor(f.astype(np.uint32)))
        out["open3d compute_occupancy"] = lambda p: scene.compute_occupancy(
            o3d.core.Tensor(p.astype(np.float32))).numpy() > 0.5
    except Exception as exc:  # noqa: BLE001 - a missing peer is a note, never a failure
        print(f"  open3d unavailable ({type(exc).__name__}): skipped")
    try:
        import trimesh

        mesh = trimesh.Trimesh(v, f, process=False)
        out["trimesh contains"] = mesh.contains
    except Exception as exc:  # noqa: BLE001
        print(f"  trimesh unavailable ({type(exc).__name__}): skipped")
    return out


def hard_points(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points whose parity ray along MESH_DIRECTION passes through a vertex, and whether each
    lies inside the sphere (those 0.3 before the vertex along the ray toward it from inside,
    0.3 past it from outside)."""
    d = pyrt.occupancy.MESH_DIRECTION
    before = v - 0.3 * d  # the ray from here reaches the vertex at t = 0.3
    r = np.linalg.norm(before, axis=1)
    keep = (r < 0.99) | (r > 1.01)
    return before[keep], r[keep] < 1


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    import trimesh

    m = trimesh.creation.icosphere(subdivisions=6)
    v, f = np.asarray(m.vertices), np.asarray(m.faces)
    rng = np.random.default_rng(7)
    n = 1 << (18 if args.quick else 20)
    p = rng.uniform(-1.3, 1.3, size=(n, 3))
    r = np.linalg.norm(p, axis=1)
    keep = np.abs(r - 1) > 0.005
    p, want = p[keep], r[keep] < 1
    hard, hard_want = hard_points(v)
    scene = pyrt.Scene()
    scene.add_mesh(v, f)
    tools = {"pyrt contains float32": lambda q: scene.contains(q),
             "pyrt contains float64": lambda q: scene.contains(q, dtype=np.float64)}
    print(f"icosphere sub 6: {len(f):,} faces; {len(p):,} points (band left out), "
          f"{len(hard):,} aimed at vertices")
    tools.update(_peers(v, f))
    times = interleaved_times({k: (lambda t=t: t(p)) for k, t in tools.items()},
                              3 if args.quick else 5)
    base = float(np.median(times["pyrt contains float32"]))
    for name, tool in tools.items():
        sec = float(np.median(times[name]))
        wrong = int((tool(p) != want).sum())
        wrong_hard = int((tool(hard) != hard_want).sum())
        print(f"  {name}: {len(p) / sec / 1e6:.2f} Mpoints/s ({sec / base:.2f}x pyrt float32's "
              f"time); wrong {wrong} of {len(p):,}, aimed at vertices {wrong_hard} of "
              f"{len(hard):,}")


if __name__ == "__main__":
    main()
