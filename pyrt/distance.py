"""Scene.compute_closest_points, compute_distance and compute_signed_distance: the nearest point
of a scene's meshes to each query point (Open3D's RaycastingScene names and keys).

The search is ``kernels/distance.cl`` (one point a work-item, each mesh's BVH walked with a
lower bound that holds under any affine transform); the face normals are computed here in
float64 from the meshes as added. Meshes only, as Open3D's: a scene with an analytic object is
refused with its id (an exact distance to a transformed sphere is an ellipsoid's, with no
closed form). The sign of compute_signed_distance is Scene.contains' (negative inside).
"""

from __future__ import annotations

import numpy as np

from . import buffers
from .device import DeviceLike, get_device
from .math import _validate
from .pack import BOUND, FLAG_TRANSFORM, TYPE_IDS
from .precision import resolve_dtype
from .programs import get_program

_MESH_KINDS = ("mesh", "triangle")
# points a launch: the outputs of a chunk are 36 bytes a point (float32)
_CHUNK = 1 << 20


def _check_meshes_only(scene) -> None:
    for k, obj in enumerate(scene.objects):
        if obj.kind not in _MESH_KINDS:
            raise ValueError(
                f"compute_closest_points and compute_distance measure meshes only (as Open3D's "
                f"RaycastingScene): geometry {k} is a {obj.kind}; put it in a scene of its own "
                "as a mesh (e.g. trimesh.creation) or leave it out")


def _frames(packed, scene) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per mesh: (object id, BVH root) int32 pairs, 28 wide values (object_from_world 3x4,
    its inverse, the world bounding sphere) and the inverse's smallest singular value with
    whether the inverse is a similarity (1) or not (0)."""
    obj_i, obj_r = packed.obj_i, packed.obj_r.astype(np.float64)
    ks = [k for k in range(len(scene)) if obj_i[k, 0] == TYPE_IDS["mesh"]]
    meshes = np.array([[k, obj_i[k, 3]] for k in ks], np.int32).reshape(-1, 2)
    frames = np.zeros((max(len(ks), 1), 28))
    sigma = np.ones((max(len(ks), 1), 2))
    for row, k in enumerate(ks):
        ofw = np.eye(4)
        if obj_i[k, 1] & FLAG_TRANSFORM:
            ofw[:3] = obj_r[k, :12].reshape(3, 4)
        wfo = np.linalg.inv(ofw)
        frames[row, :12] = ofw[:3].reshape(12)
        frames[row, 12:24] = wfo[:3].reshape(12)
        frames[row, 24:28] = obj_r[k, BOUND:BOUND + 4]  # centre, radius (< 0: none)
        sv = np.linalg.svd(wfo[:3, :3], compute_uv=False)
        # a similarity (to rounding) is searched in the mesh's frame, the distance scaled
        sigma[row] = sv.min(), float(sv.max() - sv.min() <= 1e-12 * sv.max())
    return meshes, frames, sigma


def _face_normals(scene, geom: np.ndarray, prim: np.ndarray) -> np.ndarray:
    """Unit world normals (b − a) × (c − a) of the faces found, from the meshes as added."""
    normals = np.zeros((len(geom), 3))
    for k in np.unique(geom[geom >= 0]):
        obj = scene.objects[int(k)]
        rows = np.flatnonzero(geom == k)
        v = np.asarray(obj.params["vertices"], np.float64)
        tri = v[np.asarray(obj.params["faces"])[prim[rows]]]
        if obj.transform is not None:
            m = np.asarray(obj.transform, np.float64)
            tri = tri @ m[:3, :3].T + m[:3, 3]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        length = np.linalg.norm(n, axis=1, keepdims=True)
        normals[rows] = np.divide(n, length, out=np.zeros_like(n), where=length > 0)
    return normals


def closest_points(scene, points, dtype, device: DeviceLike, chunk_size) -> dict:
    """See Scene.compute_closest_points."""
    from .queries import _chunk_size

    dt, precision = resolve_dtype(dtype)
    q = _validate.as_real_array("points", points, last=(3,))
    _check_meshes_only(scene)
    shape = q.shape[:-1]
    n = int(np.prod(shape))
    out = {"points": np.full((n, 3), np.nan), "distance": np.full(n, np.inf),
           "geometry_ids": np.full(n, -1, np.int32), "primitive_ids": np.full(n, -1, np.int32),
           "primitive_uvs": np.zeros((n, 2), dt), "primitive_normals": np.zeros((n, 3), dt)}
    if n and len(scene):
        cd = get_device(device)
        if dt == np.float64:
            cd.require_fp64()
        rec_dt = np.dtype(np.float64 if dt == np.float64 or cd.has_fp64 else np.float32)
        packed = scene._pack(dt, rec_dt)
        meshes, frames, sigma = _frames(packed, scene)
        local = q.reshape(-1, 3) if packed.shift is None else q.reshape(-1, 3) - packed.shift
        program = get_program(cd, "distance", precision,
                              ("-D", f"PYRT_HAS_FP64={int(cd.has_fp64)}", "-D", "PYRT_LANES=1"))
        args = [buffers.input_buffer(cd, a) for a in
                (np.ascontiguousarray(meshes), np.ascontiguousarray(frames, rec_dt),
                 np.ascontiguousarray(sigma, dt))]
        scene_bufs = [buffers.input_buffer(cd, a) for a in
                      (packed.tri_r, packed.bvh, packed.tri_face)]
        step = _chunk_size(cd, chunk_size if chunk_size is not None else _CHUNK)
        for s in range(0, n, step):
            e = min(n, s + step)
            pts = np.ascontiguousarray(local[s:e], dt)
            found = [np.empty((e - s, 3), dt), np.empty(e - s, dt), np.empty(e - s, np.int32),
                     np.empty(e - s, np.int32), np.empty((e - s, 2), dt)]
            outs = [buffers.output_buffer(cd, a) for a in found]
            buffers.launch(cd, program.kernel("mesh_closest_points"), e - s, 64,
                           [buffers.input_buffer(cd, pts), np.int32(e - s), args[0], args[1],
                            args[2], np.int32(len(meshes)), *scene_bufs, *outs],
                           list(zip(outs, found)))
            p, _, geom, prim, uv = found
            hit = geom >= 0
            world = p.astype(np.float64)
            if packed.shift is not None:
                world += packed.shift
            out["points"][s:e][hit] = world[hit]
            # measured again in float64 from the points as given (the kernel's d2 only ranks)
            gap = world - q.reshape(-1, 3)[s:e]
            out["distance"][s:e] = np.where(hit, np.sqrt(np.sum(gap * gap, axis=1)), np.inf)
            out["geometry_ids"][s:e], out["primitive_ids"][s:e] = geom, prim
            out["primitive_uvs"][s:e] = uv
        out["primitive_normals"][:] = _face_normals(scene, out["geometry_ids"],
                                                    out["primitive_ids"])
    out["points"] = out["points"].astype(dt)
    out["distance"] = out["distance"].astype(dt)
    return {k: v.reshape(shape + v.shape[1:]) for k, v in out.items()}
