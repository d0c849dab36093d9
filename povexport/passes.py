"""The AOV passes: flat emissive pigments whose 16-bit linear colour encodes a value
(povray-semantics §8), and their decoders. Each pass renders with ``-A +FN16 File_Gamma=1.0``.

- ``id``: object k gets rgb <lo, hi, 0>/65535 with k + 1 = lo + 65536·hi (0 is the
  background): exact.
- ``distance``: a world-space pigment (written after the object's transforms) with
  v = (ln(dist) − ln(D_MIN)) / (ln(D_MAX) − ln(D_MIN)) split over three channels (v, 256·v and
  65536·v, fractional parts): about 3e-9 relative from 1e-4 to 1e8 scene units. dist is the
  Euclidean distance from the camera location (perspective) or the distance along the view
  direction (orthographic).
- ``normal``: the ``slope`` pattern per axis, (asin(N·axis)/(π/2) + 1)/2, N the ray-facing
  world normal: n = sin(π(v − 0.5)), within 2.4e-5 per component.
"""

from __future__ import annotations

import math

import numpy as np

AOV_PASSES = ("id", "distance", "normal")
D_MIN, D_MAX = 1e-4, 1e8
LN_MIN = math.log(D_MIN)
LN_RANGE = math.log(D_MAX) - math.log(D_MIN)
_EMISSIVE = "finish { ambient 0 diffuse 0 emission 1 }"


def id_texture(k: int) -> str:
    """Object k's flat colour in the id pass (k + 1; 0 is the background)."""
    from .sdl import sdl_number

    code = k + 1
    lo, hi = code % 65536, code // 65536
    if hi >= 65536:
        raise ValueError("more than 2**32 - 1 objects cannot be encoded in the id pass")
    return (f"texture {{ pigment {{ rgb <{sdl_number(lo / 65535)}, {sdl_number(hi / 65535)}, "
            f"0> }} {_EMISSIVE} }}")


def _channels(expr: str) -> str:
    """An rgb pigment: red = expr, green = frac(256·expr), blue = frac(65536·expr)."""
    parts = [expr, f"({expr})*256 - floor(({expr})*256)", f"({expr})*65536 - floor(({expr})*65536)"]
    maps = ["<3, 0, 0>", "<0, 3, 0>", "<0, 0, 3>"]
    entries = " ".join(f"[1 function {{ {p} }} color_map {{ [0 rgb 0] [1 rgb {m}] }}]"
                       for p, m in zip(parts, maps))
    return f"pigment {{ average pigment_map {{ {entries} }} }}"


def distance_texture(location, view_direction=None) -> str:
    """The world-space distance pigment; ``view_direction`` (unit) for orthographic cameras."""
    from .sdl import sdl_number

    cx, cy, cz = (sdl_number(v, "camera location") for v in location)
    if view_direction is None:
        dist = f"sqrt(pow(x - {cx}, 2) + pow(y - {cy}, 2) + pow(z - {cz}, 2))"
    else:
        dx, dy, dz = (sdl_number(v, "camera direction") for v in view_direction)
        dist = f"max((x - {cx})*{dx} + (y - {cy})*{dy} + (z - {cz})*{dz}, {D_MIN})"
    # below 1: function patterns wrap values above 1 (povray-semantics §8)
    v = (f"min(max((ln({dist}) - {sdl_number(LN_MIN)})/{sdl_number(LN_RANGE)}, 0), "
         "0.99999999999)")
    return f"texture {{ {_channels(v)} {_EMISSIVE} }}"


def normal_texture() -> str:
    entries = " ".join(f"[1 slope {{ {axis} }} color_map {{ [0 rgb 0] [1 rgb {m}] }}]"
                       for axis, m in (("x", "<3, 0, 0>"), ("y", "<0, 3, 0>"),
                                       ("z", "<0, 0, 3>")))
    return f"texture {{ pigment {{ average pigment_map {{ {entries} }} }} {_EMISSIVE} }}"


def _unit(pixels: np.ndarray) -> np.ndarray:
    if pixels.dtype != np.uint16:
        raise ValueError(f"AOV passes are decoded from 16-bit images, got {pixels.dtype}")
    return pixels[..., :3].astype(np.float64) / 65535.0


def decode_ids(pixels: np.ndarray) -> np.ndarray:
    """Object ids (int32, −1 on background) from an id-pass image (H, W, ≥3) uint16."""
    p = pixels[..., :3].astype(np.int64)
    return (p[..., 0] + 65536 * p[..., 1] - 1).astype(np.int32)


def decode_distance(pixels: np.ndarray) -> np.ndarray:
    """Distances (float64) from a distance-pass image (H, W, ≥3) uint16."""
    rgb = _unit(pixels)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    v2 = (np.round(r * 256 - g) + g) / 256
    v3 = (np.round(v2 * 65536 - b) + b) / 65536
    return np.exp(LN_MIN + v3 * LN_RANGE)


def decode_normals(pixels: np.ndarray) -> np.ndarray:
    """Unit ray-facing world normals (float64) from a normal-pass image (H, W, ≥3) uint16."""
    n = np.sin(np.pi * (_unit(pixels) - 0.5))
    length = np.linalg.norm(n, axis=-1, keepdims=True)
    return n / np.where(length > 0, length, 1)
