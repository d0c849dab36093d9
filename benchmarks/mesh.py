"""``python -m benchmarks.mesh [--quick]``: meshes through the BVH (issue 7), peers in one run.

``trimesh.creation.icosphere(subdivisions=6)`` (81,920 triangles) and ``(8)`` (1,310,720):
1024×1024 pinhole rays from (0, 0, −3) toward the origin, 60° field of view, passed to pyrt as
the image they are, (1024, 1024, 3) (so its packets are tiles of 4x4 or 4x2 pixels), and flat
for comparison; the peers get the same rays flat; pyrt and the peers timed in turns, medians of
7 rounds, and each peer's ratio also round by round (median, least and largest). Then 2^18
random rays (origins in [−2, 2]³, random directions) at each mesh, closest hit and occlusion
against the same peers. Build: ``pyrt.pack._mesh_bvh`` (float32: the gather of the
faces, the SAH BVH, its boxes widened, the faces reordered) alone and the whole first
query (packing and BVH). Closest hit: ``cast_rays(surface=False)`` (t and ids) and every output,
against Open3D's ``RaycastingScene.cast_rays`` (open3d-cpu; it needs Debian's libusb-1.0-0),
embreex (one thread, ``rtcIntersect1`` in a loop) and Mitsuba 3's ``llvm_ad_rgb``
``ray_intersect_preliminary`` (Embree inside; Debian's libllvm19), all in the ``bench`` extra
and skipped with a note where missing.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import pyrt
from pyrt import pack
from pyrt.timing import median_seconds

from .intersect import interleaved_rates, interleaved_times


def pinhole(n: int = 1024, fov_deg: float = 60.0):
    half = np.tan(np.radians(fov_deg) / 2)
    jj, ii = np.mgrid[0:n, 0:n]
    x = ((ii + 0.5) / n - 0.5) * 2 * half
    y = (0.5 - (jj + 0.5) / n) * 2 * half
    d = np.stack([x, y, np.ones_like(x)], -1).reshape(-1, 3)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return np.array([0.0, 0.0, -3.0], np.float32), d.astype(np.float32)


def open3d_workload(v, f, o, d, occlusion: bool = False):
    """(callable casting the rays, or with ``occlusion`` testing them, "") or (None, why
    not)."""
    try:
        import open3d as o3d
    except Exception as exc:  # noqa: BLE001 - a missing peer is a note, never a failure
        return None, f"open3d unavailable ({type(exc).__name__}: {exc})"
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.core.Tensor(v.astype(np.float32)),
                        o3d.core.Tensor(f.astype(np.uint32)))
    rays = o3d.core.Tensor(np.ascontiguousarray(
        np.concatenate([np.broadcast_to(o, d.shape), d], axis=1)))
    if occlusion:
        return (lambda: scene.test_occlusions(rays)), ""
    return (lambda: scene.cast_rays(rays)), ""


def embreex_workload(v, f, o, d):
    try:
        from embreex import rtcore_scene
        from embreex.mesh_construction import TriangleMesh
    except Exception as exc:  # noqa: BLE001
        return None, f"embreex unavailable ({type(exc).__name__})"
    scene = rtcore_scene.EmbreeScene()
    TriangleMesh(scene, v.astype(np.float32), f.astype(np.int32))
    origins = np.ascontiguousarray(np.broadcast_to(o, d.shape))
    return (lambda: scene.run(origins, d)), ""


LIBLLVM = "/usr/lib/x86_64-linux-gnu/libLLVM-19.so"


def mitsuba_workload(v, f, o, d):
    import os

    if "DRJIT_LIBLLVM_PATH" not in os.environ and os.path.exists(LIBLLVM):
        os.environ["DRJIT_LIBLLVM_PATH"] = LIBLLVM
    try:
        import drjit as dr
        import mitsuba as mi

        mi.set_variant("llvm_ad_rgb")
    except Exception as exc:  # noqa: BLE001
        return None, (f"mitsuba unavailable ({type(exc).__name__}: {exc}; it needs Debian's "
                      "libllvm19, which make bench installs as root)")
    mesh = mi.Mesh("m", vertex_count=len(v), face_count=len(f), has_vertex_normals=False)
    params = mi.traverse(mesh)
    params["vertex_positions"] = mi.Float(np.ascontiguousarray(v, np.float32).ravel())
    params["faces"] = mi.UInt(np.ascontiguousarray(f, np.uint32).ravel())
    params.update()
    scene = mi.load_dict({"type": "scene", "m": mesh})
    origins = np.broadcast_to(o, d.shape)
    ray = mi.Ray3f(o=mi.Point3f(*(np.ascontiguousarray(origins[:, k]) for k in range(3))),
                   d=mi.Vector3f(*(np.ascontiguousarray(d[:, k]) for k in range(3))))

    def run():
        si = scene.ray_intersect_preliminary(ray)
        dr.eval(si.t, si.prim_index)
        dr.sync_thread()  # evaluation is asynchronous: wait for it

    return run, ""


def round_ratios(times: dict, fast: str, slow: str) -> tuple[float, float, float]:
    """slow's time / fast's time within each round (the two ran seconds apart, so the
    machine's drift between rounds cancels): (least, median, largest) over the rounds."""
    r = np.asarray(times[slow]) / np.asarray(times[fast])
    return float(r.min()), float(np.median(r)), float(r.max())


PEERS = (("open3d RaycastingScene", open3d_workload), ("embreex", embreex_workload),
         ("mitsuba 3 ray_intersect_preliminary", mitsuba_workload))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="sub 6 only, 3 repeats")
    args = ap.parse_args(argv)
    try:
        import trimesh
    except ImportError:
        print("trimesh missing (the mesh extra): no mesh benchmark")
        return
    repeat = 3 if args.quick else 7
    o, d = pinhole()
    for sub in ((6,) if args.quick else (6, 8)):
        mesh = trimesh.creation.icosphere(subdivisions=sub)
        v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
        # the build a float32 query runs: vertices and faces in, the kernels' nodes and
        # reordered faces out (until session 22, bvh.build(v[f]), whose float64 gather alone
        # took 0.07-0.11 s of sub 8's time and which queries no longer do)
        t_build = median_seconds(lambda v=v, f=f: pack._mesh_bvh(v, f, np.float32), 3)
        scene = pyrt.Scene()
        scene.add_mesh(v, f)
        t0 = time.perf_counter()
        scene.cast_rays(origins=o, directions=d[:64], surface=False)
        t_first = time.perf_counter() - t0
        image = d.reshape(1024, 1024, 3)  # image-shaped: packets are tiles of pixels
        work = {
            "ids": lambda s=scene: s.cast_rays(origins=o, directions=image, surface=False),
            "full": lambda s=scene: s.cast_rays(origins=o, directions=image),
            "flat": lambda s=scene: s.cast_rays(origins=o, directions=d, surface=False)}
        notes = {}
        for label, make in PEERS:
            fn, note = make(v, f, o, d)
            if fn is None:
                notes[label] = note
            else:
                work[label] = fn
        # pyrt and the peers in turns, so that the machine's drift hits them alike
        times = interleaved_times(work, repeat)
        rates = interleaved_rates(work, len(d), repeat, times)
        ids, full = rates["ids"], rates["full"]
        st = scene.stats()
        print(f"icosphere sub {sub}: {len(f):,} triangles, {st['bvh_nodes']:,} BVH nodes "
              f"({st['bvh_bytes'] / 2**20:.1f} MiB); build {t_build:.3f} s (first query, "
              f"packing included, {t_first:.2f} s)")
        print(f"  pyrt closest hit, (1024, 1024, 3) rays: t and ids {ids:.1f} Mrays/s, every "
              f"output {full:.1f}; the same rays flat (N, 3): t and ids {rates['flat']:.1f}")
        for label, _ in PEERS:
            if label in notes:
                print(f"  {label}: skipped, {notes[label]}")
            else:
                rate = rates[label]
                lo, mid, hi = round_ratios(times, "ids", label)
                print(f"  {label}: {rate:.1f} Mrays/s (pyrt t and ids {ids / rate:.2f}x, every "
                      f"output {full / rate:.2f}x; t and ids in each round {mid:.2f}x, "
                      f"{lo:.2f}-{hi:.2f}x)")
        random_rays(scene, v, f, repeat)
    print("many objects: python -m benchmarks.objects")


RANDOM_RAYS = 1 << 18


def random_rays(scene, v, f, repeat: int) -> None:
    """Incoherent rays (a Monte Carlo or view-factor workload): RANDOM_RAYS origins uniform in
    [−2, 2]³ around the unit icosphere, directions uniform; closest hit and occlusion, pyrt
    against the peers on the same rays."""
    rng = np.random.default_rng(11)
    o = rng.uniform(-2, 2, (RANDOM_RAYS, 3)).astype(np.float32)
    d = rng.normal(size=(RANDOM_RAYS, 3)).astype(np.float32)
    work = {"ids": lambda: scene.cast_rays(origins=o, directions=d, surface=False),
            "full": lambda: scene.cast_rays(origins=o, directions=d),
            "occlusion": lambda: scene.test_occlusions(origins=o, directions=d)}
    for label, make in PEERS:
        fn, _ = make(v, f, o, d)
        if fn is not None:
            work[label] = fn
    occluded, _ = open3d_workload(v, f, o, d, occlusion=True)
    if occluded is not None:
        work["open3d test_occlusions"] = occluded
    rates = interleaved_rates(work, RANDOM_RAYS, repeat)
    print(f"  random rays ({RANDOM_RAYS:,}, origins in [-2, 2]^3): pyrt t and ids "
          f"{rates['ids']:.1f} Mrays/s, every output {rates['full']:.1f}, occlusion "
          f"{rates['occlusion']:.1f}; " + ", ".join(
              f"{k} {r:.1f} (pyrt {rates['occlusion' if 'occlusion' in k else 'ids'] / r:.2f}x)"
              for k, r in rates.items() if k not in ("ids", "full", "occlusion")))


if __name__ == "__main__":
    main()
