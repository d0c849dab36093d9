"""``python -m benchmarks.device_check [--device SPEC] [--reference SPEC] [--rays N] [--quick]
[--json PATH]``: the same seeded queries on a target device and on a reference device, their
agreement and the target's throughput. Written for a GPU machine lent for a few minutes: one
command that builds every kernel family on its OpenCL device, checks the answers against the
PoCL CPU device's and times them.

Target: ``--device`` (the strings of ``device=``; default the first GPU, else the default
device). Reference: ``--reference`` (default ``"cpu"``). Workloads, in float32 and, where both
devices have fp64, float64:

- ``primitives``: one of each analytic primitive (three transformed) and a triangle, random
  rays from 5 sizes away: closest hit with every output, crossing counts, occlusion;
- ``sphere`` and ``torus`` alone (R = 1, r = 0.25), rays aimed at the bounding box (the torus
  benchmark's): closest hit, t and ids;
- ``mesh``: trimesh's icosphere (subdivisions 6, 81,920 faces; skipped with a note without
  trimesh, the mesh extra) seen by 512x512 pinhole rays (the image they are), t and ids.

Agreement, per workload: rays whose hit/miss differs, geometry ids that differ where both hit,
and the relative t difference where both hit the same object (99.9th percentile and max); it
"agrees" with at most 1 ray in 10^4 flipped or on another object, and t within 1e-5 (float32)
or 1e-12 (float64) at the 99.9th percentile (devices may round division and square root differently: OpenCL allows
float32 division 2.5 ulp). Throughput: Mrays/s of ``cast_rays``, medians of 5 after a warm-up,
on each device. ``--json`` writes every figure to a file (for $OUT on a lent machine).
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np
import pyopencl as cl

import pyrt
from pyrt.device import all_devices, get_device
from pyrt.errors import DeviceSelectionError
from pyrt.math.povray import povray_rotate, povray_translate
from pyrt.math.transforms import scale
from pyrt.timing import median_seconds

from .intersect import make_rays
from .mesh import pinhole
from .torus import torus_rays


def _primitives_scene() -> pyrt.Scene:
    s = pyrt.Scene()
    s.add_sphere([-3, 0, 0], 1.0)
    s.add_plane([0.2, 1.0, -0.1], -2.5)
    s.add_box([-1, -0.8, -0.9], [0.9, 0.8, 1.0], transform=povray_rotate([20, 30, 0]))
    s.add_cylinder([3, -1, 0], [3.2, 1, 0.1], 0.8)
    s.add_cone([0, -1, 3], 1.0, [0.1, 1, 3], 0.3)
    s.add_disc([0, 2, -3], [0.2, 1, 0.3], 1.0, 0.2)
    s.add_triangle([-1, -0.9, -3], [1, -0.8, -2.9], [0, 1, -3.1])
    s.add_torus(1.0, 0.25, transform=povray_translate([0, 0, 6]) @ scale([1.5, 1.5, 1.5]))
    s.add_torus(1.0, 0.6, transform=povray_translate([-3, 0, -4]) @ povray_rotate([60, 0, 0]))
    return s


def _workloads(n_rays: int) -> list[tuple[str, pyrt.Scene, dict, bool]]:
    """(name, scene, ray arguments, every output) for each workload; the mesh's only with
    trimesh (the mesh extra), as the other benchmarks skip a missing peer."""
    prim = _primitives_scene()
    o, d = make_rays(n_rays, np.float64, seed=7)  # from 5 sizes of the unit scene: here 25
    sphere, torus = pyrt.Scene(), pyrt.Scene()
    sphere.add_sphere([0, 0, 0], 1.25)
    torus.add_torus(1.0, 0.25)
    to, td = torus_rays(n_rays, np.float64)
    out = [("primitives", prim, {"origins": 5 * o, "directions": 5 * d}, True),
           ("sphere", sphere, {"origins": to, "directions": td}, False),
           ("torus", torus, {"origins": to, "directions": td}, False)]
    try:
        import trimesh
    except ImportError:
        print("trimesh missing (the mesh extra): no mesh workload")
        return out
    m = trimesh.creation.icosphere(subdivisions=6)
    mesh = pyrt.Scene()
    mesh.add_mesh(np.asarray(m.vertices), np.asarray(m.faces))
    side = 512
    po, pd = pinhole(side)
    out.append(("mesh", mesh, {"origins": po.astype(np.float64),
                               "directions": pd.reshape(side, side, 3).astype(np.float64)},
                False))
    return out


def compare(got: dict, ref: dict, precision: str) -> dict:
    """Agreement of two cast_rays results (arrays keyed as Hits)."""
    hit_g, hit_r = np.asarray(got["hit"]).ravel(), np.asarray(ref["hit"]).ravel()
    gid_g = np.asarray(got["geometry_ids"]).ravel()
    gid_r = np.asarray(ref["geometry_ids"]).ravel()
    both = hit_g & hit_r
    same = both & (gid_g == gid_r)
    t_g = np.asarray(got["t_hit"], np.float64).ravel()[same]
    t_r = np.asarray(ref["t_hit"], np.float64).ravel()[same]
    rel = np.abs(t_g - t_r) / np.maximum(np.abs(t_r), np.finfo(np.float64).tiny)
    out = {"rays": int(hit_r.size), "hits": int(hit_r.sum()),
           "hit_miss_differ": int((hit_g != hit_r).sum()),
           "geometry_differs": int((both & (gid_g != gid_r)).sum()),
           "t_rel_p999": float(np.percentile(rel, 99.9)) if rel.size else 0.0,
           "t_rel_max": float(rel.max()) if rel.size else 0.0}
    if "primitive_normals" in got and "primitive_normals" in ref:
        n_g = np.asarray(got["primitive_normals"], np.float64).reshape(-1, 3)[same]
        n_r = np.asarray(ref["primitive_normals"], np.float64).reshape(-1, 3)[same]
        cos = np.clip(np.einsum("ij,ij->i", n_g, n_r), -1.0, 1.0)
        out["normal_max_rad"] = float(np.arccos(cos).max()) if cos.size else 0.0
    t_tol = 1e-5 if precision == "float32" else 1e-12
    out["agrees"] = bool(out["hit_miss_differ"] + out["geometry_differs"] <= 1e-4 * out["rays"]
                         and out["t_rel_p999"] <= t_tol)
    return out


def _rate(fn, n: int) -> float:
    return n / median_seconds(fn, 5) / 1e6


def check(target, reference, n_rays: int) -> dict:
    """Every workload on both devices: agreement and Mrays/s (see the module docstring)."""
    precisions = ["float32"]
    if target.has_fp64 and reference.has_fp64:
        precisions.append("float64")
    report = {"target": target.name, "reference": reference.name, "rays": n_rays,
              "workloads": []}
    for name, scene, rays, surface in _workloads(n_rays):
        n = int(np.prod(np.broadcast_shapes(np.shape(rays["origins"])[:-1],
                                            np.shape(rays["directions"])[:-1])))
        for precision in precisions:
            dt = np.dtype(precision).type

            def cast(cd, dt=dt, scene=scene, rays=rays, surface=surface):
                return scene.cast_rays(**rays, dtype=dt, device=cd, surface=surface)

            def on_target():
                return cast(target)

            def on_reference():
                return cast(reference)

            t0 = time.perf_counter()
            got = on_target()  # the first call: the target's program builds included
            first = time.perf_counter() - t0
            ref = on_reference()
            row = {"workload": name, "precision": precision,
                   "first_call_s": round(first, 3), **compare(got, ref, precision)}
            if name == "primitives":
                counts = [scene.count_intersections(**rays, dtype=dt, device=cd)
                          for cd in (target, reference)]
                blocked = [scene.test_occlusions(**rays, dtype=dt, device=cd, tmax=30.0)
                           for cd in (target, reference)]
                row["counts_differ"] = int((counts[0] != counts[1]).sum())
                row["occlusion_differs"] = int((blocked[0] != blocked[1]).sum())
                row["agrees"] = bool(row["agrees"]
                                     and row["counts_differ"] <= 1e-4 * n
                                     and row["occlusion_differs"] <= 1e-4 * n)
            row["target_mrays_s"] = round(_rate(on_target, n), 2)
            row["reference_mrays_s"] = round(_rate(on_reference, n), 2)
            report["workloads"].append(row)
            print(f"{name:10s} {precision}: "
                  f"{'agrees' if row['agrees'] else 'DIFFERS'}; hit/miss differ "
                  f"{row['hit_miss_differ']} of {row['rays']}, ids {row['geometry_differs']}, "
                  f"t rel 99.9% {row['t_rel_p999']:.1e} max {row['t_rel_max']:.1e}"
                  + (f", counts {row['counts_differ']}, occlusion {row['occlusion_differs']}"
                     if "counts_differ" in row else "")
                  + f"; Mrays/s target {row['target_mrays_s']}, reference "
                  f"{row['reference_mrays_s']} (first call {first:.1f} s)", flush=True)
    report["all_agree"] = all(row["agrees"] for row in report["workloads"])
    return report


def _default_target() -> str | None:
    gpus = [dev for _, _, dev in all_devices() if dev.type & cl.device_type.GPU]
    return "gpu" if gpus else None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--device", default=None, help="target device (default: a GPU, if any)")
    ap.add_argument("--reference", default="cpu", help="reference device (default: cpu)")
    ap.add_argument("--rays", type=int, default=1 << 18, help="rays per workload")
    ap.add_argument("--quick", action="store_true", help="2^14 rays per workload")
    ap.add_argument("--json", default=None, help="write the report to this file")
    args = ap.parse_args(argv)
    n_rays = 1 << 14 if args.quick else args.rays
    if n_rays < 1:
        ap.error(f"--rays must be a positive integer, got {n_rays}")
    try:
        target = get_device(args.device if args.device is not None else _default_target())
        reference = get_device(args.reference)
    except (DeviceSelectionError, pyrt.NoOpenCLPlatformError) as exc:
        print(f"device_check: {exc}", file=sys.stderr)
        return 2
    print(f"target: {target.name}; reference: {reference.name}; {n_rays:,} rays a workload",
          flush=True)
    report = check(target, reference, n_rays)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(report, f, indent=1)
    print("all agree" if report["all_agree"] else "SOME DIFFER")
    return 0 if report["all_agree"] else 1


if __name__ == "__main__":
    sys.exit(main())
