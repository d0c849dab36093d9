"""``pyrt.Scene``: objects in POV-Ray's left-handed, y-up world, and the batch queries.

A Scene is plain, picklable data: adding an object validates and stores its parameters;
the packed arrays and OpenCL programs are built lazily, per process, when a query runs.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from . import geometry as g
from .device import DeviceLike
from .hits import Hits, Intersections
from .math import _validate


class Scene:
    """A list of objects, each with a geometry id (0, 1, 2, ... in order of addition).

    Every ``add_*`` takes ``transform=`` (a 4x4 object-to-world affine, e.g. from
    :mod:`pyrt.math`; rays are intersected in object space) and ``name=``, and raises
    ValueError naming the argument for degenerate or non-finite parameters.
    """

    def __init__(self) -> None:
        self._objects: list[g.Geometry] = []
        self._version = 0
        self._packed: dict = {}
        self._bvh_cache: dict = {}  # per mesh and precision, kept across scene changes

    # -- pickling: caches stay behind -----------------------------------------------------
    def __getstate__(self):
        return {"_objects": self._objects, "_version": self._version}

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._packed = {}
        self._bvh_cache = {}

    def __len__(self) -> int:
        return len(self._objects)

    @property
    def objects(self) -> tuple[g.Geometry, ...]:
        return tuple(self._objects)

    @property
    def version(self) -> int:
        """Increases with every change; packed device data is rebuilt when it moves."""
        return self._version

    def _add(self, kind: str, params: dict, transform, name, shared: tuple = ()) -> int:
        # the scene owns what it holds: the checks hand back the caller's own arrays where
        # they already fit, and a buffer reused for the next call (or changed later) would
        # move objects already added, behind the version and the BVH cache. `shared`: keys
        # whose arrays the scene holds already (an instance's mesh), kept as they are
        params = {key: v if key in shared else _owned(v) for key, v in params.items()}
        record = g.Geometry(kind, params, _owned(g.transform_matrix(transform)),
                            g.name_of(name))
        self._objects.append(record)
        self._changed()
        return len(self._objects) - 1

    def _changed(self) -> None:
        """After objects were added: a new version, and nothing packed for the old one kept."""
        self._version += 1
        self._packed.clear()

    # -- primitives --------------------------------------------------------------------------
    def add_sphere(self, center, radius, *, transform=None, name=None) -> int:
        """POV-Ray ``sphere { center, radius }``."""
        return self._add("sphere", {"center": g.point("center", center),
                                    "radius": g.positive("radius", radius)}, transform, name)

    def add_spheres(self, centers, radii, *, transform=None, names=None) -> np.ndarray:
        """Many spheres at once: ``centers`` (N, 3), ``radii`` one radius or (N,), one
        ``transform`` for all, ``names`` None or N strings. The same objects as N calls of
        :meth:`add_sphere`, checked as whole arrays (10^6 spheres in 3 s against 14 s for the
        loop). Returns their geometry ids (int64, consecutive)."""
        c = _validate.as_real_array("centers", centers, last=(3,))
        if c.ndim != 2:
            raise ValueError(f"centers must have shape (N, 3), got {c.shape}")
        n = len(c)
        r = _validate.as_real_array("radii", radii)
        if r.ndim > 1 or (r.ndim == 1 and len(r) != n):
            raise ValueError(f"radii must be one radius or {n} (one per center), got shape "
                             f"{r.shape}")
        r = np.broadcast_to(r, (n,))
        bad = np.flatnonzero(~(r > 0))
        if len(bad):
            raise ValueError(f"radii must be > 0, got {r[bad[0]]} at index {bad[0]}")
        if names is None:
            names = [None] * n
        elif isinstance(names, str) or len(names) != n:
            raise ValueError(f"names must be None or {n} strings (one per center)")
        checked = []
        for i, x in enumerate(names):
            try:
                checked.append(g.name_of(x))
            except TypeError as exc:
                raise TypeError(f"names[{i}]: {exc}") from None
        m = _owned(g.transform_matrix(transform))
        rows = _owned(c)  # one copy; each sphere's centre is a row of it
        first = len(self._objects)
        self._objects.extend(g.Geometry("sphere", {"center": rows[i], "radius": float(r[i])}, m,
                                        checked[i]) for i in range(n))
        if n:
            self._changed()
        return np.arange(first, first + n, dtype=np.int64)

    def add_plane(self, normal, distance, *, transform=None, name=None) -> int:
        """POV-Ray ``plane { normal, distance }``: the points with n̂·P = distance, the normal
        normalised first (so ``plane {<0, 2, 0>, 1}`` is y = 1)."""
        return self._add("plane", {"normal": g.unit_vector("normal", normal),
                                   "distance": _validate.as_scalar("distance", distance)},
                         transform, name)

    def add_box(self, corner1, corner2, *, transform=None, name=None) -> int:
        """POV-Ray ``box { corner1, corner2 }``, axis-aligned in object space (corners in any
        order, sorted per axis)."""
        a, b = g.point("corner1", corner1), g.point("corner2", corner2)
        if np.any(a == b):
            raise ValueError("corner1 and corner2 must differ in every coordinate "
                             "(the box would be flat)")
        return self._add("box", {"lo": np.minimum(a, b), "hi": np.maximum(a, b)}, transform, name)

    def add_cylinder(self, base, cap, radius, open=False, *, transform=None, name=None) -> int:
        """POV-Ray ``cylinder { base, cap, radius [open] }``: closed by two cap discs unless
        ``open``."""
        b, c = g.point("base", base), g.point("cap", cap)
        g.distinct_points("base", b, "cap", c)
        return self._add("cylinder", {"base": b, "cap": c, "radius": g.positive("radius", radius),
                                      "open": _flag("open", open)}, transform, name)

    def add_cone(self, base, base_radius, cap, cap_radius, open=False, *, transform=None,
                 name=None) -> int:
        """POV-Ray ``cone { base, base_radius, cap, cap_radius [open] }``: a frustum; one radius
        may be 0 (that end is a point)."""
        b, c = g.point("base", base), g.point("cap", cap)
        g.distinct_points("base", b, "cap", c)
        rb = g.non_negative("base_radius", base_radius)
        rc = g.non_negative("cap_radius", cap_radius)
        if rb == 0 and rc == 0:
            raise ValueError("base_radius and cap_radius must not both be 0")
        return self._add("cone", {"base": b, "base_radius": rb, "cap": c, "cap_radius": rc,
                                  "open": _flag("open", open)}, transform, name)

    def add_disc(self, center, normal, radius, hole_radius=0.0, *, transform=None,
                 name=None) -> int:
        """POV-Ray ``disc { center, normal, radius [, hole_radius] }``."""
        r = g.positive("radius", radius)
        hole = g.non_negative("hole_radius", hole_radius)
        if hole >= r:
            raise ValueError(f"hole_radius must be smaller than radius ({hole} >= {r})")
        return self._add("disc", {"center": g.point("center", center),
                                  "normal": g.unit_vector("normal", normal), "radius": r,
                                  "hole_radius": hole}, transform, name)

    def add_torus(self, major_radius, minor_radius, *, transform=None, name=None) -> int:
        """POV-Ray ``torus { major_radius, minor_radius }``: centred at the origin, the ring in
        the x–z plane around the y axis, the points with (√(x² + z²) − R)² + y² = r²; place it
        with ``transform``. Spindle and horn tori (minor ≥ major) are allowed (the surface is
        that same set: no inner "lemon")."""
        major = g.positive("major_radius", major_radius)
        minor = g.positive("minor_radius", minor_radius)
        return self._add("torus", {"major_radius": major, "minor_radius": minor}, transform,
                         name)

    def add_infinite_cylinder(self, point, axis, radius, *, transform=None, name=None) -> int:
        """The notes' infinite cylinder (5.2.4, any axis): the points at distance ``radius``
        from the line through ``point`` along ``axis`` (normalised first). Unbounded: it is
        never culled and has no POV-Ray primitive (the exporter writes a ``quadric``)."""
        return self._add("infinite_cylinder", {"point": g.point("point", point),
                                               "axis": g.unit_vector("axis", axis),
                                               "radius": g.positive("radius", radius)},
                         transform, name)

    def add_infinite_cone(self, apex, axis, half_angle_deg, *, transform=None,
                          name=None) -> int:
        """The notes' cone (5.2.8): apex, axis (normalised first) and half-angle in degrees,
        0 < half_angle_deg < 90; one nappe, the one the axis points into, unbounded."""
        angle = _validate.as_scalar("half_angle_deg", half_angle_deg)
        if not 0 < angle < 90:
            raise ValueError(f"half_angle_deg must be between 0 and 90 degrees (exclusive), "
                             f"got {angle}")
        return self._add("infinite_cone", {"apex": g.point("apex", apex),
                                           "axis": g.unit_vector("axis", axis),
                                           "half_angle_deg": angle}, transform, name)

    def add_triangle(self, a, b, c, *, transform=None, name=None) -> int:
        """POV-Ray ``triangle { a, b, c }``; its geometric normal is (b − a) × (c − a)."""
        pa, pb, pc = g.point("a", a), g.point("b", b), g.point("c", c)
        if not g.triangle_area_ok(pa, pb, pc):
            raise ValueError("a, b, c must span a triangle of non-zero area")
        return self._add("triangle", {"vertices": np.stack([pa, pb, pc]),
                                      "faces": np.array([[0, 1, 2]], dtype=np.int32)},
                         transform, name)

    def add_mesh(self, vertices, faces=None, *, transform=None, name=None) -> int:
        """A triangle mesh: ``vertices`` (V, 3) float, ``faces`` (F, 3) int indices, or a
        ``trimesh.Trimesh`` as ``vertices`` (faces omitted). Each face's geometric normal is
        (v1 − v0) × (v2 − v0); ``primitive_ids`` are face indices. A BVH over the faces is
        built when a query first needs it."""
        from .meshfile import is_trimesh

        if faces is None:
            if not is_trimesh(vertices):
                raise TypeError("add_mesh needs faces, unless vertices is a trimesh.Trimesh")
            vertices, faces = vertices.vertices, vertices.faces
        v, f = g.mesh_arrays(vertices, faces)
        return self._add("mesh", {"vertices": v, "faces": f}, transform, name)

    def add_instance(self, geometry_id, transform=None, *, name=None) -> int:
        """The mesh (or triangle) ``geometry_id`` placed again by ``transform``, without a copy:
        the instance shares the mesh's faces and BVH. ``transform`` maps the mesh's own
        coordinates (its vertices as given, before any transform it was added with) to the
        world; ``primitive_ids`` are the mesh's face indices. Returns a new geometry id."""
        if isinstance(geometry_id, bool) or not isinstance(geometry_id, (int, np.integer)):
            raise TypeError(f"geometry_id must be an integer, not {geometry_id!r}")
        if not 0 <= geometry_id < len(self._objects):
            ids = (f"ids 0..{len(self._objects) - 1}" if self._objects
                   else "it holds no objects yet")
            raise ValueError(f"geometry_id {geometry_id} is not in this scene ({ids})")
        src = self._objects[int(geometry_id)]
        if src.kind not in ("mesh", "triangle"):
            raise ValueError(f"geometry_id {geometry_id} is a {src.kind}: only meshes and "
                             "triangles can be instanced")
        root = src.params.get("instance_of", int(geometry_id))
        params = {"vertices": src.params["vertices"], "faces": src.params["faces"],
                  "instance_of": root}
        return self._add("mesh", params, transform, name, shared=("vertices", "faces"))

    def add_mesh_file(self, path, *, transform=None, name=None) -> int:
        """A mesh read from a file (OBJ, PLY, STL, glTF/GLB, OFF, … through trimesh, the
        ``mesh`` extra); several meshes in one file are merged. ValueError naming the file when
        it is missing, unreadable or holds no triangles."""
        from .meshfile import load_mesh

        v, f = load_mesh(path)
        return self.add_mesh(v, f, transform=transform, name=name)

    def stats(self, dtype=np.float32) -> dict:
        """What the scene holds on a device for ``dtype`` queries: object, triangle (stored
        once per mesh), instance and BVH node counts, and the bytes of the packed buffers
        (records, faces, BVHs), built if needed."""
        from .precision import resolve_dtype

        dt, _ = resolve_dtype(dtype)
        packed = self._pack(dt, np.dtype(np.float64))
        n_tri = sum(len(o.params["faces"]) for o in self._objects
                    if o.kind in ("mesh", "triangle") and "instance_of" not in o.params)
        n_inst = sum("instance_of" in o.params for o in self._objects)
        has_bvh = n_tri > 0 or int(packed.top[0]) >= 0  # else the buffers are 1-row stand-ins
        return {"objects": len(self), "triangles": n_tri, "instances": n_inst,
                "bvh_nodes": int(len(packed.bvh)) if has_bvh else 0,
                "bvh_bytes": int(packed.bvh.nbytes) if has_bvh else 0,
                "bytes": int(packed.nbytes)}

    def needs_float64(self) -> bool:
        """Whether float32 queries of this scene run the float64 kernels (on devices with
        fp64): it holds a torus with minor_radius ≥ 0.95 · major_radius, whose float32 quartic
        loses crossings near the axis (pyrt.precision.needs_float64). Once per scene version."""
        from .precision import needs_float64

        key = (self._version, "needs_float64")
        if key not in self._packed:
            self._packed[key] = needs_float64(self._objects)
        return self._packed[key]

    def _pack(self, dtype: np.dtype, record_dtype: np.dtype, recentre: bool = True):
        """The device buffers for ``dtype`` kernels with ``record_dtype`` object records,
        built once per scene version (each mesh's BVH kept across versions). ``recentre``:
        a scene far from the origin packed relative to its centre (pack.FAR; what the
        queries and the renderer trace), or as it is (for comparisons)."""
        from .pack import pack

        key = (self._version, dtype.str, record_dtype.str, recentre)
        packed = self._packed.get(key)
        if packed is None:
            packed = pack(self.objects, dtype, record_dtype, self._bvh_cache,
                          self._world_bounds(), recentre)
            self._packed[key] = packed
        return packed

    def _world_bounds(self):
        """Every object's world bounding sphere (pack.world_bounds), once per version."""
        from .pack import world_bounds

        key = (self._version, "world_bounds")
        if key not in self._packed:
            self._packed[key] = world_bounds(self.objects)
        return self._packed[key]

    def world_shift(self) -> np.ndarray | None:
        """The point queries trace this scene relative to, or None for the origin: where the
        bounded objects' centre lies farther from the origin than 32 times their extent (UTM or
        geodetic coordinates), each query subtracts it from the rays' origins in float64 before
        rounding them to the query's precision, and the scene is stored relative to it; t,
        ids, normals and uvs are the same as in world coordinates. A power-of-two multiple
        near the centre, once per scene version."""
        shift = self._world_bounds().shift  # once per version
        return None if shift is None else shift.copy()

    # -- queries -------------------------------------------------------------------------------
    def cast_rays(self, rays=None, *, origins=None, directions=None, tmin=0.0, tmax=np.inf,
                  dtype=np.float32, device: DeviceLike = None, chunk_size: int | None = None,
                  surface: bool = True, active=None, return_points: bool = False) -> Hits:
        """The closest crossing of each ray with t in (tmin, tmax); see :class:`Hits`.

        ``surface=False`` skips the normals, uvs and front_face (only t_hit, hit, geometry_ids
        and primitive_ids): for visibility and range queries that need no more. ``active``
        (every query): None, or bools of the rays' shape; the rays where it is False are not
        traced and get the miss outputs (Mitsuba's ``active`` lanes). ``return_points=True``
        adds ``points``, o + t·d (float64 arithmetic on the rays as given, NaN on a miss)."""
        from .queries import cast_rays

        points = _flag("return_points", return_points)
        hits = cast_rays(self, rays, origins, directions, tmin, tmax, dtype, device, chunk_size,
                         surface=_flag("surface", surface), active=active)
        return hits.with_points(_hit_points(rays, origins, directions, hits)) if points else hits

    def iter_cast_rays(self, rays=None, *, origins=None, directions=None, tmin=0.0,
                       tmax=np.inf, dtype=np.float32, device: DeviceLike = None,
                       chunk_size: int | None = None, surface: bool = True, active=None,
                       return_points: bool = False) -> Iterator[tuple[slice, Hits]]:
        """cast_rays in slices of the rays' first axis: yields ``(slice, Hits)``, the slice
        of that axis and its hits (the same answers as one cast_rays of the whole batch), so
        that outputs can go to disk as they come (``out[part] = hits.t_hit``, out an
        np.memmap or a zarr array) and inputs may be np.memmap (each slice read in turn).
        ``chunk_size``: rays a slice (whole rows of the first axis, at least one; default
        2^20). Shapes are checked at the call; values slice by slice. The other arguments
        are cast_rays'; origins, directions, tmin, tmax and active broadcast as there."""
        from .streaming import iter_cast_rays

        return iter_cast_rays(self, rays, origins, directions, tmin, tmax, dtype, device,
                              chunk_size, _flag("surface", surface), active,
                              _flag("return_points", return_points))

    def test_occlusions(self, rays=None, *, origins=None, directions=None, tmin=0.0,
                        tmax=np.inf, dtype=np.float32, device: DeviceLike = None,
                        chunk_size: int | None = None, active=None) -> np.ndarray:
        """True where any crossing has t in (tmin, tmax) (each ray stops at its first)."""
        from .queries import test_occlusions

        return test_occlusions(self, rays, origins, directions, tmin, tmax, dtype, device,
                               chunk_size, active=active)

    def count_intersections(self, rays=None, *, origins=None, directions=None, tmin=0.0,
                            tmax=np.inf, dtype=np.float32, device: DeviceLike = None,
                            chunk_size: int | None = None, active=None) -> np.ndarray:
        """The number of surface crossings with t in (tmin, tmax), int32. A ray through a
        mesh's shared edge or vertex crosses its surface once there and counts once (where it
        only touches a ridge from outside: 0 or 2), so that parity tells inside from outside."""
        from .queries import count_intersections

        return count_intersections(self, rays, origins, directions, tmin, tmax, dtype, device,
                                   chunk_size, active=active)

    def list_intersections(self, rays=None, *, origins=None, directions=None, tmin=0.0,
                           tmax=np.inf, dtype=np.float32, device: DeviceLike = None,
                           chunk_size: int | None = None, active=None) -> Intersections:
        """Every crossing with t in (tmin, tmax), as CSR arrays; see :class:`Intersections`.
        The crossings count_intersections counts: one at a mesh's shared edge or vertex."""
        from .queries import list_intersections

        return list_intersections(self, rays, origins, directions, tmin, tmax, dtype, device,
                                  chunk_size, active=active)

    def compute_closest_points(self, points, *, dtype=np.float32, device: DeviceLike = None,
                               chunk_size: int | None = None) -> dict:
        """The point of the scene's meshes nearest each query point ``(..., 3)`` (world
        units; Open3D's ``compute_closest_points``). A dict of arrays of the points' shape:
        ``points`` (..., 3, the nearest surface point), ``distance`` (to it, measured in
        float64 from your points), ``geometry_ids`` and ``primitive_ids`` (the mesh and its
        face; −1 where the scene is empty), ``primitive_uvs`` (barycentric, as cast_rays'),
        ``primitive_normals`` (the face's unit world normal (b − a) × (c − a)). Any affine
        transform and instances are measured in the world. Meshes only: a scene holding an
        analytic object is a ValueError naming it. ``dtype``: the search's precision."""
        from .distance import closest_points

        return closest_points(self, points, dtype, device, chunk_size)

    def compute_distance(self, points, *, dtype=np.float32, device: DeviceLike = None,
                         chunk_size: int | None = None) -> np.ndarray:
        """The distance from each point ``(..., 3)`` to the nearest surface of the scene's
        meshes (inf for an empty scene); see compute_closest_points."""
        return self.compute_closest_points(points, dtype=dtype, device=device,
                                           chunk_size=chunk_size)["distance"]

    def compute_signed_distance(self, points, *, nsamples: int = 1, dtype=np.float32,
                                device: DeviceLike = None,
                                chunk_size: int | None = None) -> np.ndarray:
        """compute_distance, negative for the points ``contains`` finds inside (crossing
        parity along ``nsamples`` odd rays, as there: exact for closed meshes)."""
        distance = self.compute_distance(points, dtype=dtype, device=device,
                                         chunk_size=chunk_size)
        inside = self.contains(points, nsamples=nsamples, dtype=dtype, device=device,
                               chunk_size=chunk_size)
        return np.where(inside, -distance, distance)

    def contains(self, points, *, nsamples: int = 1, dtype=np.float32,
                 device: DeviceLike = None, chunk_size: int | None = None) -> np.ndarray:
        """True where a point ``(..., 3)`` lies inside some object, by POV-Ray's rules:
        the solid of a sphere, box, torus, cylinder or cone (open ones too: their capped
        solid), the half-space opposite a plane's or disc's normal, an infinite cylinder's or
        cone's interior, tested in float64 in each object's frame; a mesh holds the points
        from which a ray along ``pyrt.occupancy.MESH_DIRECTION`` crosses it an odd number of
        times (POV-Ray's ``inside_vector``; exact for closed meshes, ``dtype`` the ray's
        precision); ``nsamples`` (odd) rays in as many directions vote for meshes with holes
        or cracks (``occupancy.mesh_directions``); a triangle holds nothing. Points on a
        surface may fall either way."""
        from .occupancy import contains

        return contains(self, points, dtype, device, chunk_size, nsamples)

    def compute_occupancy(self, points, *, nsamples: int = 1, dtype=np.float32,
                          device: DeviceLike = None, chunk_size: int | None = None
                          ) -> np.ndarray:
        """Open3D's name for :meth:`contains` (the same bool array; Open3D's is 0/1 float)."""
        return self.contains(points, nsamples=nsamples, dtype=dtype, device=device,
                             chunk_size=chunk_size)


def _hit_points(rays, origins, directions, hits: Hits) -> np.ndarray:
    """o + t·d for each hit in float64 (the rays already passed the query's checks), NaN on a
    miss, in t's dtype."""
    if rays is not None:
        r = np.asarray(rays, np.float64)
        o, d = r[..., :3], r[..., 3:]
    else:
        o, d = np.asarray(origins, np.float64), np.asarray(directions, np.float64)
    shape = hits.t_hit.shape + (3,)
    t = np.where(hits.hit, hits.t_hit.astype(np.float64), np.nan)[..., None]
    p = np.broadcast_to(o, shape) + t * np.broadcast_to(d, shape)
    return p.astype(hits.t_hit.dtype)


def _owned(value):
    """A read-only copy of an array (other values as they are)."""
    if not isinstance(value, np.ndarray):
        return value
    copy = np.array(value, copy=True)
    copy.flags.writeable = False
    return copy


def _flag(name: str, value) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, not {value!r}")
    return bool(value)
