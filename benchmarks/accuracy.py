"""``python -m benchmarks.accuracy [--rays N]``: per primitive and precision, hit/miss
disagreements with pyrt.reference and the relative error of t (median, 99.9th percentile,
max) and of the normal angle, on random rays from 2 to 100 object sizes away, leaving out the
rays within a relative 1e-5 (float32) or 1e-12 (float64) of grazing."""

from __future__ import annotations

import argparse

import numpy as np

import pyrt
from pyrt import reference as ref

SCENES = {
    "sphere": lambda s: s.add_sphere([0.1, -0.2, 0.3], 1.0),
    "plane": lambda s: s.add_plane([0.3, 1.0, -0.2], 0.25),
    "box": lambda s: s.add_box([-1, -0.5, -0.8], [0.9, 0.6, 1.0]),
    "cylinder": lambda s: s.add_cylinder([0, -1, 0], [0.3, 1, 0.2], 0.6),
    "cone": lambda s: s.add_cone([0, -1, 0], 1.0, [0.2, 1, -0.1], 0.3),
    "disc": lambda s: s.add_disc([0, 0.1, 0], [0.2, 1, 0.3], 1.0, 0.3),
    "triangle": lambda s: s.add_triangle([-1, -0.8, 0.1], [1, -0.5, -0.2], [0.1, 1, 0.3]),
    "torus": lambda s: s.add_torus(1.0, 0.3),
}


def rays(rng, n):
    dist = rng.uniform(2, 100, n)
    u = rng.normal(size=(n, 3))
    o = u / np.linalg.norm(u, axis=1)[:, None] * dist[:, None]
    return o, rng.normal(scale=0.8, size=(n, 3)) - o


def error_stats(scene, o, d, dtype, rel: float, same_count: bool = False) -> dict:
    """Hit/miss disagreements with pyrt.reference on the rays not within `rel` of grazing, and
    the relative error of t (median, 99.9th percentile, max) and of the normal's angle."""
    ok, (t, g, _, n) = ref.stable_rays(scene.objects, o, d, rel, same_count=same_count)
    h = scene.cast_rays(origins=o, directions=d, dtype=dtype)
    both = ok & (g >= 0) & h.hit
    err = np.abs(h.t_hit[both] - t[both]) / t[both]
    ng = h.primitive_normals[both].astype(float)
    ang = np.arctan2(np.linalg.norm(np.cross(ng, n[both]), axis=1),
                     np.einsum("ij,ij->i", ng, n[both]))
    # no hit in common (rays that all miss): NaN statistics, not an error
    q = np.quantile(err, [0.5, 0.999, 1.0]) if err.size else np.full(3, np.nan)
    return {"kept": float(ok.mean()), "wrong": int(np.sum(h.geometry_ids[ok] != g[ok])),
            "t_median": q[0], "t_999": q[1], "t_max": q[2],
            "normal_999": float(np.quantile(ang, 0.999)) if ang.size else np.nan,
            "hits": int(both.sum())}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rays", type=int, default=100_000)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(7)
    print(f"{'primitive':10} {'dtype':8} {'kept':>7} {'wrong':>5} {'t med':>9} {'t 99.9%':>9} "
          f"{'t max':>9} {'n 99.9% rad':>11}")
    for kind, add in SCENES.items():
        scene = pyrt.Scene()
        add(scene)
        for dt, rel in ((np.float32, 1e-5), (np.float64, 1e-12)):
            o, d = (a.astype(dt) for a in rays(rng, args.rays))
            # the torus can be grazed beyond its first crossing: tangency anywhere counts
            s = error_stats(scene, o, d, dt, rel, same_count=kind == "torus")
            print(f"{kind:10} {np.dtype(dt).name:8} {s['kept']:7.2%} {s['wrong']:5d} "
                  f"{s['t_median']:9.1e} {s['t_999']:9.1e} {s['t_max']:9.1e} "
                  f"{s['normal_999']:11.1e}")


if __name__ == "__main__":
    main()
