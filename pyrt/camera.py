"""POV-Ray 3.7's camera: the frame (location, direction, right, up) and the primary rays.

The frame follows povray-semantics §2 step by step, whatever order the keywords were written
in: ``angle`` rescales the direction to ``|right| / (2·tan(angle/2))``; ``look_at`` re-aims the
frame (``right = normalize(sky × D)``, ``up = D × right``), keeping the lengths of direction,
up and right and the sign of the old handedness; an orthographic camera's right and up are
scaled to the look_at distance unless up or right was written without an angle. A spherical
camera's ``angle`` is its horizontal and vertical span instead (no rescaling; POV-Ray's
``spherical angle h, v``). The rays (one per pixel centre, row 0 at the top, unit directions)
come from ``kernels/camera.cl``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import buffers
from .device import DeviceLike, get_device
from .precision import resolve_dtype
from .programs import get_program
from .scenefile import Camera, check_camera, spherical_angles

PROJECTIONS = {"perspective": 0, "orthographic": 1, "spherical": 2}  # the kernels' numbers


@dataclass(frozen=True)
class CameraFrame:
    """The camera after evaluation, float64 world vectors (left-handed, y up).
    ``spherical_angles``: (horizontal, vertical) spans in degrees for a spherical camera."""

    location: np.ndarray
    direction: np.ndarray
    right: np.ndarray
    up: np.ndarray
    orthographic: bool
    spherical_angles: tuple[float, float] | None = None

    @property
    def projection(self) -> int:
        """The projection's number in kernels/camera.cl and render.cl."""
        if self.spherical_angles is not None:
            return PROJECTIONS["spherical"]
        return PROJECTIONS["orthographic" if self.orthographic else "perspective"]

    def packed(self) -> np.ndarray:
        """The 14 numbers the kernels read: location, direction, right, up, then the
        spherical spans in radians (0 for the other projections)."""
        h, v = (math.radians(a) for a in (self.spherical_angles or (0.0, 0.0)))
        return np.concatenate([self.location, self.direction, self.right, self.up, [h, v]])


def image_size(name: str, value) -> int:
    """``value`` as an image side in pixels: TypeError / ValueError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be a positive integer, not {value!r}")
    if not 1 <= value <= 65536:
        raise ValueError(f"{name} must be between 1 and 65536 pixels, got {value}")
    return int(value)


def _vec(v) -> np.ndarray:
    return np.asarray(v, dtype=np.float64).reshape(3)


def _unit(v: np.ndarray) -> np.ndarray:
    return v / math.sqrt(float(v @ v))


def camera_frame(camera: Camera, width: int, height: int) -> CameraFrame:
    """Evaluate ``camera`` for a ``width`` x ``height`` image (right defaults to
    x·width/height, so pixels are square); ValueError for a degenerate camera."""
    check_camera(camera)
    loc = _vec(camera.location)
    d = _vec(camera.direction if camera.direction is not None else (0, 0, 1))
    u = _vec(camera.up if camera.up is not None else (0, 1, 0))
    r = _vec(camera.right if camera.right is not None else (width / height, 0, 0))
    sky = _vec(camera.sky)
    spherical = camera.type == "spherical"
    spans = spherical_angles(camera) if spherical else None
    if camera.angle is not None and not spherical:
        d = _unit(d) * math.sqrt(float(r @ r)) / (2 * math.tan(math.radians(camera.angle) / 2))
    if camera.look_at is not None:
        dl, ul, rl = (math.sqrt(float(v @ v)) for v in (d, u, r))
        handed = float(np.cross(u, d) @ r)
        aim = _vec(camera.look_at) - loc
        if not np.any(aim):
            raise ValueError("camera.look_at must differ from camera.location")
        d_hat = _unit(aim)
        side = np.cross(sky, d_hat)
        if float(side @ side) < 1e-20:
            raise ValueError("camera.sky is parallel to the viewing direction (location → "
                             "look_at): the image has no defined up")
        r_hat = _unit(side)
        u_hat = np.cross(d_hat, r_hat)
        d, u = dl * d_hat, ul * u_hat
        r = (rl if handed > 0 else -rl) * r_hat
    ortho = camera.type == "orthographic"
    if ortho and ((camera.up is None and camera.right is None) or camera.angle is not None):
        target = _vec(camera.look_at if camera.look_at is not None else (0, 0, 1))
        s = math.sqrt(float((target - loc) @ (target - loc))) / math.sqrt(float(d @ d))
        r, u = r * s, u * s
    return CameraFrame(loc, d, r, u, ortho, spans)


def camera_rays(frame: CameraFrame, width: int, height: int, *, first_pixel: int = 0,
                count: int | None = None, dtype=np.float32, device: DeviceLike = None,
                out: np.ndarray | None = None) -> np.ndarray:
    """Primary rays ``(count, 6)`` (origin, unit direction) for pixels ``first_pixel`` ..
    ``first_pixel + count − 1`` in row-major order (all of them by default)."""
    dt, precision = resolve_dtype(dtype)
    total = width * height
    count = total - first_pixel if count is None else count
    if not (0 <= first_pixel and 0 <= count and first_pixel + count <= total):
        raise ValueError(f"pixels {first_pixel}..{first_pixel + count} are outside the "
                         f"{width}x{height} image")
    rays = np.empty((count, 6), dt) if out is None else out
    if count == 0:
        return rays
    cd = get_device(device)
    prog = get_program(cd, "camera", precision)
    b_frame = buffers.input_buffer(cd, frame.packed().astype(dt))
    b_rays = buffers.output_buffer(cd, rays)
    buffers.launch(cd, prog.kernel("camera_rays"), count, 64,
                   [b_frame, np.int32(frame.projection), np.uint32(width), np.uint32(height),
                    np.uint64(first_pixel), np.uint64(count), b_rays], [(b_rays, rays)])
    return rays


def primary_rays(camera: Camera, width: int, height: int, *, dtype=np.float32,
                 device: DeviceLike = None) -> np.ndarray:
    """The rays POV-Ray 3.7 traces through the pixel centres of a ``width`` x ``height``
    image (antialiasing off) for ``camera`` (a :class:`pyrt.Camera`: perspective,
    orthographic or spherical, POV-Ray's keywords and defaults), as a ``(height, width, 6)``
    ``dtype`` array of (origin, unit direction): row 0 is the top of the image, column 0 its
    left, so t is the distance in world units (from ``location``, or from the pixel's point
    on the image plane for an orthographic camera). Passed to the queries as they are, the
    rays are traced as 4x4 tiles of pixels in scenes with a BVH (README, "Ray order").
    A spherical camera with ``angle = (360, v)`` is a spinning lidar: columns turn about
    ``up`` from -180° to +180° (+x to the right of +z, POV-Ray's left-handed world), rows
    span ``v`` degrees of elevation."""
    w, h = image_size("width", width), image_size("height", height)
    return camera_rays(camera_frame(camera, w, h), w, h, dtype=dtype,
                       device=device).reshape(h, w, 6)


def _finite_vector(name: str, value) -> np.ndarray:
    try:
        v = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be 3 numbers, got {value!r}") from None
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be 3 finite numbers, got {value!r}")
    return v


def _angles(name: str, value) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be numbers (degrees), got {value!r}") from None
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite (degrees)")
    return a


def spherical_rays(origin, azimuth_deg, elevation_deg, *, grid: bool = True,
                   forward=(0.0, 0.0, 1.0), up=(0.0, 1.0, 0.0), dtype=np.float32) -> np.ndarray:
    """Rays from ``origin`` at azimuths and elevations in degrees (a lidar's channel table,
    a sensor's scan pattern), as (origin, unit direction) rows of ``dtype``.

    The spherical camera's convention (POV-Ray's left-handed, y-up world): elevation turns
    from ``forward`` toward ``up``, azimuth turns about ``up`` toward right = up × forward
    (+x for the defaults: azimuth 90 looks along +x, -90 along -x, 180 along -z), so
    direction = cos(el)·(cos(az)·f + sin(az)·r) + sin(el)·u with f, r, u the orthonormal frame
    from ``forward`` and ``up`` (``up`` is made perpendicular to ``forward``). ``grid=True``:
    every elevation with every azimuth, shape ``(len(elevation), len(azimuth), 6)`` (row k is
    elevation k, so a descending table gives an image's top row first; a scalar is a table
    of one); ``grid=False``: the two broadcast against each other (one pair a ray), shape
    ``(..., 6)``."""
    o = _finite_vector("origin", origin)
    f = _finite_vector("forward", forward)
    u = _finite_vector("up", up)
    az, el = _angles("azimuth_deg", azimuth_deg), _angles("elevation_deg", elevation_deg)
    if np.any(np.abs(el) > 90):
        raise ValueError("elevation_deg must lie in [-90, 90] degrees")
    if grid:
        # a lone angle is a table of one (one channel, one bearing)
        az, el = np.atleast_1d(az), np.atleast_1d(el)
        if az.ndim != 1 or el.ndim != 1:
            raise ValueError("with grid=True, azimuth_deg and elevation_deg must be 1-D "
                             f"(got shapes {az.shape} and {el.shape}); pass grid=False for "
                             "one ray per (azimuth, elevation) pair")
        el, az = np.meshgrid(el, az, indexing="ij")
    else:
        try:
            az, el = np.broadcast_arrays(az, el)
        except ValueError:
            raise ValueError(f"azimuth_deg {az.shape} and elevation_deg {el.shape} do not "
                             "broadcast together") from None
    if not np.any(f):
        raise ValueError("forward must not be the zero vector")
    f = f / np.linalg.norm(f)
    r = np.cross(u, f)
    if float(r @ r) < 1e-20 * float(u @ u):
        raise ValueError("up must not be parallel to forward")
    r /= np.linalg.norm(r)
    u = np.cross(f, r)
    a, e = np.radians(az)[..., None], np.radians(el)[..., None]
    d = np.cos(e) * (np.cos(a) * f + np.sin(a) * r) + np.sin(e) * u
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    out = np.empty(d.shape[:-1] + (6,), dtype=resolve_dtype(dtype)[0])
    out[..., :3] = o
    out[..., 3:] = d
    return out
