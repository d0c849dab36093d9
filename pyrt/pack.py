"""The one module that knows the scene kernels' buffer layouts (see kernels/scene.cl).

Object k of the scene is record k: its object-from-world transform (identity when there is
none), a reference point and the shape's parameters relative to it. Meshes (and triangles)
also get a BVH each (pyrt/bvh.py), their faces stored in its order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import bvh as bvh_build
from .geometry import Geometry

TYPE_IDS = {"sphere": 0, "plane": 1, "box": 2, "cylinder": 3, "cone": 4, "disc": 5, "mesh": 6,
            "torus": 7, "infinite_cylinder": 8, "infinite_cone": 9}
FLAG_TRANSFORM, FLAG_OPEN = 1, 2
# A scene's only object, a mesh of this many faces or more, keeps its bounding sphere, and the
# kernels store the misses of packets that miss it (or the mesh's box) before the walk's
# set-up. Measured: camera rays at icosphere(6) 13.9-16.5 -> 11.8-12.4 ms; with the test for
# a lone triangle too, its float64 rays ran 20-25 % slower.
LONE_MESH_EXIT_FACES = 64
OBJ_REALS, PRM, BOUND = 28, 15, 24
# a top-level BVH over the objects from this many bounded ones on (below, the kernels loop
# over the objects, each culled by its bounding sphere: measured faster here for random rays
# up to a few hundred objects, benchmarks/objects.py)
TOP_LEVEL_MIN = 256
# POV-Ray turns a cone with |rB − rC| < 1e-10 into a cylinder (Compute_Cone_Data)
CONE_AS_CYLINDER = 1e-10
_IDENTITY = np.eye(4)[:3].reshape(12)


@dataclass
class PackedScene:
    obj_i: np.ndarray   # (M, 4) int32: type, flags, first triangle, triangle count
    obj_r: np.ndarray   # (M, 28) wide: object_from_world 3x4, reference point, parameters
    tri_r: np.ndarray   # (F, 9) real: a, b, c (at least one row: OpenCL has no empty buffers),
                        # each mesh's faces in its BVH's order
    bvh: np.ndarray       # (N, 8) real: every mesh's (and the top level's) BVH nodes, see
                          # node_records
    tri_face: np.ndarray  # (F,) int32: each face's index within its mesh
    top: np.ndarray       # int32: top-level root (−1: none), unbounded count and ids, leaf ids
    # the world point every position above is relative to (world_shift; None: the origin):
    # the queries subtract it from the rays' origins, in float64, before rounding them
    shift: np.ndarray | None = None
    # the kernels' scene arguments per OpenCL context (queries.scene_arguments): made once, not
    # per query (six buffers a call cost 25 µs of a 1,024-ray query's 0.5 ms; on a GPU each
    # query copied the whole scene again)
    device_args: dict = field(default_factory=dict, repr=False, compare=False)
    # facts the queries derive from the arrays (queries._remembered), once per packed scene
    facts: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def nbytes(self) -> int:
        return sum(a.nbytes for a in (self.obj_i, self.obj_r, self.tri_r, self.bvh,
                                      self.tri_face, self.top))


def _record(obj: Geometry) -> tuple[int, np.ndarray, list[float], bool]:
    """(type id, reference point, parameters relative to it, open)."""
    p = obj.params
    kind = obj.kind
    if kind == "sphere":
        return TYPE_IDS[kind], p["center"], [p["radius"]], False
    if kind == "plane":
        return TYPE_IDS[kind], np.zeros(3), [*p["normal"], p["distance"]], False
    if kind == "box":
        lo, hi = p["lo"], p["hi"]
        return TYPE_IDS[kind], (lo + hi) / 2, [*((hi - lo) / 2)], False
    if kind in ("cylinder", "cone"):
        axis = p["cap"] - p["base"]
        height = float(np.linalg.norm(axis))
        va = axis / height
        centre = (p["base"] + p["cap"]) / 2
        if kind == "cylinder":
            return TYPE_IDS[kind], centre, [*va, height / 2, p["radius"]], p["open"]
        rb, rc = p["base_radius"], p["cap_radius"]
        if abs(rb - rc) < CONE_AS_CYLINDER:
            return TYPE_IDS["cylinder"], centre, [*va, height / 2, rb], p["open"]
        return TYPE_IDS[kind], centre, [*va, height / 2, rb, rc], p["open"]
    if kind == "torus":
        big, small = p["major_radius"], p["minor_radius"]
        scale = 2.0 ** np.floor(np.log2(big + small))  # exact scaling (kernels/torus.cl)
        return TYPE_IDS[kind], np.zeros(3), [big, small, scale, 1.0 / scale], False
    if kind == "disc":
        return (TYPE_IDS[kind], p["center"], [*p["normal"], p["radius"], p["hole_radius"]],
                False)
    if kind == "infinite_cylinder":  # not recentred (kernels/infinite.cl): reference 0
        return TYPE_IDS[kind], np.zeros(3), [*p["axis"], p["radius"], *p["point"]], False
    if kind == "infinite_cone":
        # cos²θ·|a|² (|a| = 1 to a unit of double) in long double, split in two doubles: the
        # float64 kernel's polish needs it to about twice double's digits (kernels/infinite.cl)
        axis = np.asarray(p["axis"], np.longdouble)
        k = np.cos(np.radians(np.longdouble(p["half_angle_deg"]))) ** 2 * np.dot(axis, axis)
        k_hi = float(k)
        return (TYPE_IDS[kind], np.zeros(3), [*p["axis"], k_hi, *p["apex"], float(k - k_hi)],
                False)
    raise AssertionError(kind)


def node_records(box: np.ndarray, node: np.ndarray, dtype) -> np.ndarray:
    """The kernels' BVH nodes (kernels/triangle.cl) from boxes (N, 6) and children (N, 2) int:
    per node 8 ``dtype`` reals, the box (lo xyz, hi xyz) and the two child ints in the bits of
    the last two (an int64 per double), so that a node's box and children share a cache line."""
    dtype = np.dtype(dtype)
    rec = np.zeros((len(box), 8), dtype)
    rec[:, :6] = box
    rec.view(np.int32 if dtype == np.float32 else np.int64)[:, 6:] = node
    return rec


def _object_bound(obj: Geometry, memo: dict | None = None) -> tuple[np.ndarray, float] | None:
    """A sphere (centre, radius) holding the shape in object space; None for planes. ``memo``
    keeps a mesh's (an instance shares its mesh's arrays: one pass over the vertices)."""
    p = obj.params
    kind = obj.kind
    if kind in ("triangle", "mesh") and memo is not None:
        key = (id(p["vertices"]), id(p["faces"]))
        if key not in memo:
            memo[key] = (p["vertices"], p["faces"], _object_bound(obj))
        return memo[key][2]
    if kind == "sphere":
        return p["center"], p["radius"]
    if kind == "box":
        return (p["lo"] + p["hi"]) / 2, float(np.linalg.norm(p["hi"] - p["lo"]) / 2)
    if kind in ("cylinder", "cone"):
        half = float(np.linalg.norm(p["cap"] - p["base"])) / 2
        r = p["radius"] if kind == "cylinder" else max(p["base_radius"], p["cap_radius"])
        return (p["base"] + p["cap"]) / 2, float(np.hypot(half, r))
    if kind == "disc":
        return p["center"], p["radius"]
    if kind == "torus":
        return np.zeros(3), p["major_radius"] + p["minor_radius"]
    if kind in ("triangle", "mesh"):
        if len(p["faces"]) == 0:
            return np.zeros(3), 0.0
        used = np.zeros(len(p["vertices"]), bool)
        used[p["faces"].reshape(-1)] = True  # a mask, not np.unique: no sort of 3F indices
        v = np.ascontiguousarray(p["vertices"][used].T)  # axis-major: row reductions
        c = (v.min(axis=1) + v.max(axis=1)) / 2
        v -= c[:, None]
        # in units of the largest offset, so that squares of meshes 1e200 across stay finite
        unit = float(np.abs(v).max()) or 1.0
        v *= 1 / unit
        v *= v
        return c, unit * float(np.sqrt((v[0] + v[1] + v[2]).max()))
    return None


def _world_bound(obj: Geometry, memo: dict | None = None) -> list[float]:
    """The world-space bounding sphere the kernels cull with (scene.cl, pyrt_may_hit_bound),
    as [radius + |centre|, centre, radius]: the object sphere's centre transformed, its radius
    times the transform's largest stretch (spectral norm), a little widened; radius −1 (never
    culled) for planes."""
    b = _object_bound(obj, memo)
    if b is None:
        return [0.0, 0.0, 0.0, 0.0, -1.0]
    c, r = np.asarray(b[0], float), float(b[1])
    if obj.transform is not None:
        a = obj.transform[:3, :3]
        c = a @ c + obj.transform[:3, 3]
        r = r * float(np.linalg.norm(a, 2))
    r = _widened(r)
    x, y, z = (float(v) for v in c)
    return [r + _length(x, y, z, math.sqrt), x, y, z, r]


def _widened(radius):
    """A bounding radius (float or array) made a little larger against rounding."""
    return radius * (1 + 1e-9) + 1e-300


def _length(x, y, z, sqrt):
    """|(x, y, z)| for floats (math.sqrt) or arrays (np.sqrt), the same operations in the
    same order either way (np.linalg.norm of a 3-vector cost half of _world_bound in 10^5-object
    scenes)."""
    return sqrt(x * x + y * y + z * z)


def _world_plane(prm: list[float], object_from_world: np.ndarray) -> list[float]:
    """The plane n·p = d of object space as the world-space plane n'·p = d' that it is:
    n' = Aᵀn, d' = d − n·t for object_from_world = [A | t]. The kernel intersects that one
    with the world ray, so no rounding of a transformed origin enters t (scene.cl)."""
    n, d = np.asarray(prm[:3]), prm[3]
    a, t = object_from_world[:, :3], object_from_world[:, 3]
    return [*(a.T @ n), d - float(n @ t)]


def _mesh_bvh(vertices: np.ndarray, faces: np.ndarray, dtype
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(faces reordered (F, 9) real, their original indices, node boxes (N, 6) real, nodes)
    for one mesh, vertices (V, 3) float64 and faces (F, 3). Boxes are taken over the vertices as
    rounded to the kernel's precision, then widened outward by a few ulps of their magnitude,
    so that a box never excludes a point its triangles reach."""
    if len(faces) == 0:  # one empty leaf whose box no ray meets
        empty = np.array([[np.inf] * 3 + [-np.inf] * 3], dtype)
        return np.zeros((0, 9)), np.zeros(0, np.int32), empty, np.zeros((1, 2), np.int32)
    # rounded before the gather, by np.take (the same reals; 1.3M faces' float64 corners by
    # fancy indexing cost 0.1 s, np.take on float32 0.02 s)
    rounded = np.take(vertices.astype(dtype), faces, axis=0)
    tree = bvh_build.build(rounded)
    if tree.depth > bvh_build.MAX_DEPTH:
        raise ValueError(f"the mesh's BVH is {tree.depth} levels deep (the kernels' stack holds "
                         f"{bvh_build.MAX_DEPTH}): the mesh is too degenerate")
    box = _widen(tree.box[:, :3], tree.box[:, 3:], dtype)
    ordered = np.take(rounded.reshape(-1, 9), tree.order, axis=0)
    return ordered, tree.order.astype(np.int32), box, tree.node


def _widen(lo: np.ndarray, hi: np.ndarray, dtype) -> np.ndarray:
    """Boxes (N, 6) in ``dtype`` that hold the float64 boxes lo, hi, widened by a few ulps."""
    dtype = np.dtype(dtype).type
    eps = float(np.finfo(dtype).eps)
    pad = 8 * eps * (np.abs(lo) + np.abs(hi) + (hi - lo))
    lo64, hi64 = lo - pad, hi + pad
    lo_r, hi_r = lo64.astype(dtype), hi64.astype(dtype)
    lo_r = np.where(lo_r > lo64, np.nextafter(lo_r, dtype(-np.inf)), lo_r)
    hi_r = np.where(hi_r < hi64, np.nextafter(hi_r, dtype(np.inf)), hi_r)
    return np.concatenate([lo_r, hi_r], axis=1)


def _placed(node: np.ndarray, first_node: int, first_item: int) -> np.ndarray:
    """A BVH's nodes (N, 2) with global indices, the BVH placed at node first_node of the
    shared node buffer and its items from first_item on: inner nodes' children move by
    first_node, leaves' first items by first_item."""
    node = node.astype(np.int64)
    inner = node[:, 1] > 0
    node[inner] += first_node
    node[~inner, 0] += first_item
    return node.astype(np.int32)


def _top_level(obj_r: np.ndarray, n_node: int, dtype):
    """The ``top`` array and, for scenes of TOP_LEVEL_MIN bounded objects or more, the nodes
    of a BVH over the objects' world bounding spheres (appended after the meshes' nodes)."""
    rho = obj_r[:, BOUND + 3]
    bounded = np.flatnonzero(rho >= 0)
    free = np.flatnonzero(rho < 0)
    if len(bounded) < TOP_LEVEL_MIN:
        return np.array([-1, 0]), None, None
    c = obj_r[bounded, BOUND:BOUND + 3].astype(np.float64)
    r = rho[bounded].astype(np.float64)[:, None]
    tree = bvh_build.build_boxes(c - r, c + r, leaf_size=2, method="sah")
    if tree.depth > bvh_build.MAX_DEPTH:
        return np.array([-1, 0]), None, None
    top = np.concatenate([[n_node, len(free)], free, bounded[tree.order]])
    # leaves point into `top`, after the root, the unbounded count and the unbounded ids
    return (top, _widen(tree.box[:, :3], tree.box[:, 3:], dtype),
            _placed(tree.node, n_node, 2 + len(free)))


@dataclass
class WorldBounds:
    """Every object's world bounding sphere as pack stores it (rows [radius + |centre|,
    centre, radius], radius −1 for unbounded objects), with the spheres without a transform
    gathered as arrays (pack writes their rows all at once: 10^6 spheres in a fraction of a
    loop's 8 s). One per scene version (Scene._world_bounds): the queries need the shift
    before packing."""

    rows: np.ndarray      # (M, 5)
    plain: np.ndarray     # (M,) bool: spheres without a transform
    centre: np.ndarray    # (P, 3) their centres
    radius: np.ndarray    # (P,) their radii
    meshes: dict          # each mesh's object-space bound, by its arrays (instances share)
    shift: np.ndarray | None  # the point the scene is packed relative to (see FAR), or None


def world_bounds(objects: tuple[Geometry, ...]) -> WorldBounds:
    plain = np.array([o.kind == "sphere" and o.transform is None for o in objects], bool)
    ks = np.flatnonzero(plain)
    centre = np.array([objects[k].params["center"] for k in ks], float).reshape(-1, 3)
    radius = np.array([objects[k].params["radius"] for k in ks], float)
    rows = np.zeros((len(objects), 5))
    bound = _widened(radius)  # as _world_bound
    rows[ks, 0] = bound + _length(*centre.T, np.sqrt)
    rows[ks, 1:4] = centre
    rows[ks, 4] = bound
    memo: dict = {}
    for k in np.flatnonzero(~plain):
        rows[k] = _world_bound(objects[k], memo)
    return WorldBounds(rows, plain, centre, radius, memo, _box_centre(rows))


# Where a scene's bounded objects lie farther from the world origin than FAR times their
# extent (UTM or geodetic coordinates, a part placed far out), everything is packed relative to
# a point near their centre and the queries move the rays' origins by the same amount in
# float64 before rounding them: float32 coordinates then keep their digits for the scene's own
# size instead of spending them on the distance from the origin (benchmarks/far_origin.py:
# a 10 m mesh at 1e6 m, float32 against float64, 0.84 m -> 1.4e-4 m). Nearer scenes are packed
# as they are, bit for bit. In a shifted scene every mesh without a transform keeps its
# vertices relative to its own centre where that lies FAR of its extents out (else as they
# are, given a frame the shift can move); so does a mesh FAR_MESH of its extents out in any
# scene (one far part in a scene near the origin: its rays' rounding is then small).
FAR = 32.0
FAR_MESH = 1024.0


def _rounded_centre(centre: np.ndarray, extent: float, far: float = FAR
                    ) -> np.ndarray | None:
    """``centre`` rounded to a multiple of the power of two at or below ``extent`` (so that a
    shift by it is exact for coordinates on that grid, and leaves the shape within twice its
    extent of the origin), or None where it lies within ``far`` extents of the origin (or the
    extent is 0 or not finite)."""
    if not (np.isfinite(extent) and extent > 0 and np.all(np.isfinite(centre))):
        return None
    if float(np.max(np.abs(centre))) <= far * extent:
        return None
    q = 2.0 ** math.floor(math.log2(extent))
    return np.round(centre / q) * q


def _box_centre(rows: np.ndarray) -> np.ndarray | None:
    """_rounded_centre of the box around the bounded objects' world spheres (rows as in
    WorldBounds)."""
    r = rows[:, 4]
    bounded = r >= 0
    if not bounded.any():
        return None
    if not bounded.all():
        rows, r = rows[bounded], r[bounded]
    # column by column: 10^6 spheres' rows in a few ms (a masked (M, 3) copy took 0.17 s)
    lo = np.array([np.min(rows[:, j] - r) for j in (1, 2, 3)])
    hi = np.array([np.max(rows[:, j] + r) for j in (1, 2, 3)])
    return _rounded_centre((lo + hi) / 2, float(np.max(hi - lo)) / 2)


def _mesh_centre(obj: Geometry, bounds: WorldBounds, shifted: bool) -> np.ndarray | None:
    """The point a mesh's faces are stored relative to (see FAR), or None (as given): its
    bounding sphere's centre (object space) where that lies far out, else the origin where
    the scene is shifted and the mesh has no transform (its row needs one for the shift to
    move it, _shift_records)."""
    c, r = _object_bound(obj, bounds.meshes)
    if not (shifted and obj.transform is None):
        return _rounded_centre(np.asarray(c, float), float(r), FAR_MESH)
    centre = _rounded_centre(np.asarray(c, float), float(r))
    return np.zeros(3) if centre is None else centre


def _store_relative_to(row: np.ndarray, centre: np.ndarray) -> None:
    """A mesh row's object_from_world (identity, or the transform's inverse, already there)
    made to map into coordinates relative to ``centre``, where its faces are stored."""
    row[[3, 7, 11]] -= centre  # the 3x4's translation column


def _shift_records(obj_i: np.ndarray, obj_r: np.ndarray, shift: np.ndarray) -> None:
    """The rows of a scene moved by −shift: what each kernel reads as world positions (a
    transform's translation, the reference point of an untransformed shape, a plane's world
    offset, an unbounded shape's point, the world bounding sphere)."""
    kind, xf = obj_i[:, 0], (obj_i[:, 1] & FLAG_TRANSFORM) != 0
    m = obj_r[xf, :12].reshape(-1, 3, 4)
    m[:, :, 3] += m[:, :, :3] @ shift  # object = A·(world − shift + shift) + t
    obj_r[xf, :12] = m.reshape(-1, 12)
    inf = (kind == TYPE_IDS["infinite_cylinder"]) | (kind == TYPE_IDS["infinite_cone"])
    plane = kind == TYPE_IDS["plane"]
    assert not np.any(~xf & (kind == TYPE_IDS["mesh"])), "a shifted mesh has a frame"
    ref = ~xf & ~inf & ~plane & (kind != TYPE_IDS["mesh"])
    obj_r[ref, 12:15] -= shift
    obj_r[~xf & inf, PRM + 4:PRM + 7] -= shift
    obj_r[plane, PRM + 7] -= obj_r[plane, PRM + 4:PRM + 7] @ shift  # n'·p = d' in world space
    bounded = obj_r[:, BOUND + 3] >= 0
    obj_r[bounded, BOUND:BOUND + 3] -= shift
    obj_r[bounded, BOUND - 1] = (obj_r[bounded, BOUND + 3] +
                                 _length(*obj_r[bounded, BOUND:BOUND + 3].T, np.sqrt))


def pack(objects: tuple[Geometry, ...], dtype, record_dtype,
         cache: dict | None = None, bounds: WorldBounds | None = None,
         recentre: bool = False) -> PackedScene:
    """The device buffers of ``objects`` for ``dtype`` kernels. ``cache`` (the Scene's) keeps
    each mesh's BVH across scene changes, so that a change rebuilds only what changed;
    ``bounds``: world_bounds(objects), if known. ``recentre``: far scenes and meshes packed
    relative to their centres (see FAR: what the queries and the renderer trace)."""
    m = len(objects)
    if bounds is None:
        bounds = world_bounds(objects)
    shift = bounds.shift if recentre else None
    obj_i = np.zeros((max(m, 1), 4), np.int32)
    obj_r = np.zeros((max(m, 1), OBJ_REALS))
    obj_r[:, :12] = _IDENTITY
    obj_r[:m, BOUND - 1:BOUND + 4] = bounds.rows
    triangles = [np.zeros((0, 9))]
    faces_of = [np.zeros(0, np.int32)]
    boxes = [np.zeros((0, 6), dtype)]
    nodes = [np.zeros((0, 2), np.int32)]
    n_tri = n_node = 0
    # mesh id -> (first face, root node, the point its faces are stored relative to)
    placed: dict[int, tuple[int, int, np.ndarray | None]] = {}
    plain = bounds.plain
    ks = np.flatnonzero(plain)
    obj_i[ks] = [TYPE_IDS["sphere"], 0, 0, 0]
    obj_r[ks, 12:15] = bounds.centre
    obj_r[ks, PRM] = bounds.radius
    for k, obj in enumerate(objects):
        if plain[k]:
            continue
        flags = 0
        if obj.transform is not None:
            flags |= FLAG_TRANSFORM
            obj_r[k, :12] = np.linalg.inv(obj.transform)[:3, :].reshape(12)
        if obj.kind in ("triangle", "mesh") and "instance_of" in obj.params:
            # the source mesh's faces and BVH (it comes earlier: its id is lower)
            first, root, centre = placed[obj.params["instance_of"]]
            if centre is not None:
                flags |= FLAG_TRANSFORM
                _store_relative_to(obj_r[k], centre)
            obj_i[k] = [TYPE_IDS["mesh"], flags, first, root]
            continue
        if obj.kind in ("triangle", "mesh"):
            v, f = obj.params["vertices"], obj.params["faces"]
            centre = _mesh_centre(obj, bounds, shift is not None) if recentre else None
            key = (id(obj), np.dtype(dtype).str, None if centre is None else centre.tobytes())
            hit = cache.get(key) if cache is not None else None
            if hit is not None and hit[0] is obj:
                tri, face_ids, box, node = hit[1]
            else:
                stored = v if centre is None else v - centre
                tri, face_ids, box, node = _mesh_bvh(stored, f, np.dtype(dtype).type)
                if cache is not None:
                    cache[key] = (obj, (tri, face_ids, box, node))
            if centre is not None:
                flags |= FLAG_TRANSFORM
                _store_relative_to(obj_r[k], centre)
            obj_i[k] = [TYPE_IDS["mesh"], flags, n_tri, n_node]
            placed[k] = (n_tri, n_node, centre)
            triangles.append(tri)
            faces_of.append(face_ids)
            boxes.append(box)
            nodes.append(_placed(node, n_node, n_tri))  # leaves point into tri_r
            n_tri += len(f)
            n_node += len(node)
            continue
        type_id, ref, prm, is_open = _record(obj)
        if obj.kind == "plane":
            prm = prm + _world_plane(prm, obj_r[k, :12].reshape(3, 4))
        if is_open:
            flags |= FLAG_OPEN
        obj_i[k] = [type_id, flags, 0, 0]
        obj_r[k, 12:15] = ref
        obj_r[k, PRM:PRM + len(prm)] = prm
    if shift is not None:
        _shift_records(obj_i[:m], obj_r[:m], shift)
    if m == 1 and not (obj_i[0, 0] == TYPE_IDS["mesh"] and n_tri >= LONE_MESH_EXIT_FACES):
        # one object: its bounding sphere would only add a test to every packet, but for a
        # large mesh, whose rays that miss it skip the walk's set-up (scene.cl,
        # pyrt_misses_everything)
        obj_r[0, BOUND + 3] = -1.0
    top, top_box, top_node = _top_level(obj_r[:m], n_node, dtype)
    if top_node is not None:
        boxes.append(top_box)
        nodes.append(top_node)
        n_node += len(top_node)
    tri_r = (np.concatenate([t.astype(dtype, copy=False) for t in triangles]) if n_tri
             else np.zeros((1, 9)))
    tri_face = np.concatenate(faces_of) if n_tri else np.zeros(1, np.int32)
    bvh = node_records(np.concatenate(boxes) if n_node else np.zeros((1, 6)),
                       np.concatenate(nodes) if n_node else np.zeros((1, 2), np.int32), dtype)
    return PackedScene(obj_i, np.ascontiguousarray(obj_r, dtype=record_dtype),
                       np.ascontiguousarray(tri_r, dtype=dtype),
                       bvh,
                       np.ascontiguousarray(tri_face, dtype=np.int32),
                       np.ascontiguousarray(top, dtype=np.int32), shift)
