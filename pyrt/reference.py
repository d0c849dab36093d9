"""A float64/extended-precision numpy reference for every primitive, written another way than
the kernels: the tests' oracle and the benchmarks' numpy baseline.

Where the kernels recentre the ray and use the half-coefficient quadratic, the reference
writes each quadric in a local frame and solves the textbook quadratic in ``np.longdouble``
(80-bit on x86-64: its 64-bit mantissa absorbs the cancellation of far origins); the box is
six face planes with point-in-rectangle tests instead of slabs; triangles use Möller–Trumbore
instead of the watertight shear test.

``crossings(scene, o, d)`` returns every crossing of every ray's whole line (no window) as flat
arrays; :func:`closest`, :func:`count` and :func:`occluded` apply a (tmin, tmax) window.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geometry import Geometry

LD = np.longdouble


@dataclass
class Crossings:
    ray: np.ndarray    # (K,) int64
    t: np.ndarray      # (K,) float64
    geom: np.ndarray   # (K,) int32
    part: np.ndarray   # (K,) int32
    normal: np.ndarray  # (K, 3) float64, world space, unit, outward


def _frame(axis: np.ndarray) -> np.ndarray:
    """Rows e1, e2, axis: an orthonormal frame whose third row is the unit axis."""
    a = axis / np.linalg.norm(axis)
    helper = np.eye(3)[np.argmin(np.abs(a))]
    e1 = np.cross(helper, a)
    e1 /= np.linalg.norm(e1)
    return np.stack([e1, np.cross(a, e1), a])


def _quadratic(a, b, c):
    """Both roots of a t² + b t + c = 0 (textbook formula, long double); NaN where none. With
    a = 0 (a cone's ray along a generator) the one root of b t + c = 0 and NaN."""
    disc = b * b - 4 * a * c
    ok = (disc > 0) & (a != 0)
    s = np.sqrt(np.where(ok, disc, 0))
    safe_a = np.where(a != 0, a, 1)
    r1 = np.where(ok, (-b - s) / (2 * safe_a), np.nan)
    r2 = np.where(ok, (-b + s) / (2 * safe_a), np.nan)
    linear = (a == 0) & (b != 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        r1 = np.where(linear, -c / np.where(linear, b, 1), r1)
    return r1, r2


def _nappe_root(lo, ld, a, b, c, radius, slope):
    """For rays whose direction lies inside a cone's angle (a < 0 in a t² + b t + c, the cone
    x² + y² = (r0 + k z)² in a frame whose z is the axis): the one root on the true nappe,
    where the signed radius r0 + k z is not negative. Such a line meets each nappe once (the
    pair is real, a double root through the apex, where rounding may make it complex), so the
    pair's member with the larger signed radius is taken and solved again on
    G(t) = (r0 + k z) − √(x² + y²), monotonic along the line, by bisection in long double
    across a bracket around it (another road than the quadratic, and one that a line through
    the apex does not make ill-conditioned)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.sqrt(np.maximum(b * b - 4 * a * c, 0))
        pair = np.stack([(-b - s) / (2 * a), (-b + s) / (2 * a)])
        rising = slope * ld[:, 2] > 0  # the signed radius grows with t: the larger root

        def g(t):
            q = lo + t[:, None] * ld
            return (radius + slope * q[:, 2]) - np.hypot(q[:, 0], q[:, 1])

        t0 = np.where(rising, pair[1], pair[0])
        width = 1e-6 * (np.abs(t0) + np.abs(pair[1] - pair[0]) + 1)
        lo_t, hi_t = t0 - width, t0 + width
        for _ in range(60):  # widen until G changes sign (it does: G is monotonic, unbounded)
            bad = np.isfinite(t0) & (np.sign(g(lo_t)) == np.sign(g(hi_t)))
            if not bad.any():
                break
            width = np.where(bad, 4 * width, width)
            lo_t, hi_t = t0 - width, t0 + width
        g_lo = g(lo_t)
        for _ in range(80):
            mid = (lo_t + hi_t) / 2
            g_mid = g(mid)
            same = np.sign(g_mid) == np.sign(g_lo)
            lo_t, g_lo = np.where(same, mid, lo_t), np.where(same, g_mid, g_lo)
            hi_t = np.where(same, hi_t, mid)
        return (lo_t + hi_t) / 2


def _emit(out, ray_idx, t, part, normal_obj):
    keep = np.isfinite(t)
    out.append((ray_idx[keep], t[keep], np.broadcast_to(part, t.shape)[keep],
                np.broadcast_to(normal_obj, (*t.shape, 3))[keep]))


def _quadric_body(o, d, frame, base, radius_at, slope, height, pointed=(False, False)):
    """x² + y² = (r0 + k z)² in the local frame at `base`; keep 0 <= z <= height. A ray inside
    the cone's angle keeps its true nappe's root alone (_nappe_root), not tested against a
    pointed end (pointed: base, cap), where it crosses at the apex."""
    lo = (o - base) @ frame.T
    ld = d @ frame.T
    r0, k = radius_at, slope
    a = ld[:, 0] ** 2 + ld[:, 1] ** 2 - (k * ld[:, 2]) ** 2
    b = 2 * (lo[:, 0] * ld[:, 0] + lo[:, 1] * ld[:, 1] - k * ld[:, 2] * (r0 + k * lo[:, 2]))
    c = lo[:, 0] ** 2 + lo[:, 1] ** 2 - (r0 + k * lo[:, 2]) ** 2
    roots = list(_quadratic(a, b, c))
    inside_angle = a < 0
    if inside_angle.any():
        nappe = _nappe_root(lo, ld, a, b, c, r0, k)
        roots = [np.where(inside_angle, nappe, roots[0]), np.where(inside_angle, np.nan, roots[1])]
    results = []
    for t in roots:
        p = lo + t[:, None] * ld
        above = (p[:, 2] >= 0) | (inside_angle & pointed[0])
        below = (p[:, 2] <= height) | (inside_angle & pointed[1])
        t = np.where(above & below, t, np.nan)
        rho = np.linalg.norm(p[:, :2], axis=1, keepdims=True)
        with np.errstate(divide="ignore", invalid="ignore"):
            radial = np.where(rho > 0, p[:, :2] / rho, 0)  # 0 at the apex: the axis normal
        n_local = np.concatenate([radial, np.full((len(t), 1), -k, dtype=LD)], axis=1)
        results.append((t, n_local @ frame))
    return lo, ld, results


def _caps(lo, ld, frame, radii, height):
    out = []
    for part, (z, r) in enumerate(((0.0, radii[0]), (height, radii[1])), start=1):
        if r <= 0:
            continue
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (z - lo[:, 2]) / ld[:, 2]
        p = lo + t[:, None] * ld
        ok = np.isfinite(t) & (p[:, 0] ** 2 + p[:, 1] ** 2 <= r * r)
        n = frame[2] * (-1 if part == 1 else 1)
        out.append((np.where(ok, t, np.nan), part, n))
    return out


def _torus(o, d, big, small):
    """The torus's crossings as (t, normal) pairs, one per root slot (NaN where none).

    Another road than kernels/torus.cl's Ferrari: the quartic's roots are the eigenvalues of
    its companion matrix (LAPACK, float64), each then polished by Newton steps on the
    polynomial in long double. The ray is first moved to its point nearest the centre and
    scaled by R + r, so the coefficients are O(1)."""
    s = big + small
    dl = np.sqrt(np.sum(d * d, axis=1))
    u = d / dl[:, None]
    t0 = -np.sum(o * u, axis=1)
    oc = (o + t0[:, None] * u) / s
    R, r = big / s, small / s
    H = 2 * np.sum(u * oc, axis=1)
    I = np.sum(oc * oc, axis=1) + R * R - r * r
    J = 4 * R * R * (u[:, 0] ** 2 + u[:, 2] ** 2)
    K = 8 * R * R * (u[:, 0] * oc[:, 0] + u[:, 2] * oc[:, 2])
    L = 4 * R * R * (oc[:, 0] ** 2 + oc[:, 2] ** 2)
    coeffs = np.stack([2 * H, H * H + 2 * I - J, 2 * H * I - K, I * I - L], axis=1)
    n = len(o)
    comp = np.zeros((n, 4, 4))
    comp[:, 0, :] = -coeffs.astype(np.float64)
    comp[:, 1, 0] = comp[:, 2, 1] = comp[:, 3, 2] = 1
    finite = np.all(np.isfinite(comp.reshape(n, -1)), axis=1)
    comp[~finite] = 0
    roots = np.linalg.eigvals(comp)
    out = []
    for j in range(4):
        z = roots[:, j]
        real = finite & (np.abs(z.imag) <= 1e-6 * (1 + np.abs(z.real)))
        x = z.real.astype(LD)
        for _ in range(4):
            f = (((x + coeffs[:, 0]) * x + coeffs[:, 1]) * x + coeffs[:, 2]) * x + coeffs[:, 3]
            fp = ((4 * x + 3 * coeffs[:, 0]) * x + 2 * coeffs[:, 1]) * x + coeffs[:, 2]
            x = np.where(fp != 0, x - f / np.where(fp != 0, fp, 1), x)
        q = oc + x[:, None] * u
        rho = np.sqrt(q[:, 0] ** 2 + q[:, 2] ** 2)
        g = (rho - R) ** 2 + q[:, 1] ** 2 - r * r
        # at a spindle torus's cusp g and h vanish together: a double root of the quartic,
        # where the steps above converge only linearly (~1e-9 short), but a simple root of g:
        # two steps on g there, each kept where it makes |g| smaller
        for _ in range(2):
            s_rho = q[:, 0] * u[:, 0] + q[:, 2] * u[:, 2]
            gp = 2 * ((rho - R) * np.where(rho > 0, s_rho / np.where(rho > 0, rho, 1), 0)
                      + q[:, 1] * u[:, 1])
            xn = np.where(gp != 0, x - g / np.where(gp != 0, gp, 1), x)
            qn = oc + xn[:, None] * u
            rn = np.sqrt(qn[:, 0] ** 2 + qn[:, 2] ** 2)
            gn = (rn - R) ** 2 + qn[:, 1] ** 2 - r * r
            better = np.abs(gn) < np.abs(g)
            x, q, rho, g = (np.where(better, xn, x), np.where(better[:, None], qn, q),
                            np.where(better, rn, rho), np.where(better, gn, g))
        h = (rho + R) ** 2 + q[:, 1] ** 2 - r * r
        keep = real & (np.abs(g) <= np.abs(h)) & (np.abs(g) < 1e-9)
        t = np.where(keep, (t0 + x * s) / dl, np.nan)
        pw = o + t[:, None] * d
        rw = np.sqrt(pw[:, 0] ** 2 + pw[:, 2] ** 2)
        k = np.where(rw > 0, big / np.where(rw > 0, rw, 1), 0)
        normal = np.stack([pw[:, 0] * (1 - k), pw[:, 1], pw[:, 2] * (1 - k)], axis=1)
        out.append((t, normal))
    # two eigenvalues polished onto the same root would count it twice: drop the later one
    for j in range(4):
        for i in range(j):
            same = np.abs(out[j][0] - out[i][0]) <= 1e-12 * (1 + np.abs(out[i][0]))
            out[j] = (np.where(same, np.nan, out[j][0]), out[j][1])
    return out


def _object_crossings(obj: Geometry, o: np.ndarray, d: np.ndarray):
    """(t, part, object-space normal) triples for one object, rays in object space (LD)."""
    p = obj.params
    n = len(o)
    idx = np.arange(n)
    out = []
    if obj.kind == "sphere":
        c, r = p["center"].astype(LD), LD(p["radius"])
        oc = o - c
        a = np.sum(d * d, axis=1)
        b = 2 * np.sum(d * oc, axis=1)
        cc = np.sum(oc * oc, axis=1) - r * r
        for t in _quadratic(a, b, cc):
            _emit(out, idx, t, 0, (o + t[:, None] * d - c) / r)
    elif obj.kind == "plane":
        nn = p["normal"].astype(LD)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (LD(p["distance"]) - o @ nn) / (d @ nn)
        _emit(out, idx, t, 0, nn)
    elif obj.kind == "box":
        lo, hi = p["lo"].astype(LD), p["hi"].astype(LD)
        for axis in range(3):
            others = [k for k in range(3) if k != axis]
            for side, plane in ((0, lo[axis]), (1, hi[axis])):
                with np.errstate(divide="ignore", invalid="ignore"):
                    t = (plane - o[:, axis]) / d[:, axis]
                q = o + t[:, None] * d
                inside = np.all([(q[:, k] >= lo[k]) & (q[:, k] <= hi[k]) for k in others], axis=0)
                normal = np.zeros(3, dtype=LD)
                normal[axis] = 1 if side else -1
                _emit(out, idx, np.where(inside & np.isfinite(t), t, np.nan), 2 * axis + side,
                      normal)
    elif obj.kind in ("cylinder", "cone"):
        base, cap = p["base"].astype(np.float64), p["cap"].astype(np.float64)
        height = float(np.linalg.norm(cap - base))
        frame = _frame(cap - base).astype(LD)
        if obj.kind == "cylinder":
            radii = (p["radius"], p["radius"])
        else:
            radii = (p["base_radius"], p["cap_radius"])
        k = (LD(radii[1]) - LD(radii[0])) / LD(height)
        lo, ld, body = _quadric_body(o, d, frame, base.astype(LD), LD(radii[0]), k, LD(height),
                                     (radii[0] == 0, radii[1] == 0))
        for t, normal in body:
            _emit(out, idx, t, 0, normal)
        if not p["open"]:
            for t, part, normal in _caps(lo, ld, frame, radii, LD(height)):
                _emit(out, idx, t, part, normal)
    elif obj.kind == "torus":
        for t, normal in _torus(o, d, LD(p["major_radius"]), LD(p["minor_radius"])):
            _emit(out, idx, t, 0, normal)
    elif obj.kind in ("infinite_cylinder", "infinite_cone"):
        # in a frame whose z is the axis: x² + y² = r², or x² + y² = tan²θ·z² with z > 0
        origin = p["point"] if obj.kind == "infinite_cylinder" else p["apex"]
        frame = _frame(p["axis"].astype(LD))  # the axis's own direction, to long double
        lo, ld = (o - origin.astype(LD)) @ frame.T, d @ frame.T
        if obj.kind == "infinite_cylinder":
            r = LD(p["radius"])
            a = ld[:, 0] ** 2 + ld[:, 1] ** 2
            b = 2 * (lo[:, 0] * ld[:, 0] + lo[:, 1] * ld[:, 1])
            c = lo[:, 0] ** 2 + lo[:, 1] ** 2 - r * r
        else:
            k = np.tan(np.radians(LD(p["half_angle_deg"]))) ** 2  # to long double's digits
            a = ld[:, 0] ** 2 + ld[:, 1] ** 2 - k * ld[:, 2] ** 2
            b = 2 * (lo[:, 0] * ld[:, 0] + lo[:, 1] * ld[:, 1] - k * lo[:, 2] * ld[:, 2])
            c = lo[:, 0] ** 2 + lo[:, 1] ** 2 - k * lo[:, 2] ** 2
        roots = list(_quadratic(a, b, c))
        inside_angle = (a < 0) if obj.kind == "infinite_cone" else np.zeros(len(a), bool)
        if inside_angle.any():  # the one root on the nappe z > 0 (radius tanθ·z, see above)
            nappe = _nappe_root(lo, ld, a, b, c, LD(0), np.sqrt(k))
            roots = [np.where(inside_angle, np.nan, r) for r in roots]
        with np.errstate(divide="ignore", invalid="ignore"):
            for t in roots:
                # Newton on the implicit function at the root (long double): the quadratic's
                # coefficients lose digits for rays nearly parallel to the surface
                for _ in range(3):
                    q = lo + t[:, None] * ld
                    if obj.kind == "infinite_cylinder":
                        f = q[:, 0] ** 2 + q[:, 1] ** 2 - r * r
                        g = 2 * (q[:, 0] * ld[:, 0] + q[:, 1] * ld[:, 1])
                    else:
                        f = q[:, 0] ** 2 + q[:, 1] ** 2 - k * q[:, 2] ** 2
                        g = 2 * (q[:, 0] * ld[:, 0] + q[:, 1] * ld[:, 1] - k * q[:, 2] * ld[:, 2])
                    step = f / g
                    t = np.where(np.isfinite(step), t - step, t)
                q = lo + t[:, None] * ld
                if obj.kind == "infinite_cylinder":
                    n_local = np.stack([q[:, 0], q[:, 1], np.zeros_like(q[:, 0])], axis=1)
                else:  # outward: the gradient of tan²θ·z² − x² − y²'s negative
                    t = np.where(q[:, 2] > 0, t, np.nan)
                    n_local = np.stack([q[:, 0], q[:, 1], -k * q[:, 2]], axis=1)
                _emit(out, idx, t, 0, n_local @ frame)
            if inside_angle.any():
                t = np.where(inside_angle, nappe, np.nan)
                q = lo + t[:, None] * ld
                n_local = np.stack([q[:, 0], q[:, 1], -k * q[:, 2]], axis=1)
                # at the apex (or rounded past it): the axis, outward
                n_local = np.where((q[:, 2] > 0)[:, None], n_local, [LD(0), LD(0), LD(-1)])
                _emit(out, idx, t, 0, n_local @ frame)
    elif obj.kind == "disc":
        c, nn = p["center"].astype(LD), p["normal"].astype(LD)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ((c - o) @ nn) / (d @ nn)
        q = o + t[:, None] * d - c
        rho2 = np.sum(q * q, axis=1)
        ok = np.isfinite(t) & (rho2 <= LD(p["radius"]) ** 2) & (rho2 >= LD(p["hole_radius"]) ** 2)
        _emit(out, idx, np.where(ok, t, np.nan), 0, nn)
    else:  # triangle, mesh: Möller–Trumbore per face
        verts = p["vertices"].astype(LD)
        for f, (i0, i1, i2) in enumerate(p["faces"]):
            a, b, c = verts[i0], verts[i1], verts[i2]
            e1, e2 = b - a, c - a
            pv = np.cross(d, e2)
            det = pv @ e1
            with np.errstate(divide="ignore", invalid="ignore"):
                inv = 1 / det
                tv = o - a
                u = np.sum(tv * pv, axis=1) * inv
                qv = np.cross(tv, e1)
                v = np.sum(d * qv, axis=1) * inv
                t = (qv @ e2) * inv
            ok = (det != 0) & (u >= 0) & (v >= 0) & (u + v <= 1)
            _emit(out, idx, np.where(ok, t, np.nan), f, np.cross(e1, e2))
    return out


def crossings(objects: tuple[Geometry, ...], origins, directions) -> Crossings:
    """Every crossing of every ray's line with every object (world space in and out)."""
    o_w = np.asarray(origins, dtype=np.float64).reshape(-1, 3)
    d_w = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
    valid = np.all(np.isfinite(o_w), axis=1) & np.all(np.isfinite(d_w), axis=1) & \
        np.any(d_w != 0, axis=1)
    rays, ts, geoms, parts, normals = [], [], [], [], []
    for k, obj in enumerate(objects):
        if obj.transform is not None:
            inv = np.linalg.inv(obj.transform)
            o = (o_w.astype(LD) @ inv[:3, :3].T.astype(LD)) + inv[:3, 3].astype(LD)
            d = d_w.astype(LD) @ inv[:3, :3].T.astype(LD)
            to_world = inv[:3, :3].T  # world_from_object's inverse transpose
        else:
            o, d, to_world = o_w.astype(LD), d_w.astype(LD), np.eye(3)
        with np.errstate(all="ignore"):  # NaN marks 'no crossing' throughout
            found = _object_crossings(obj, o, d)
        for ray_idx, t, part, n_obj in found:
            n = np.asarray(n_obj, dtype=np.float64) @ to_world.T
            n /= np.linalg.norm(n, axis=1, keepdims=True)
            rays.append(ray_idx)
            ts.append(np.asarray(t, dtype=np.float64))
            geoms.append(np.full(len(t), k, np.int32))
            parts.append(np.asarray(part, np.int32))
            normals.append(n)
    if not rays:
        return Crossings(np.zeros(0, np.int64), np.zeros(0), np.zeros(0, np.int32),
                         np.zeros(0, np.int32), np.zeros((0, 3)))
    c = Crossings(np.concatenate(rays).astype(np.int64), np.concatenate(ts),
                  np.concatenate(geoms), np.concatenate(parts), np.concatenate(normals))
    keep = valid[c.ray]
    return Crossings(c.ray[keep], c.t[keep], c.geom[keep], c.part[keep], c.normal[keep])


def in_window(c: Crossings, n: int, tmin=0.0, tmax=np.inf) -> np.ndarray:
    lo = np.broadcast_to(np.asarray(tmin, np.float64).reshape(-1), (n,))[c.ray]
    hi = np.broadcast_to(np.asarray(tmax, np.float64).reshape(-1), (n,))[c.ray]
    return (c.t > lo) & (c.t < hi)


def closest(c: Crossings, n: int, tmin=0.0, tmax=np.inf):
    """(t, geometry id, part, normal) of the nearest crossing per ray in (tmin, tmax)."""
    w = in_window(c, n, tmin, tmax)
    t = np.full(n, np.inf)
    geom = np.full(n, -1, np.int32)
    part = np.full(n, -1, np.int32)
    normal = np.zeros((n, 3))
    order = np.lexsort((-c.t[w], c.ray[w]))  # per ray, descending t: the last write wins
    r = c.ray[w][order]
    t[r] = c.t[w][order]
    geom[r] = c.geom[w][order]
    part[r] = c.part[w][order]
    normal[r] = c.normal[w][order]
    return t, geom, part, normal


def count(c: Crossings, n: int, tmin=0.0, tmax=np.inf) -> np.ndarray:
    return np.bincount(c.ray[in_window(c, n, tmin, tmax)], minlength=n).astype(np.int32)


def stable_rays(objects: tuple[Geometry, ...], origins, directions, rel: float,
                same_count: bool = False):
    """(mask, closest) where mask marks the rays whose hit/miss, object and part stay the same
    when the direction is nudged by ``rel`` (relative) four ways: the rays not within ``rel``
    of grazing an edge or silhouette. With ``same_count`` the number of crossings ahead
    (t > 0) must stay the same too, which also leaves out rays that graze a surface beyond
    their first crossing, or before it on the same object (a torus's tube).
    ``closest`` is :func:`closest` of the unperturbed rays."""
    o = np.asarray(origins, dtype=np.float64).reshape(-1, 3)
    d = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
    n = len(o)
    c0 = crossings(objects, o, d)
    base = closest(c0, n)
    n0 = count(c0, n)
    e1 = np.cross(d, [0.3, 0.5, 0.7])
    e1 /= np.linalg.norm(e1, axis=1)[:, None]
    e2 = np.cross(d / np.linalg.norm(d, axis=1)[:, None], e1)
    ok = np.ones(n, bool)
    step = np.linalg.norm(d, axis=1)[:, None] * rel
    for e in (e1, -e1, e2, -e2):
        ce = crossings(objects, o, d + step * e)
        _, g, p, _ = closest(ce, n)
        ok &= (g == base[1]) & (p == base[2])
        if same_count:
            ok &= count(ce, n) == n0
    return ok, base
