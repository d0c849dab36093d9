"""``pyrt demo``: the main job as it stands, run on the default OpenCL device.

A batch job: 10⁷ rays from one sensor position (a lidar-like fan of directions) against a
scene holding every primitive, in float32 and float64, with the throughput (end to end,
``Scene.cast_rays`` from numpy arrays to numpy results), a hit summary per primitive, and the
agreement with the float64 reference (pyrt.reference) on a sample of the same rays.
"""

from __future__ import annotations

import numpy as np

from . import math as pm
from . import reference as ref
from .device import get_device
from .scene import Scene
from .timing import median_seconds

SENSOR = np.array([0.0, 1.5, -8.0])


def demo_scene() -> Scene:
    """Every primitive, POV-Ray's left-handed y-up world: a floor, and objects in a row."""
    s = Scene()
    s.add_plane([0, 1, 0], -1.0, name="floor")
    s.add_sphere([-4.5, 0, 0], 1.0, name="sphere")
    s.add_box([-3, -1, -1], [-1.2, 1, 1], name="box",
              transform=pm.povray_transform([{"rotate": [0, 25, 0]}]))
    s.add_cylinder([0, -1, 0], [0, 1, 0], 0.8, name="cylinder")
    s.add_cone([2, -1, 0], 1.0, [2, 1.2, 0], 0.0, name="cone")
    s.add_disc([4.3, 0.2, 0], [0, 0.3, -1], 1.0, 0.3, name="disc")
    s.add_triangle([-1, 2, 2], [1, 2, 2], [0, 3.5, 2], name="triangle")
    s.add_torus(0.9, 0.25, name="torus",
                transform=pm.povray_transform([{"rotate": [70, 0, 0]},
                                               {"translate": [-3, 2.4, 1]}]))
    v = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    f = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5],
                  [0, 3, 5]])
    s.add_mesh(v, f, name="octahedron",
               transform=pm.povray_transform([{"scale": 0.8}, {"translate": [3, 2.6, 1.5]}]))
    return s


def sensor_directions(n: int, rng: np.random.Generator) -> np.ndarray:
    """A fan of n directions from the sensor toward the scene (±35° across, ±20° up/down)."""
    yaw = rng.uniform(-0.61, 0.61, n)
    pitch = rng.uniform(-0.35, 0.35, n)
    return np.stack([np.sin(yaw) * np.cos(pitch), np.sin(pitch), np.cos(yaw) * np.cos(pitch)],
                    axis=1)


def run(n_rays: int = 10_000_000, repeats: int = 3, device=None, out=print) -> dict:
    cd = get_device(device)
    scene = demo_scene()
    rng = np.random.default_rng(2)
    d64 = sensor_directions(n_rays, rng)
    names = [obj.name for obj in scene.objects]
    out(f"device: {cd.name}")
    out(f"job: closest hit of {n_rays:,} rays from one sensor against {len(scene)} objects "
        f"({', '.join(names)})")
    sample = slice(0, min(n_rays, 20_000))
    o_s, d_s = np.broadcast_to(SENSOR, (len(d64[sample]), 3)), d64[sample]
    t_ref, g_ref, _, _ = ref.closest(ref.crossings(scene.objects, o_s, d_s), len(d_s))
    results = {}
    dtypes = [np.float32] + ([np.float64] if cd.has_fp64 else [])
    for dt in dtypes:
        d = d64.astype(dt)
        o = SENSOR.astype(dt)
        hits = scene.cast_rays(origins=o, directions=d, dtype=dt, device=cd)
        seconds = median_seconds(
            lambda d=d, o=o, dt=dt: scene.cast_rays(origins=o, directions=d, dtype=dt, device=cd),
            repeats)
        g = hits.geometry_ids
        agree = float(np.mean(g[sample] == g_ref))
        ok = (g_ref >= 0) & (g[sample] == g_ref)
        t_err = float(np.max(np.abs(hits.t_hit[sample][ok] - t_ref[ok]) / t_ref[ok]))
        name = np.dtype(dt).name
        out(f"\n{name}: {n_rays / seconds / 1e6:.1f} Mrays/s end to end "
            f"({seconds * 1e3:.0f} ms, median of {repeats}); reference sample of {len(d_s):,} "
            f"rays: {agree:.2%} same object, max rel. t error {t_err:.1e}")
        out(f"  {'object':12} {'rays hit':>10} {'share':>7} {'mean distance':>14}")
        summary = {}
        for k, label in enumerate(names):
            mask = g == k
            count = int(mask.sum())
            mean_t = float(hits.t_hit[mask].mean()) if count else float("nan")
            summary[label] = {"rays": count, "mean_distance": mean_t}
            out(f"  {label:12} {count:10,d} {count / n_rays:7.2%} {mean_t:14.3f}")
        misses = int((g < 0).sum())
        out(f"  {'(none)':12} {misses:10,d} {misses / n_rays:7.2%}")
        results[name] = {"mrays_per_s": n_rays / seconds / 1e6, "objects": summary,
                         "misses": misses, "reference_agreement": agree,
                         "max_rel_t_error": t_err}
    return results
