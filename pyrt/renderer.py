"""Rendering a scene file with pyrt's kernels: POV-Ray 3.7's camera and classic lighting.

Per block of image rows: camera rays made and intersected in one kernel (``scene_camera_hit``,
in the kernels' wide precision); then, per generation of rays, ``kernels/shade.cl`` with
POV-Ray's classic model (povray-semantics §4) with colour math in
float32, linear (``assumed_gamma 1.0``):

    colour = C·ambient·ambient_light + C·emission
           + Σ lights, N·L ≥ 1e-10, not shadowed:
               diffuse·(N·L)^brilliance·C·Lc
               + phong·(R·L)^phong_size·Lc          (R = D − 2(D·N)N, where R·L > 0)
               + specular·(N·H/|H|)^(1/roughness)·Lc (H = (L − D)/2, where positive)
           + reflection · trace(P, R)               (up to max_trace_level, adc_bailout)

N is the geometric normal flipped to face the ray. Shadow rays go from P towards each light
through ``Scene.test_occlusions`` with t in (1e-3, dist − 1e-3) (SMALL/SHADOW_TOLERANCE), on
the objects not marked ``no_shadow``; camera and reflected rays count hits with t > 1e-4
(MIN_ISECT_DEPTH). A ray that misses gets the background colour.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from . import buffers
from .camera import CameraFrame, camera_frame
from .device import DeviceLike, get_device
from .imageio import AOV_NAMES
from .precision import resolve_dtype
from .programs import get_program
from .queries import camera_hits
from .scenefile import Finish, SceneDescription

MIN_ISECT_DEPTH = 1e-4    # POV-Ray configbackend.h: no hit nearer than this
SHADOW_TOLERANCE = 1e-3   # trace.cpp: shadow hits within this of either end are ignored
BLOCK_PIXELS = 1 << 18    # pixels per block: progress granularity, bounded memory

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


def material_records(desc: SceneDescription) -> tuple[np.ndarray, np.ndarray]:
    """(the (n, 19) float32 records kernels/shade.cl reads, at its M_* offsets; the (n, 3)
    reflectivities the host adds mirror colours with), one row per geometry id."""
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
    return np.ascontiguousarray(records, F32), reflection


class Renderer:
    """Everything a render needs, built once: geometry, shadow casters, materials, camera."""

    def __init__(self, desc: SceneDescription, *, dtype=np.float32,
                 device: DeviceLike = None) -> None:
        self.desc = desc
        self.dt, self.precision = resolve_dtype(dtype)
        self.device = get_device(device)
        self.scene = desc.build()
        casters = [o for o in desc.objects if not o.no_shadow]
        self.shadow_scene = (self.scene if len(casters) == len(desc.objects)
                             else desc.build(shadow_casters_only=True))
        self.has_casters = bool(casters)
        r = desc.render
        self.background = np.asarray(r.background, F32)
        self.ambient_light = np.ascontiguousarray(r.ambient_light, F32)
        self.lights = desc.lights
        self.light_pos = np.array([li.location for li in self.lights] or [(0, 0, 0)],
                                  self.dt).reshape(-1)
        self.light_par = np.array([(*li.color, li.fade_distance, li.fade_power,
                                    float(li.shadowless)) for li in self.lights]
                                  or [(0,) * 6], F32).reshape(-1)
        self.materials, self.reflection = material_records(desc)
        self._program = None

    # -- the image ---------------------------------------------------------------------------
    def render(self, width: int | None = None, height: int | None = None, *,
               progress: Callable[[int, int], None] | None = None) -> RenderResult:
        """Render at ``width`` x ``height`` (the scene's [render] size by default).
        ``progress(done_pixels, total_pixels)`` is called after each block."""
        w = image_size("width", self.desc.render.width if width is None else width)
        h = image_size("height", self.desc.render.height if height is None else height)
        frame = camera_frame(self.desc.camera, w, h)
        n = w * h
        out = RenderResult(
            beauty=np.empty((n, 3), F32), alpha=np.empty(n, F32),
            distance=np.empty(n, F32), normal=np.empty((n, 3), F32),
            geometry_id=np.empty(n, np.int32), primitive_id=np.empty(n, np.int32),
            stats=RenderStats(w, h))
        start = time.perf_counter()
        # blocks of whole rows, a multiple of 4 of them, so camera packets can be 4x4 tiles
        rows = max(4, BLOCK_PIXELS // w // 4 * 4)
        for row in range(0, h, rows):
            first, count = row * w, min(rows, h - row) * w
            self._block(frame, w, h, first, count, out)
            if progress is not None:
                progress(first + count, n)
        out.stats.trace_seconds = out.stats.wall_seconds = time.perf_counter() - start
        for name in ("beauty", "normal"):
            setattr(out, name, getattr(out, name).reshape(h, w, 3))
        for name in ("alpha", "distance", "geometry_id", "primitive_id"):
            setattr(out, name, getattr(out, name).reshape(h, w))
        return out

    def _block(self, frame: CameraFrame, w: int, h: int, first: int, count: int,
               out: RenderResult) -> None:
        # camera rays made and intersected in one kernel, in its wide precision
        hits, rays = camera_hits(self.scene, frame, w, h, first, count, MIN_ISECT_DEPTH,
                                 self.dt, self.device)
        part = slice(first, first + count)
        # the camera generation shades straight into the image's rows
        self._trace(rays, 1, np.ones(count, F32), out.stats, out.beauty[part],
                    normal=out.normal[part], hits=hits)
        out.stats.primary_rays += count
        out.alpha[part] = hits.hit
        out.distance[part] = hits.t_hit
        out.geometry_id[part] = hits.geometry_ids
        out.primitive_id[part] = hits.primitive_ids

    # -- one generation of rays -----------------------------------------------------------
    def _trace(self, rays: np.ndarray, level: int, weight: np.ndarray, stats: RenderStats,
               colour: np.ndarray, normal: np.ndarray | None = None, hits=None) -> None:
        """Shade ``rays`` (n, 6) traced at ``level`` (1 = camera) into ``colour`` (n, 3)
        float32, C-contiguous; ``normal`` receives the shading normals (0 on a miss).
        ``hits``: the rays' closest hits when already known."""
        if hits is None:
            hits = self.scene.cast_rays(rays=rays, tmin=MIN_ISECT_DEPTH, dtype=self.dt,
                                        device=self.device)
        n = len(rays)
        colour[:] = self.background
        if normal is not None:
            normal[:] = 0
        idx = np.flatnonzero(hits.hit).astype(np.int32)
        m = idx.size
        if not m:
            return
        geo = (rays, idx, hits.t_hit, hits.primitive_normals)
        n_l = len(self.lights)
        occluded = np.zeros(max(m * n_l, 1), np.uint8)
        if self.lights and self.has_casters:
            shadow_rays = np.empty((m * n_l, 6), self.dt)
            shadow_tmax = np.empty(m * n_l, self.dt)
            self._kernel("shade_shadow_rays", m, [*geo, np.uint64(m), self.light_pos,
                         self.light_par, np.int32(n_l)], [shadow_rays, shadow_tmax])
            # empty windows (light behind the surface, shadowless light) cost the any-hit
            # kernel nothing: no compaction needed
            stats.shadow_rays += int(np.count_nonzero(shadow_tmax > SHADOW_TOLERANCE))
            occluded = self.shadow_scene.test_occlusions(
                rays=shadow_rays, tmin=SHADOW_TOLERANCE, tmax=shadow_tmax, dtype=self.dt,
                device=self.device).view(np.uint8)
        if normal is None:
            normal = np.empty((n, 3), F32)  # written at the hits, then dropped
        mirror = np.empty((m, 6), self.dt)
        mirror_weight = np.empty(m, F32)
        may_reflect = level < self.desc.render.max_trace_level
        self._kernel("shade_hits", m,
                     [*geo, hits.geometry_ids, np.uint64(m), self.materials, self.light_pos,
                      self.light_par, np.int32(n_l), occluded, self.ambient_light,
                      np.ascontiguousarray(weight, F32), np.int32(may_reflect),
                      np.float32(self.desc.render.adc_bailout)],
                     [colour, normal, mirror, mirror_weight])
        k = np.flatnonzero(mirror_weight > 0)
        if k.size:
            stats.reflected_rays += k.size
            sub = np.empty((k.size, 3), F32)
            self._trace(mirror[k], level + 1, mirror_weight[k], stats, sub)
            ik = idx[k]
            colour[ik] += self.reflection[hits.geometry_ids[ik]] * sub

    def _kernel(self, name: str, m: int, args: list, outputs: list) -> None:
        """Run a shade.cl kernel over ``m`` hits: its arguments in order (arrays are
        uploaded), then the outputs (read-write: shade_hits writes only the hit entries of its
        full-size outputs)."""
        cd = self.device
        if self._program is None:
            self._program = get_program(cd, "shade", self.precision)
        def arg(a):
            return buffers.input_buffer(cd, np.ascontiguousarray(a)) \
                if isinstance(a, np.ndarray) else a
        outs = [buffers.inout_buffer(cd, o) for o in outputs]
        buffers.launch(cd, self._program.kernel(name), m, 64, [*map(arg, args), *outs],
                       list(zip(outs, outputs, strict=True)))


def image_size(name: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be a positive integer, not {value!r}")
    if not 1 <= value <= 65536:
        raise ValueError(f"{name} must be between 1 and 65536 pixels, got {value}")
    return int(value)


def render(desc: SceneDescription, width: int | None = None, height: int | None = None, *,
           dtype=np.float32, device: DeviceLike = None,
           progress: Callable[[int, int], None] | None = None) -> RenderResult:
    """Render ``desc`` (from :func:`pyrt.load_scene`) with the OpenCL kernels; see
    :class:`RenderResult`. ``width``/``height`` override the scene's [render] size."""
    return Renderer(desc, dtype=dtype, device=device).render(width, height, progress=progress)
