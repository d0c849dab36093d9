"""The four batch queries: numpy in, one launch per chunk over every object, numpy out.

Results do not depend on the chunk size: every ray is computed on its own by the same code.
On CPU devices the kernels read and write the numpy arrays in place (see buffers.py).
"""

from __future__ import annotations

import math
import time

import numpy as np

from . import buffers, coherence
from .device import POCL_PLATFORM_NAME, ComputeDevice, get_device
from .hits import Hits, Intersections
from .pack import TYPE_IDS, PackedScene
from .precision import kernel_precision, resolve_dtype
from .programs import get_program
from .rays import RayBatch, ray_batch, widened

LOCAL_SIZE = 64
DEFAULT_CHUNK = 1 << 22


def lanes(cd: ComputeDevice, precision: str = "float32") -> int:
    """Rays per work-item (kernels/common/real.h): two SIMD registers' worth of ``precision``
    on PoCL's CPU driver, at most 16, whose vectoriser cannot otherwise spread this code over
    SIMD lanes; one on GPUs. Two registers per value give the core independent work to overlap
    the latency of long dependency chains (the torus quartic, BVH walks): measured with AVX2 (8
    floats a register), float32 on 16 lanes against 8 ran the torus +15-22 %, icosphere meshes
    +3-11 % and the renderer +4-10 %, simple primitives within ±7 %; with AVX-512 16 lanes (one
    register) ran 25-30 % faster than 8. float64 on AVX2 (4 doubles a register): 8 lanes
    against 16 ran the torus +28-35 %, boxes +43 %, triangles +31 %, cylinders +6 %,
    icospheres +9 % (82k faces) and +20 % (1.3M), spheres alike: four registers a value
    spilled."""
    if not (cd.is_cpu and POCL_PLATFORM_NAME in cd.device.platform.name):
        return 1
    width = cd.device.preferred_vector_width_float
    if precision == "float64":
        # a device that prefers no double vectors: half as many doubles as floats a register
        width = cd.device.preferred_vector_width_double or width // 2
    return min(16, 2 * width) if width in (2, 4, 8, 16) else 1


def tile_rows(n_lanes: int) -> int:
    """Rows of a tile packet (kernels/common/lanes.h, PYRT_TILE_ROWS): tiles are 4 pixels wide
    and 4 (16 lanes) or 2 (8 lanes) tall; 0 where the kernels have no tiles."""
    return n_lanes // 4 if n_lanes in (8, 16) else 0


def _tile_width(shape: tuple, n_lanes: int, packed: PackedScene) -> int:
    """The row length for tile packets (kernels/scene.cl, pyrt_lane_ray), or 0: for an
    image-shaped batch (leading shape (..., H, W), W a multiple of 4 and H of the tile's rows)
    on 8 or 16 lanes, when the scene walks a BVH (a mesh or a top level), where neighbouring
    pixels in one packet visit fewer nodes than a row of them (measured +35-58 % on
    icospheres with 4x4 tiles)."""
    rows = tile_rows(n_lanes)
    if not rows or len(shape) < 2 or shape[-1] % 4 or shape[-2] % rows:
        return 0
    return int(shape[-1]) if _has_bvh(packed) and shape[-1] < 2**31 else 0


def _has_mesh(packed: PackedScene) -> bool:
    return _remembered(packed, "has_mesh",
                       lambda: bool((packed.obj_i[:, 0] == TYPE_IDS["mesh"]).any()))


def _has_bvh(packed: PackedScene) -> bool:
    """Whether the kernels walk a BVH in this scene (a mesh, or a top level)."""
    return _has_mesh(packed) or int(packed.top[0]) >= 0


def _box_in_batch_frame(scene, packed: PackedScene, batch: RayBatch):
    """The box of the scene's bounded objects (coherence.scene_box, in world coordinates;
    once per packed scene) in the frame of the batch's origins: less the scene's world shift
    where ray_batch already moved them."""
    bounds = scene._world_bounds()
    box = _remembered(packed, "world_box", lambda: coherence.scene_box(bounds.rows))
    if box is None or bounds.shift is None or batch.shift is not None:
        return box
    return box[0] - bounds.shift, box[1] - bounds.shift


def _loop_arguments(packed: PackedScene, cd: ComputeDevice, scene_args: list) -> list:
    """``scene_args`` with a ``top`` that holds no top level (the kernels then loop over the
    objects in id order, with the same answers: tests/test_bvh.py); once per packed scene and
    context."""
    key = (cd.context, "loop_top")
    made = packed.device_args.get(key)
    if made is None:
        top = np.array([-1, 0], np.int32)
        # the array kept with its buffer (it wraps it)
        made = packed.device_args.setdefault(
            key, (top, [*scene_args[:-1], buffers.input_buffer(cd, top)]))
    return made[1]


def _remembered(packed: PackedScene, name: str, compute):
    """A fact of a packed scene, computed on its first query (a packed scene never changes;
    numpy's small-array calls cost ~10 µs each, which small batches feel)."""
    if name not in packed.facts:
        packed.facts[name] = compute()
    return packed.facts[name]


def scene_arguments(scene, dt: np.dtype, cd: ComputeDevice) -> tuple[PackedScene, list]:
    """The scene packed for ``dt`` kernels on ``cd`` and its kernel arguments in the order of
    kernels/scene.cl (obj_i, obj_r, n_obj, tri_r, bvh, tri_face, top), relative to
    Scene.world_shift (the caller moves its rays, camera and lights by it)."""
    # object records are kept in the kernels' `wide` type (kernels/common/math.h)
    rec_dt = np.dtype(np.float64 if dt == np.float64 or cd.has_fp64 else np.float32)
    packed = scene._pack(dt, rec_dt)
    bufs = packed.device_args.get(cd.context)
    if bufs is None:
        bufs = [buffers.input_buffer(cd, a) for a in (packed.obj_i, packed.obj_r)]
        bufs.append(np.int32(len(scene)))
        bufs += [buffers.input_buffer(cd, a) for a in
                 (packed.tri_r, packed.bvh, packed.tri_face, packed.top)]
        packed.device_args[cd.context] = bufs
    return packed, bufs


def _ray_shift_buffer(packed: PackedScene, cd: ComputeDevice, shift):
    """The kernels' ray_shift argument: what they subtract from the origins (rays.py: those
    not moved on the host already), in the records' wide type; made once per packed scene,
    context and kind (the shift is one per scene version)."""
    key = (cd.context, "ray_shift", shift is not None)
    made = packed.device_args.get(key)
    if made is None:
        value = np.zeros(3, packed.obj_r.dtype)
        if shift is not None:
            value[:] = shift
        # the array kept with its buffer (it wraps it); a thread that made one at the same
        # time uses the first
        made = packed.device_args.setdefault(key, (value, buffers.input_buffer(cd, value)))
    return made[1]


def _chunk_size(cd: ComputeDevice, chunk_size) -> int:
    if chunk_size is None:
        # at most ~1/16 of the largest allocation for the biggest per-ray buffer
        return int(max(LOCAL_SIZE, min(DEFAULT_CHUNK, cd.device.max_mem_alloc_size // 256)))
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)):
        raise TypeError(f"chunk_size must be a positive integer, not {chunk_size!r}")
    if chunk_size <= 0:
        raise ValueError(f"chunk_size must be a positive integer, got {chunk_size}")
    return int(chunk_size)


ALL_TYPES = 0x3FF


def type_mask(packed: PackedScene) -> int:
    """The PYRT_TYPES build option (kernels/scene.cl): bit 1 << type of a scene of one object
    type, whose programs then hold that type's routines alone (every output of a sphere batch
    +22 %, of a box +14 %, torus float64 +7 %, measured A/B); every type for mixed scenes, so
    that the number of programs to build stays small (one a set of types tripled the test
    suite's time on a cold kernel cache)."""
    # (an empty scene's one padding row reads as a sphere: harmless)
    def mask() -> int:
        types = np.unique(packed.obj_i[:, 0])
        return int(1 << int(types[0])) if len(types) == 1 else ALL_TYPES
    return _remembered(packed, "type_mask", mask)


class _Launch:
    """Everything one query needs on the device: program, scene buffers, rays. With
    ``reorder``, an incoherent batch in a scene with a big BVH is traced one ray per work-item
    and may be traced in a sorted order (coherence.py, see :meth:`trace`); the query then puts
    its per-ray outputs back with :meth:`restore`."""

    def __init__(self, scene, rays, origins, directions, tmin, tmax, dtype, device, chunk_size,
                 reorder: bool = False, active=None):
        self.dt, precision = resolve_dtype(dtype)
        self.batch: RayBatch = ray_batch(rays, origins, directions, tmin, tmax, self.dt,
                                         scene.world_shift(), active)
        self.out_dt = self.dt  # the results' dtype (the asked one)
        self.n = self.batch.n
        self.order = None
        if self.n == 0:
            return
        self.cd = get_device(device)
        wider = kernel_precision(precision, scene, self.cd.has_fp64)
        if wider != precision:  # the rays as rounded to float32, traced in float64
            self.dt, precision = resolve_dtype(wider)
            self.batch = widened(self.batch, self.dt)
        self.chunk = _chunk_size(self.cd, chunk_size)
        packed, self.scene_args = scene_arguments(scene, self.dt, self.cd)
        self.packed = packed
        self.shift_buf = _ray_shift_buffer(packed, self.cd, self.batch.shift)
        self.lanes = lanes(self.cd, precision)
        self.programs = {}
        self.precision = precision
        self.use_tiles(_tile_width(self.batch.shape, self.lanes, packed))
        self.packet_lanes = self.lanes
        self.may_reorder = False
        self.loop_args = None  # the plain loop's scene arguments, where trace times it
        if reorder and self.lanes > 1 and not self.tile_w and _has_bvh(packed):
            has_mesh = _has_mesh(packed)
            big = len(packed.bvh) >= (coherence.MIN_MESH_NODES if has_mesh
                                      else coherence.MIN_NODES)
            few = int(packed.top[0]) >= 0 and len(scene) <= coherence.LOOP_TRY_OBJECTS
            if (big or few) and coherence.scattered(self.batch, _box_in_batch_frame(
                    scene, packed, self.batch)):
                self.may_reorder = big
                if few:
                    self.loop_args = _loop_arguments(packed, self.cd, self.scene_args)
        if self.may_reorder:
            # single rays: a packet of scattered rays walks the union of their paths, testing
            # every box and face on them in all its lanes for the one ray that needs it.
            # Measured against 16 lanes sorted (A/B, 2^18 random rays, closest hit t and ids):
            # icosphere of 82k faces 1.71x (every output 2.06x, occlusion 2.37x), 1.3M faces
            # 1.07x, 10^4 spheres 1.30x, 10^5 spheres 1.28x
            self.lanes = 1

    def trace(self, launch, surface: bool = True, query: str = "closest") -> None:
        """``launch(start, stop)`` over every chunk. A batch that may be reordered first
        traces coherence.PROBES probes of its first rays as they come; only when each of them
        cost more than coherence.SLOW_RAY_SECONDS a ray is the rest sorted (a fast walk, such
        as random directions from one origin into a dense scene, would lose more to the sort
        than it gains; one probe alone, a spike of the host's, sorted 10^5 random spheres'
        rays in some calls, at 0.65x the speed). Where the plain loop over the objects may
        beat the top level (``loop_args``: a scattered batch, few objects), as many probes
        more time the loop, in packets, and the faster goes on, unsorted if the loop; once
        earlier calls of the same ``query`` on this packed scene have timed both often enough
        (coherence.settled_choice), the faster of their probes goes on untimed (the walk
        still probed where its sort depends on it)."""
        start = 0
        if self.loop_args is not None:
            start = self._walk_or_loop(launch, surface, query)
        elif self.may_reorder:
            walk, start = self._probe(launch, surface, start)
            self._sort_if_slow(walk, start)
        for s, e in self.chunks(start):
            launch(s, e)

    def _use_loop(self) -> None:
        """Trace the rest with the plain loop over the objects, in packets, unsorted."""
        self.lanes, self.scene_args = self.packet_lanes, self.loop_args
        self.may_reorder = False

    def _sort_if_slow(self, walk: float, start: int) -> None:
        # (a batch no longer than the probes has no rest to sort)
        if self.may_reorder and start < self.n and walk > coherence.SLOW_RAY_SECONDS:
            self.reorder_from(start)

    def _walk_or_loop(self, launch, surface: bool, query: str) -> int:
        """The walk or the loop for the rest of a scattered batch among few objects (see
        :meth:`trace`); returns where the rest starts."""
        key = ("walk_or_loop", self.cd.context, query, surface)
        memo = self.packed.facts.setdefault(key, coherence.new_memo())
        choice = coherence.settled_choice(memo)
        if choice == "loop":
            self._use_loop()
            return 0
        timed = choice is None or (choice == "walk" and self.may_reorder)  # (for its sort)
        walk, start = self._probe(launch, surface, 0) if timed else (math.inf, 0)
        if choice is None and start < self.n:
            kept = self.lanes, self.scene_args, self.may_reorder
            self._use_loop()
            loop, start = self._probe(launch, surface, start)
            coherence.remember_probes(memo, walk, loop)
            if loop >= walk:
                self.lanes, self.scene_args, self.may_reorder = kept
        self._sort_if_slow(walk, start)
        return start

    def _probe(self, launch, surface: bool, start: int) -> tuple[float, int]:
        """coherence.PROBES launches of coherence.PROBE_RAYS rays from ``start`` on (fewer
        where the batch ends): the fastest one's seconds a ray, and where the next starts."""
        self.program(self.lanes, surface)  # a cold build must not count as a slow walk
        probe = min(self.n, coherence.PROBE_RAYS, self.chunk)
        fastest = math.inf
        for _ in range(coherence.PROBES):
            if start >= self.n:
                break
            stop = min(self.n, start + probe)
            t0 = time.perf_counter()
            launch(start, stop)
            fastest = min(fastest, (time.perf_counter() - t0) / (stop - start))
            start = stop
        return fastest, start

    def reorder_from(self, first: int) -> None:
        """Sort rays first .. n − 1 (coherence.sort_order); those before stay in place."""
        o = coherence.rows(self.batch.origins, self.n)[first:]
        d = coherence.rows(self.batch.directions, self.n)[first:]
        self.order = np.concatenate([np.arange(first), first + coherence.sort_order(o, d)])
        self.batch = coherence.permuted(self.batch, self.order)

    def restore(self, outputs: list[np.ndarray]) -> None:
        """Per-ray outputs computed in the traced order, put back in the caller's."""
        if self.order is None:
            return
        for a in outputs:
            a[self.order] = a.copy()

    def use_tiles(self, width: int) -> None:
        """4x4-tile packets over rows of ``width`` rays (0: none); chunks become whole 4-row
        bands, so that every tile lies in one chunk."""
        self.tile_w = width
        if width:
            band = 4 * width
            self.chunk = max(band, self.chunk // band * band)

    def program(self, n_lanes: int, surface: bool = True):
        key = (n_lanes, surface)
        if key not in self.programs:
            options = ("-D", f"PYRT_HAS_FP64={int(self.cd.has_fp64)}",
                       "-D", f"PYRT_LANES={n_lanes}", "-D", f"PYRT_WITH_SURFACE={int(surface)}",
                       "-D", f"PYRT_TYPES={type_mask(self.packed)}")
            self.programs[key] = get_program(self.cd, "scene", self.precision, options)
        return self.programs[key]

    def chunks(self, first: int = 0):
        for start in range(first, self.n, self.chunk):
            yield start, min(self.n, start + self.chunk)

    def ray_args(self, start: int, stop: int, tile_w: int = 0) -> list:
        b = self.batch
        args: list = []
        for src in (b.origins, b.directions):
            args += [buffers.input_buffer(self.cd, src.chunk(start, stop)), np.uint32(src.stride),
                     np.uint32(src.offset)]
        for src in (b.tmin, b.tmax):
            args += [buffers.input_buffer(self.cd, src.chunk(start, stop)), np.uint32(src.stride)]
        args += [*self.scene_args, np.uint32(tile_w), np.uint64(stop - start), self.shift_buf]
        return args

    def run(self, name: str, start: int, stop: int, outputs: list[np.ndarray], extra=(),
            n_lanes: int | None = None, surface: bool = True, written: int | None = None,
            block: buffers.OutputBlock | None = None) -> None:
        """Launch kernel ``name`` over rays start .. stop − 1; the first ``written`` of
        ``outputs`` (all by default) are read back: the others are stand-ins the kernel leaves
        alone (each read-back costs ~15 µs, which small batches feel). ``block``: the
        buffers.OutputBlock that ``outputs`` are, whole (one read-back for all)."""
        n_lanes = self.lanes if n_lanes is None else n_lanes
        out_bufs, reads = buffers.output_buffers(self.cd, outputs, written, block)
        knl = self.program(n_lanes, surface).kernel(name)
        items = -(-(stop - start) // n_lanes)
        tile_w = self.tile_w if n_lanes == self.lanes else 0  # tiles of self.lanes' shape
        buffers.launch(self.cd, knl, items, LOCAL_SIZE,
                       [*self.ray_args(start, stop, tile_w), *extra, *out_bufs], reads)


# Batches of at most this many rays (in one chunk) get their outputs in one block, read back
# with one map instead of one per array (buffers.output_block; ~15 µs a map); larger ones an
# array each, so that a result kept alone (t_hit, say) does not hold the others alive.
SMALL_BATCH = 1 << 16


def _hit_arrays(n: int, dt, surface: bool = True, job: _Launch | None = None
                ) -> tuple[list[np.ndarray], buffers.OutputBlock | None]:
    """scene_closest_hit's outputs: t, geom, prim, hit, uv, normal, front (without the
    surface, 1-row stand-ins for the last three: the kernel leaves them alone); for a small
    batch of ``job``, in one block (returned too, else None)."""
    m = n if surface else min(n, 1)
    specs = [((n,), dt), ((n,), np.int32), ((n,), np.int32), ((n,), np.uint8),
             ((m, 2), dt), ((m, 3), dt), ((m,), np.uint8)]
    if job is not None and 0 < n <= min(job.chunk, SMALL_BATCH):
        block = buffers.output_block(job.cd, specs)
        return block.arrays, block
    return [np.empty(shape, dtype) for shape, dtype in specs], None


def _hits(arrays: list[np.ndarray], shape: tuple, surface: bool = True) -> Hits:
    t, geom, prim, hit, uv, normal, front = arrays
    data = {"t_hit": t.reshape(shape), "hit": hit.view(bool).reshape(shape),
            "geometry_ids": geom.reshape(shape), "primitive_ids": prim.reshape(shape)}
    if surface:
        data.update({"primitive_uvs": uv.reshape(*shape, 2),
                     "primitive_normals": normal.reshape(*shape, 3),
                     "front_face": front.view(bool).reshape(shape)})
    return Hits(data, surface=surface)


def _as_asked(arrays: list[np.ndarray], job: _Launch, surface: bool) -> list[np.ndarray]:
    """scene_closest_hit's real outputs (t; uv and normal with the surface) of a query traced
    in a wider precision, rounded to the asked dtype. Without the surface, uv and normal are
    1-row stand-ins the kernel never wrote: left alone (their bytes are not numbers)."""
    if job.out_dt == job.dt:
        return arrays
    real = (0, 4, 5) if surface else (0,)
    return [a.astype(job.out_dt) if i in real else a for i, a in enumerate(arrays)]


def cast_rays(scene, rays, origins, directions, tmin, tmax, dtype, device, chunk_size,
              surface: bool = True, active=None) -> Hits:
    job = _Launch(scene, rays, origins, directions, tmin, tmax, dtype, device, chunk_size,
                  reorder=True, active=active)
    out, block = _hit_arrays(job.n, job.dt, surface, job)
    if job.n:
        def launch(s, e):
            part = slice(s, e) if surface else slice(0, 1)
            whole = block if (s, e) == (0, job.n) else None  # a first probe launch is not
            job.run("scene_closest_hit", s, e, [a[s:e] for a in out[:4]] +
                    [a[part] for a in out[4:]], surface=surface,
                    written=None if surface else 4, block=whole)  # t, geom, prim, hit
        job.trace(launch, surface)
        job.restore(out if surface else out[:4])
    return _hits(_as_asked(out, job, surface), job.batch.shape, surface)


def test_occlusions(scene, rays, origins, directions, tmin, tmax, dtype, device, chunk_size,
                    active=None):
    job = _Launch(scene, rays, origins, directions, tmin, tmax, dtype, device, chunk_size,
                  reorder=True, active=active)
    out = np.zeros(job.n, np.uint8)
    if job.n:
        job.trace(lambda s, e: job.run("scene_any_hit", s, e, [out[s:e]]), query="any")
        job.restore([out])
    return out.view(bool).reshape(job.batch.shape)


def count_intersections(scene, rays, origins, directions, tmin, tmax, dtype, device, chunk_size,
                        active=None):
    job = _Launch(scene, rays, origins, directions, tmin, tmax, dtype, device, chunk_size,
                  reorder=True, active=active)
    return _counts(job).reshape(job.batch.shape)


def _counts(job: _Launch) -> np.ndarray:
    out = np.zeros(job.n, np.int32)
    if job.n:
        job.trace(lambda s, e: job.run("scene_count", s, e, [out[s:e]]), query="count")
        job.restore([out])
    return out


def list_intersections(scene, rays, origins, directions, tmin, tmax, dtype, device,
                       chunk_size, active=None) -> Intersections:
    job = _Launch(scene, rays, origins, directions, tmin, tmax, dtype, device, chunk_size,
                  active=active)
    counts = _counts(job)
    splits = np.zeros(job.n + 1, np.int64)
    np.cumsum(counts, out=splits[1:])
    total = int(splits[-1])
    t = np.empty(total, job.dt)
    geom = np.empty(total, np.int32)
    prim = np.empty(total, np.int32)
    normal = np.empty((total, 3), job.dt)
    if total:
        for s, e in job.chunks():
            a, b = splits[s], splits[e]
            if a == b:
                continue
            offsets = np.ascontiguousarray(splits[s:e] - a)
            job.run("scene_list", s, e, [t[a:b], geom[a:b], prim[a:b], normal[a:b]],
                    extra=[buffers.input_buffer(job.cd, offsets)], n_lanes=1)
    return Intersections({
        "ray_splits": splits, "ray_ids": np.repeat(np.arange(job.n, dtype=np.int64), counts),
        "t_hit": t.astype(job.out_dt, copy=False), "geometry_ids": geom, "primitive_ids": prim,
        "primitive_normals": normal.astype(job.out_dt, copy=False),
    })
