"""Float32 queries of scenes far from the world origin, against float64 ones.

`python -m benchmarks.far_origin`: a 10 m icosphere mesh (5,120 faces) and a scene of every
bounded analytic primitive, both placed at 0 and at 1e3 to 1e6 m from the origin, shot from
about 50 m away (origins and directions given as float64, as a user with geodetic or UTM
coordinates has them). Prints, per placement, the largest |t32 − t64| in metres and the hits
whose object or face differs between the two precisions (the README's Accuracy table)."""

from __future__ import annotations

import numpy as np

import pyrt
import pyrt.math as pm

OFFSETS = (0.0, 1e3, 1e5, 1e6)
DIRECTION = np.array([0.6, -0.48, 0.64])  # the scene's placement: offset times this unit vector


def mesh_scene(offset: np.ndarray) -> pyrt.Scene:
    import trimesh  # the mesh extra, as for benchmarks.mesh

    m = trimesh.creation.icosphere(subdivisions=4, radius=10.0)
    scene = pyrt.Scene()
    scene.add_mesh(np.asarray(m.vertices) + offset, np.asarray(m.faces))
    return scene


def analytic_scene(offset: np.ndarray) -> pyrt.Scene:
    """Every bounded primitive within about 12 m of `offset`, some rotated."""
    s = pyrt.Scene()
    def at(p):
        return np.asarray(p, float) + offset
    s.add_sphere(at([0, 0, 0]), 3.0)
    s.add_box(at([5, -2, -2]), at([8, 2, 1]))
    s.add_cylinder(at([-6, -3, 0]), at([-6, 3, 1]), 1.5)
    s.add_cone(at([0, 5, 0]), 2.0, at([0, 9, 1]), 0.5)
    s.add_cone(at([0, -9, 0]), 2.0, at([1, -5, 0]), 0.0)
    s.add_disc(at([0, 0, 7]), [0.2, 1, 0.3], 2.5, hole_radius=0.5)
    s.add_triangle(at([-8, 6, -3]), at([-4, 7, -3]), at([-6, 9, -2]))
    s.add_torus(2.0, 0.6, transform=pm.povray_translate(at([6, 6, 0])) @
                pm.povray_rotate([30, 0, 20]))
    s.add_box([-1, -1, -1], [1, 1, 1], transform=pm.povray_translate(at([-6, -7, 2])) @
              pm.povray_rotate([10, 40, 0]))
    return s


def rays(offset: np.ndarray, n: int, seed: int = 3):
    """Origins about 50 m from `offset` in random directions, aimed at random points within
    10 m of it; float64."""
    rng = np.random.default_rng(seed)
    u = rng.normal(size=(n, 3))
    o = u / np.linalg.norm(u, axis=1)[:, None] * 50.0
    target = rng.uniform(-10, 10, (n, 3))
    return o + offset, target - o


def compare(scene: pyrt.Scene, o: np.ndarray, d: np.ndarray) -> tuple[float, int, int]:
    """(largest |t32 − t64|·|d| over rays both hit, hit/miss differences, id differences)."""
    h32 = scene.cast_rays(origins=o, directions=d, dtype=np.float32)
    h64 = scene.cast_rays(origins=o, directions=d, dtype=np.float64)
    both = h32.hit & h64.hit
    dist = np.abs(h32.t_hit[both].astype(float) - h64.t_hit[both]) * np.linalg.norm(d[both],
                                                                                    axis=1)
    ids = (h32.geometry_ids != h64.geometry_ids) | (h32.primitive_ids != h64.primitive_ids)
    return (float(dist.max()) if both.any() else 0.0, int((h32.hit != h64.hit).sum()),
            int((ids & both).sum()))


def main(n: int = 20000) -> None:
    print(f"float32 against float64 queries, {n:,} rays from ~50 m (float64 inputs)")
    for label, build in (("icosphere mesh, 10 m, 5,120 faces", mesh_scene),
                         ("analytic primitives, ~25 m across", analytic_scene)):
        print(f"  {label}:")
        for off in OFFSETS:
            offset = off * DIRECTION
            scene = build(offset)
            o, d = rays(offset, n)
            hits = int(scene.cast_rays(origins=o, directions=d, dtype=np.float64).hit.sum())
            dist, wrong, ids = compare(scene, o, d)
            print(f"    at {off:8.0e} m: max |dt| {dist:.2e} m, hit/miss differ {wrong}, "
                  f"object or face differs {ids} of {hits} hits")


if __name__ == "__main__":
    main()
