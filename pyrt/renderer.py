"""Rendering a scene file with pyrt's kernels: POV-Ray 3.7's camera and classic lighting.

Per block of image rows, one launch of ``render_block`` (``kernels/render.cl``) takes every
pixel through all its rays: the camera ray (made in the kernels' wide precision), its closest
hit, one shadow ray per light, the shading and the mirror reflections, so that nothing returns
to the host between generations of rays. POV-Ray's classic model (povray-semantics §4), colour
math linear (``assumed_gamma 1.0``):

    colour = C·ambient·ambient_light + C·emission
           + Σ lights, N·L ≥ 1e-10, not shadowed:
               diffuse·(N·L)^brilliance·C·Lc
               + phong·(R·L)^phong_size·Lc          (R = D − 2(D·N)N, where R·L > 0)
               + specular·(N·H/|H|)^(1/roughness)·Lc (H = (L − D)/2, where positive)
           + reflection · trace(P, R)               (up to max_trace_level, adc_bailout)

N is the geometric normal flipped to face the ray. Shadow rays go from P towards each light
with t in (1e-3, dist − 1e-3) (POV-Ray's SMALL/SHADOW_TOLERANCE) and meet only the objects not
marked ``no_shadow``; camera and reflected rays count hits with t > 1e-4 (MIN_ISECT_DEPTH);
kernels/render.cl holds these constants. A ray that misses gets the background colour.
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from . import buffers
from .camera import camera_frame, image_size
from .device import DeviceLike, get_device
from .imageio import AOV_NAMES
from .precision import resolve_dtype
from .programs import get_program
from .queries import LOCAL_SIZE, lanes, scene_arguments, tile_rows, type_mask
from .scenefile import Finish, SceneDescription

BLOCK_PIXELS = 1 << 20    # pixels per launch: progress granularity, bounded memory (each launch
                          # costs ~1 ms and a tail where one core waits: 2^18 was 5 % slower)

F32 = np.float32


@dataclass
class RenderStats:
    """What a render did: image size, rays cast per kind, seconds spent tracing (camera rays,
    hits, shadows, shading; POV-Ray: its "Trace Time"), and wall seconds of the render (for
    POV-Ray, its processes)."""

    width: int
    height: int
    primary_rays: int = 0
    shadow_rays: int = 0
    reflected_rays: int = 0
    trace_seconds: float = 0.0
    wall_seconds: float = 0.0

    @property
    def rays(self) -> int:
        return self.primary_rays + self.shadow_rays + self.reflected_rays

    @property
    def mrays_per_second(self) -> float:
        return self.rays / self.trace_seconds / 1e6 if self.trace_seconds > 0 else 0.0


@dataclass
class RenderResult:
    """A rendered image: ``beauty`` (H, W, 3) float32 linear, ``alpha`` (H, W) float32 (1 where
    a camera ray hit), and the AOVs: ``distance`` (H, W) float32, Euclidean distance from the
    camera location (inf on background); ``normal`` (H, W, 3) float32, world-space shading
    normal (facing the camera; 0 on background); ``geometry_id``/``primitive_id`` (H, W) int32,
    −1 on background. A backend that did not compute an AOV leaves it None (the POV-Ray
    backend computes only those asked for, and no primitive_id)."""

    beauty: np.ndarray
    alpha: np.ndarray | None
    distance: np.ndarray | None
    normal: np.ndarray | None
    geometry_id: np.ndarray | None
    primitive_id: np.ndarray | None
    stats: RenderStats = field(repr=False, default=None)
    backend: str = "opencl"

    def aovs(self, names) -> dict[str, np.ndarray]:
        """The AOV arrays named in ``names`` (a subset of distance, normal, geometry_id,
        primitive_id); ValueError for one this result does not hold."""
        out = {}
        for n in parse_aovs(names):
            value = getattr(self, n)
            if value is None:
                raise ValueError(f"the {self.backend} backend did not compute the {n} AOV")
            out[n] = value
        return out


def parse_aovs(names) -> tuple[str, ...]:
    """``"distance,normal"`` or a sequence of names → a tuple in canonical order;
    ValueError naming the unknown one."""
    if isinstance(names, str):
        names = [n.strip() for n in names.split(",") if n.strip()]
    names = list(names or ())
    for n in names:
        if n not in AOV_NAMES:
            raise ValueError(f"unknown AOV {n!r}; expected some of {', '.join(AOV_NAMES)}")
    return tuple(n for n in AOV_NAMES if n in names)


def material_records(desc: SceneDescription) -> np.ndarray:
    """The (n, 19) float32 records kernels/render.cl reads at its M_* offsets, one row per
    geometry id."""
    objs = desc.objects
    n = max(len(objs), 1)

    def rgb(values):
        return np.array([np.broadcast_to(np.asarray(v, np.float64), 3) for v in values]
                        or [(0, 0, 0)], F32).reshape(n, 3)

    def scalar(values, empty):
        return np.array(values or [empty], F32)

    finishes: list[Finish] = [o.finish for o in objs]
    reflection = rgb([f.reflection for f in finishes])
    records = np.column_stack([
        rgb([o.color for o in objs]), rgb([f.ambient for f in finishes]),
        rgb([f.emission for f in finishes]), reflection,
        *(scalar([getattr(f, k) for f in finishes], 0)
          for k in ("diffuse", "brilliance", "phong", "phong_size", "specular")),
        scalar([1.0 / f.roughness for f in finishes], 1), reflection.max(axis=1)])
    return np.ascontiguousarray(records, F32)


class Renderer:
    """Everything a render needs, built once: geometry, shadow casters, materials, lights.
    Renders in a loop reuse the output arrays of results that are no longer referenced."""

    def __init__(self, desc: SceneDescription, *, dtype=np.float32,
                 device: DeviceLike = None) -> None:
        self.desc = desc
        self.dt, self.precision = resolve_dtype(dtype)
        self.device = get_device(device)
        self.scene = desc.build()
        # unlike the queries (precision.kernel_precision), a float32 render of a near-horn or
        # spindle torus stays in float32: examples/torus.toml traced 1.9-2.1x slower in float64
        # for 1 pixel of 786,432 with another geometry id (dtype=float64 gives that pixel)
        # per geometry id: whether shadow rays meet it (no_shadow objects do not)
        self.casts = np.array([not o.no_shadow for o in desc.objects] or [False], np.uint8)
        self.has_casters = bool(self.casts.any())
        r = desc.render
        self.shading = np.array([*np.broadcast_to(np.asarray(r.ambient_light, np.float64), 3),
                                 *np.broadcast_to(np.asarray(r.background, np.float64), 3),
                                 r.adc_bailout], F32)
        self.lights = desc.lights
        # a scene far from the origin is traced relative to its centre (Scene.world_shift):
        # the camera and the lights move with it, in float64, before rounding
        self.shift = self.scene.world_shift()
        self.light_pos = np.array([self._local(li.location) for li in self.lights]
                                  or [(0, 0, 0)], self.dt).reshape(-1)
        self.light_par = np.array([(*li.color, li.fade_distance, li.fade_power,
                                    float(li.shadowless)) for li in self.lights]
                                  or [(0,) * 6], F32).reshape(-1)
        self.materials = material_records(desc)
        self._program = None
        self._spares: dict[str, np.ndarray] = {}
        self._spares_lock = threading.Lock()

    def _local(self, point) -> np.ndarray:
        """A world point in the coordinates the kernels trace in (less world_shift)."""
        p = np.asarray(point, np.float64)
        return p if self.shift is None else p - self.shift

    def _output(self, key: str, shape, dtype) -> np.ndarray:
        """An uninitialised output array: the last render's ``key`` array when nothing else
        references it any more (no result holds it, nor a view of it), else a new one. A
        reused array's pages are mapped already; fresh ones fault in during the trace, which
        cost up to a fifth of a 1024x768 showcase trace after other processes had run."""
        shape = tuple(np.atleast_1d(shape))
        with self._spares_lock:
            spare = self._spares.get(key)
            # references: the dict's, `spare`'s and getrefcount's argument
            if (spare is not None and spare.shape == shape and spare.dtype == dtype
                    and sys.getrefcount(spare) == 3):
                return spare
            self._spares[key] = fresh = np.empty(shape, dtype)
            return fresh

    # -- the image ---------------------------------------------------------------------------
    def render(self, width: int | None = None, height: int | None = None, *,
               progress: Callable[[int, int], None] | None = None,
               aovs=AOV_NAMES) -> RenderResult:
        """Render at ``width`` x ``height`` (the scene's [render] size by default).
        ``progress(done_pixels, total_pixels)`` is called after each block. ``aovs``: the AOVs
        to compute (names or a comma-separated string; all by default); the others are None
        in the result (beauty and alpha always come)."""
        wanted = parse_aovs(aovs)
        w = image_size("width", self.desc.render.width if width is None else width)
        h = image_size("height", self.desc.render.height if height is None else height)
        frame = camera_frame(self.desc.camera, w, h)
        n = w * h

        def aov(name, shape, dtype):
            return self._output(name, shape, dtype) if name in wanted else None

        out = RenderResult(
            beauty=self._output("beauty", (n, 3), F32), alpha=self._output("alpha", n, F32),
            distance=aov("distance", n, F32), normal=aov("normal", (n, 3), F32),
            geometry_id=aov("geometry_id", n, np.int32),
            primitive_id=aov("primitive_id", n, np.int32), stats=RenderStats(w, h))
        cd = self.device
        if self._program is None:  # a cold build is not trace time
            packed = scene_arguments(self.scene, self.dt, cd)[0]
            options = ("-D", f"PYRT_HAS_FP64={int(cd.has_fp64)}",
                       "-D", f"PYRT_LANES={self._lanes()}", "-D", f"PYRT_TYPES={type_mask(packed)}")
            self._program = get_program(cd, "render", self.precision, options)
        start = time.perf_counter()
        packed, scene_args = scene_arguments(self.scene, self.dt, cd)
        # the camera frame in the kernels' wide type, as the object records
        packed_frame = frame.packed()
        packed_frame[:3] = self._local(frame.location)
        setup = [
            buffers.input_buffer(cd, np.ascontiguousarray(packed_frame, packed.obj_r.dtype)),
            np.int32(frame.projection), np.uint32(w), np.uint32(h)]
        shade = [buffers.input_buffer(cd, self.materials), buffers.input_buffer(cd, self.casts),
                 np.int32(self.has_casters), buffers.input_buffer(cd, self.light_pos),
                 buffers.input_buffer(cd, self.light_par), np.int32(len(self.lights)),
                 buffers.input_buffer(cd, self.shading),
                 np.int32(self.desc.render.max_trace_level)]
        # blocks of whole rows, a multiple of 4 of them, so that packets can be tiles
        rows = max(4, BLOCK_PIXELS // w // 4 * 4)
        tall = tile_rows(self._lanes())
        for row in range(0, h, rows):
            first, count = row * w, min(rows, h - row) * w
            tile_w = w if tall and w % 4 == 0 and count % (tall * w) == 0 else 0
            self._block(scene_args, tile_w, setup, first, count, shade, out)
            if progress is not None:
                progress(first + count, n)
        out.stats.primary_rays = n
        out.stats.trace_seconds = out.stats.wall_seconds = time.perf_counter() - start
        for name in ("beauty", "alpha", *wanted):
            a = getattr(out, name)
            setattr(out, name, a.reshape(h, w, *a.shape[1:]))
        return out

    def _lanes(self) -> int:
        """Rays per work-item of this renderer's programs (queries.lanes)."""
        return lanes(self.device, self.precision)

    def _block(self, scene_args: list, tile_w: int, setup: list, first: int, count: int,
               shade: list, out: RenderResult) -> None:
        """Pixels first .. first + count − 1, one launch, into ``out``'s rows."""
        cd = self.device
        part = slice(first, first + count)
        # the kernel's outputs in its order; None (a null buffer): an AOV not asked for
        rows = [None if a is None else a[part] for a in
                (out.beauty, out.alpha, out.distance, out.normal, out.geometry_id,
                 out.primitive_id)]
        outputs = list(rows)
        if self.dt != F32:  # the kernel writes reals; the result is float32
            outputs[:4] = [None if a is None else self._output(f"real {k}", a.shape, self.dt)
                           for k, a in enumerate(rows[:4])]
        items = -(-count // self._lanes())
        counts = self._output("ray counts", (buffers.global_size(items, LOCAL_SIZE), 2),
                              np.int32)
        outputs.append(counts)
        bufs = [None if a is None else buffers.output_buffer(cd, a) for a in outputs]
        written = [(b, a) for b, a in zip(bufs, outputs, strict=True) if a is not None]
        args = [*scene_args, np.uint32(tile_w), np.uint64(count), *setup, np.uint64(first),
                *shade, *bufs]
        buffers.launch(cd, self._program.kernel("render_block"), items, LOCAL_SIZE, args,
                       written)
        if self.dt != F32:
            for dst, src in zip(rows[:4], outputs[:4], strict=True):
                if dst is not None:
                    dst[:] = src
        totals = counts.sum(axis=0, dtype=np.int64)
        out.stats.shadow_rays += int(totals[0])
        out.stats.reflected_rays += int(totals[1])


def render(desc: SceneDescription, width: int | None = None, height: int | None = None, *,
           dtype=np.float32, device: DeviceLike = None,
           progress: Callable[[int, int], None] | None = None, aovs=AOV_NAMES) -> RenderResult:
    """Render ``desc`` (from :func:`pyrt.load_scene`) with the OpenCL kernels; see
    :class:`RenderResult`. ``width``/``height`` override the scene's [render] size; ``aovs``
    as for :meth:`Renderer.render`."""
    return Renderer(desc, dtype=dtype, device=device).render(width, height, progress=progress,
                                                             aovs=aovs)
