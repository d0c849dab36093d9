"""Scene.contains: which points lie inside the scene's solids, with POV-Ray's `inside` rules.

Analytic objects are tested by their implicit form in object space (float64, the point mapped
by the inverse of the object's transform), as POV-Ray's `Inside` functions define it
(../shared/reference/povray-semantics.md): a sphere, box, torus, cylinder and cone hold their
solid (a cylinder or cone marked `open` still holds its capped solid, as in POV-Ray), a plane
and a disc the half-space opposite their normal, the infinite cylinder the points within its
radius of the axis, the infinite cone its nappe; a triangle holds nothing. A mesh holds the
points from which a ray along `MESH_DIRECTION` crosses its surface an odd number of times
(POV-Ray's `inside_vector`): exact for closed meshes, since a crossing at a shared edge or
vertex counts once (kernels/triangle.cl, triangle_edge_owned); with nsamples rays in as many
directions, a majority of them (for meshes with holes or cracks). Points on a surface may
fall either way.
"""

from __future__ import annotations

import numpy as np

from .math import _validate

# A fixed direction for the meshes' parity rays, away from the axes and their diagonals (a
# ray along an axis runs inside the faces of axis-aligned meshes)
MESH_DIRECTION = np.array([0.5377, 0.6123, 0.5797]) / np.linalg.norm([0.5377, 0.6123, 0.5797])


def _dot(a: np.ndarray, b) -> np.ndarray:
    return a @ np.asarray(b, float)


def _sphere(q, p):
    d = q - p["center"]
    return np.einsum("ij,ij->i", d, d) < p["radius"] ** 2


def _plane(q, p):
    return _dot(q, p["normal"]) < p["distance"]


def _box(q, p):
    return np.all((q > p["lo"]) & (q < p["hi"]), axis=1)


def _frustum(q, base, cap, r_base, r_cap):
    """Inside the solid between the discs at base and cap, radius linear along the axis."""
    axis = cap - base
    s = _dot(q - base, axis) / float(axis @ axis)  # 0 at the base, 1 at the cap
    across = q - base - s[:, None] * axis
    radius = r_base + s * (r_cap - r_base)
    return (s > 0) & (s < 1) & (np.einsum("ij,ij->i", across, across) < radius * radius)


def _cylinder(q, p):
    return _frustum(q, p["base"], p["cap"], p["radius"], p["radius"])


def _cone(q, p):
    return _frustum(q, p["base"], p["cap"], p["base_radius"], p["cap_radius"])


def _disc(q, p):
    return _dot(q - p["center"], p["normal"]) < 0


def _torus(q, p):
    ring = np.hypot(q[:, 0], q[:, 2]) - p["major_radius"]
    return ring * ring + q[:, 1] ** 2 < p["minor_radius"] ** 2


def _infinite_cylinder(q, p):
    v = q - p["point"]
    across = v - _dot(v, p["axis"])[:, None] * p["axis"]
    return np.einsum("ij,ij->i", across, across) < p["radius"] ** 2


def _infinite_cone(q, p):
    v = q - p["apex"]
    along = _dot(v, p["axis"])
    across = np.linalg.norm(v - along[:, None] * p["axis"], axis=1)
    return (along > 0) & (across < along * np.tan(np.radians(p["half_angle_deg"])))


INSIDE = {"sphere": _sphere, "plane": _plane, "box": _box, "cylinder": _cylinder,
          "cone": _cone, "disc": _disc, "torus": _torus,
          "infinite_cylinder": _infinite_cylinder, "infinite_cone": _infinite_cone,
          "triangle": lambda q, p: np.zeros(len(q), bool)}


def mesh_directions(n: int) -> np.ndarray:
    """The n parity directions (n, 3), unit: MESH_DIRECTION first, then points of a golden
    spiral on the sphere turned so that none lies along an axis."""
    i = np.arange(1, n) + 0.5
    z = 1 - 2 * i / n
    phi = i * np.pi * (3 - np.sqrt(5)) + 0.3
    rest = np.stack([np.sqrt(1 - z * z) * np.cos(phi), z, np.sqrt(1 - z * z) * np.sin(phi)], 1)
    return np.concatenate([MESH_DIRECTION[None], rest])


def _cells(points: np.ndarray, lo: np.ndarray, hi: np.ndarray, n: int = 32) -> np.ndarray:
    """Each point's cell of an n^3 grid over the box, raster order (uint16: a radix sort)."""
    q = ((points - lo) * ((n - 1e-6) / np.maximum(hi - lo, 1e-300))).astype(np.uint16)
    np.minimum(q, n - 1, out=q)
    return (q[:, 0] * n + q[:, 1]) * n + q[:, 2]


def _object_points(points: np.ndarray, transform: np.ndarray | None) -> np.ndarray:
    if transform is None:
        return points
    object_from_world = np.linalg.inv(transform)
    return points @ object_from_world[:3, :3].T + object_from_world[:3, 3]


def contains(scene, points, dtype, device, chunk_size, nsamples: int = 1) -> np.ndarray:
    """See Scene.contains."""
    if isinstance(nsamples, bool) or not isinstance(nsamples, (int, np.integer)):
        raise TypeError(f"nsamples must be an odd positive integer, not {nsamples!r}")
    if nsamples < 1 or nsamples % 2 == 0:
        raise ValueError(f"nsamples must be an odd positive integer (a majority vote), "
                         f"got {nsamples}")
    p = _validate.as_real_array("points", points, last=(3,))
    shape = p.shape[:-1]
    flat = p.reshape(-1, 3)
    inside = np.zeros(len(flat), bool)
    meshes = []
    for k, obj in enumerate(scene.objects):
        if obj.kind == "mesh":
            meshes.append(k)
        elif len(flat):
            inside |= INSIDE[obj.kind](_object_points(flat, obj.transform), obj.params)
    if meshes and len(flat):
        # only points in the box around the meshes' world bounding spheres (the scene's, once
        # per version) can be inside one; those sorted by the cell of a 32^3 grid over it, so
        # that the parallel rays of neighbours share a packet and its BVH paths (2^20 random
        # points at an 82k-face icosphere: their counts 0.24 -> 0.08 s, the sort 0.02 s)
        rows = scene._world_bounds().rows[meshes]  # [r + |c|, c, r]
        lo = (rows[:, 1:4] - rows[:, 4:5]).min(axis=0)
        hi = (rows[:, 1:4] + rows[:, 4:5]).max(axis=0)
        near = np.flatnonzero(np.all((flat >= lo) & (flat <= hi), axis=1))
        order = near[np.argsort(_cells(flat[near], lo, hi), kind="stable")]
        ordered = flat[order]
        kw = {"dtype": dtype, "device": device, "chunk_size": chunk_size}
        directions = mesh_directions(int(nsamples))
        if len(scene.objects) == 1:  # a lone mesh: its crossing counts are the votes
            odd = sum(scene.count_intersections(origins=ordered, directions=d, **kw) % 2
                      for d in directions)
            inside[order] |= odd > nsamples // 2
        else:
            # several meshes, or a mesh among other objects: from the crossings' geometry ids,
            # votes kept sparse, as the (point, mesh) keys with an odd count along a ray (memory
            # follows the crossings, not points x objects)
            n_obj = len(scene.objects)
            odd_keys = []
            for d in directions:
                listed = scene.list_intersections(origins=ordered, directions=d, **kw)
                geom = listed.geometry_ids.astype(np.int64)
                keep = np.isin(geom, meshes)
                keys, counts = np.unique(listed.ray_ids[keep] * n_obj + geom[keep],
                                         return_counts=True)
                odd_keys.append(keys[counts % 2 == 1])
            keys, votes = np.unique(np.concatenate(odd_keys), return_counts=True)
            inside[order[keys[votes > nsamples // 2] // n_obj]] = True
    return inside.reshape(shape)
