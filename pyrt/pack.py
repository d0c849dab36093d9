"""The one module that knows the scene kernels' buffer layouts (see kernels/scene.cl)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geometry import Geometry

TYPE_IDS = {"sphere": 0, "plane": 1, "box": 2, "cylinder": 3, "cone": 4, "disc": 5,
            "triangle": 6, "mesh": 6}
FLAG_TRANSFORM, FLAG_OPEN = 1, 2
OBJ_REALS, XFORM_REALS = 28, 12
# POV-Ray turns a cone with |rB − rC| < 1e-10 into a cylinder (Compute_Cone_Data)
CONE_AS_CYLINDER = 1e-10


@dataclass
class PackedScene:
    obj_i: np.ndarray   # (M, 4) int32: type, flags, first face, face count
    obj_r: np.ndarray   # (M, 28) real: object_from_world 3x4, then parameters
    verts: np.ndarray   # (V, 3) real (at least one row: OpenCL has no empty buffers)
    faces: np.ndarray   # (F, 3) int32 (likewise)


def _params(obj: Geometry) -> tuple[int, list[float], bool]:
    p = obj.params
    kind = obj.kind
    if kind == "sphere":
        return TYPE_IDS[kind], [*p["center"], p["radius"]], False
    if kind == "plane":
        return TYPE_IDS[kind], [*p["normal"], p["distance"]], False
    if kind == "box":
        return TYPE_IDS[kind], [*p["lo"], *p["hi"]], False
    if kind in ("cylinder", "cone"):
        axis = p["cap"] - p["base"]
        height = float(np.linalg.norm(axis))
        va = axis / height
        if kind == "cylinder":
            return TYPE_IDS[kind], [*p["base"], *va, height, p["radius"]], p["open"]
        rb, rc = p["base_radius"], p["cap_radius"]
        if abs(rb - rc) < CONE_AS_CYLINDER:
            return TYPE_IDS["cylinder"], [*p["base"], *va, height, rb], p["open"]
        return TYPE_IDS[kind], [*p["base"], *va, height, rb, rc], p["open"]
    if kind == "disc":
        return TYPE_IDS[kind], [*p["center"], *p["normal"], p["radius"], p["hole_radius"]], False
    raise AssertionError(kind)


def pack(objects: tuple[Geometry, ...], dtype) -> PackedScene:
    m = len(objects)
    obj_i = np.zeros((max(m, 1), 4), dtype=np.int32)
    obj_r = np.zeros((max(m, 1), OBJ_REALS), dtype=np.float64)
    verts, faces = [np.zeros((0, 3))], [np.zeros((0, 3), dtype=np.int64)]
    n_verts = n_faces = 0
    for k, obj in enumerate(objects):
        flags = 0
        if obj.transform is not None:
            flags |= FLAG_TRANSFORM
            obj_r[k, :XFORM_REALS] = np.linalg.inv(obj.transform)[:3, :].reshape(12)
        if obj.kind in ("triangle", "mesh"):
            v, f = obj.params["vertices"], obj.params["faces"]
            obj_i[k] = [TYPE_IDS[obj.kind], flags, n_faces, len(f)]
            verts.append(v)
            faces.append(f.astype(np.int64) + n_verts)
            n_verts += len(v)
            n_faces += len(f)
            continue
        type_id, prm, is_open = _params(obj)
        if is_open:
            flags |= FLAG_OPEN
        obj_i[k, :2] = [type_id, flags]
        obj_r[k, XFORM_REALS:XFORM_REALS + len(prm)] = prm
    v = np.concatenate(verts) if n_verts else np.zeros((1, 3))
    f = np.concatenate(faces) if n_faces else np.zeros((1, 3), dtype=np.int64)
    return PackedScene(obj_i, np.ascontiguousarray(obj_r, dtype=dtype),
                       np.ascontiguousarray(v, dtype=dtype), np.ascontiguousarray(f, np.int32))
