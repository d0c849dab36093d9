"""numba ``prange`` baselines for the sphere (the ``bench`` extra; absent numba → None).

Two kernels, both all cores, float32 or float64 as the inputs are:
- ``sphere_t``: the closest t only (what a hand-written numba kernel usually returns),
- ``sphere_hits``: the same outputs as ``Scene.cast_rays`` (t, geometry and primitive id,
  uv, unit normal), so that the comparison is work for work.
Both use the textbook quadratic in the inputs' precision, as users write it.
"""

from __future__ import annotations

import numpy as np

try:
    import numba
    from numba import njit, prange
except ImportError:  # pragma: no cover - exercised where the bench extra is missing
    numba = None


if numba is not None:
    @njit
    def _sphere_root(ox, oy, oz, dx, dy, dz, r):
        """The nearest t > 0 of the ray (o relative to the centre), inf on a miss."""
        a = dx * dx + dy * dy + dz * dz
        h = dx * ox + dy * oy + dz * oz
        cc = ox * ox + oy * oy + oz * oz - r * r
        disc = h * h - a * cc
        if disc <= 0:
            return np.inf
        s = np.sqrt(disc)
        t1, t2 = (-h - s) / a, (-h + s) / a
        return t1 if t1 > 0 else (t2 if t2 > 0 else np.inf)

    @njit(parallel=True)
    def _sphere_t(o, d, c, r, t_out):
        for i in prange(o.shape[0]):
            t_out[i] = _sphere_root(o[i, 0] - c[0], o[i, 1] - c[1], o[i, 2] - c[2],
                                    d[i, 0], d[i, 1], d[i, 2], r)

    @njit(parallel=True)
    def _sphere_hits(o, d, c, r, t_out, geom, prim, uv, normal):
        two_pi = o.dtype.type(2 * np.pi)
        pi = o.dtype.type(np.pi)
        for i in prange(o.shape[0]):
            ox, oy, oz = o[i, 0] - c[0], o[i, 1] - c[1], o[i, 2] - c[2]
            dx, dy, dz = d[i, 0], d[i, 1], d[i, 2]
            t = _sphere_root(ox, oy, oz, dx, dy, dz, r)
            if t < np.inf:
                px, py, pz = (ox + t * dx) / r, (oy + t * dy) / r, (oz + t * dz) / r
                inv = 1 / np.sqrt(px * px + py * py + pz * pz)
                t_out[i] = t
                geom[i] = 0
                prim[i] = 0
                u = np.arctan2(px, pz) / two_pi
                uv[i, 0] = u + 1 if u < 0 else u
                uv[i, 1] = np.arccos(min(max(py, -1), 1)) / pi
                normal[i, 0], normal[i, 1], normal[i, 2] = px * inv, py * inv, pz * inv
            else:
                t_out[i] = np.inf
                geom[i] = -1
                prim[i] = -1
                uv[i, 0] = uv[i, 1] = 0
                normal[i, 0] = normal[i, 1] = normal[i, 2] = 0


def available() -> bool:
    return numba is not None


def sphere_t(o, d, center, radius, out):
    _sphere_t(o, d, np.asarray(center, o.dtype), o.dtype.type(radius), out)


def sphere_hits(o, d, center, radius, outs):
    _sphere_hits(o, d, np.asarray(center, o.dtype), o.dtype.type(radius), *outs)


# ---- the torus: a closed-form quartic as a numba user writes it --------------------------
if numba is not None:
    @njit(cache=False)
    def _cubic_largest(a, b, c):
        """Largest real root of m³ + a m² + b m + c (Cardano / trigonometric, textbook)."""
        q = (a * a - 3 * b) / 9
        r = (2 * a * a * a - 9 * a * b + 27 * c) / 54
        if r * r < q * q * q:
            theta = np.arccos(r / np.sqrt(q * q * q))
            return -2 * np.sqrt(q) * np.cos((theta + 2 * np.pi) / 3) - a / 3
        aa = -np.sign(r) * np.cbrt(abs(r) + np.sqrt(r * r - q * q * q))
        bb = q / aa if aa != 0 else 0.0
        return aa + bb - a / 3

    @njit(parallel=True)
    def _torus_t(o, d, big, small, t_out):
        """Closest t > 0: textbook Ferrari on the raw quartic (no shift, no polishing)."""
        for i in prange(o.shape[0]):
            ox, oy, oz = o[i, 0], o[i, 1], o[i, 2]
            dx, dy, dz = d[i, 0], d[i, 1], d[i, 2]
            dl = np.sqrt(dx * dx + dy * dy + dz * dz)
            dx, dy, dz = dx / dl, dy / dl, dz / dl
            h = 2 * (dx * ox + dy * oy + dz * oz)
            ii = ox * ox + oy * oy + oz * oz + big * big - small * small
            j = 4 * big * big * (dx * dx + dz * dz)
            k = 8 * big * big * (dx * ox + dz * oz)
            l = 4 * big * big * (ox * ox + oz * oz)
            c3, c2, c1, c0 = 2 * h, h * h + 2 * ii - j, 2 * h * ii - k, ii * ii - l
            sh = c3 / 4
            p = c2 - 6 * sh * sh
            q = c1 - 2 * c2 * sh + 8 * sh ** 3
            rr = c0 - c1 * sh + c2 * sh * sh - 3 * sh ** 4
            m = max(_cubic_largest(p, p * p / 4 - rr, -q * q / 8), 0.0)
            s = np.sqrt(2 * m)
            u = p / 2 + m
            v = q / (2 * s) if s > 0 else np.sqrt(max(u * u - rr, 0.0))
            best = np.inf
            for bb, cc in ((s, u - v), (-s, u + v)):
                disc = bb * bb - 4 * cc
                if disc >= 0:
                    sq = np.sqrt(disc)
                    for y in ((-bb - sq) / 2, (-bb + sq) / 2):
                        t = (y - sh) / dl
                        if 0 < t < best:
                            best = t
            t_out[i] = best


def torus_t(o, d, major, minor, out):
    _torus_t(o, d, o.dtype.type(major), o.dtype.type(minor), out)
