/* common/ray.h: the rays every intersection routine takes (one per lane).
 *
 * A ray is P(t) = o + t·d with d of any non-zero length, so t is measured in units of |d|
 * (the convention of Open3D, Embree and POV-Ray's object space). A hit counts when
 * t_min < t < t_max, with comparisons that a NaN t never passes.
 */
#ifndef PYRT_RAY_H
#define PYRT_RAY_H

#include "common/dd.h"
#include "common/vec.h"

typedef struct {
    vec3 o;
    vec3 d;
    realv t_min;
    realv t_max;
} pyrt_ray;

/* A NaN t, or one outside the open window, is rejected. */
PYRT_FN maskv pyrt_t_in_window(realv t, realv t_min, realv t_max)
{
    return t > t_min && t < t_max;
}

/* A ray with a non-finite component or a zero direction can hit nothing. In floating-point
 * compares, not integer bit tests (six of them on 64-bit masks cost the float64 build about
 * 100 AVX2 instructions a packet of 8): x − x is 0 for finite x and NaN for ±∞ and NaN, and a
 * sum of magnitudes is 0 only where each is (no underflow from adding non-negative numbers). */
PYRT_FN maskv pyrt_ray_valid(pyrt_ray r)
{
    realv nan_if_not_finite = ((r.o.x - r.o.x) + (r.o.y - r.o.y)) + ((r.o.z - r.o.z) +
                              (r.d.x - r.d.x)) + ((r.d.y - r.d.y) + (r.d.z - r.d.z));
    realv d_size = pyrt_fabs(r.d.x) + pyrt_fabs(r.d.y) + pyrt_fabs(r.d.z);
    return nan_if_not_finite == R(0.0) && d_size > R(0.0);
}

/* The ray in an object's frame, moved along itself next to the object's reference point c:
 * o = (o_obj + t0·d_obj) − c. Quadrics solved from there have coefficients of the object's
 * size, so a far origin costs no digits to cancellation; t = t0 + t_local. The wide copies
 * (ow, dw) are the same ray before rounding to `real`, for the planar shapes' dot products. */
typedef struct {
    vec3 o;
    vec3 d;
    wvec3 ow;
    wvec3 dw;
    wvec3 ow_lo, dw_lo; /* what rounding ow and dw left out (pyrt_local_split; otherwise 0) */
    realv t0; /* a real, so that t0 + t_local rounds once, in real */
} pyrt_local_ray;

/* A mask that is `b` in every lane. */
#define PYRT_MASK(b) ((maskv)((b) ? -1 : 0))

/* The world ray (ow, dw) in frame f; xf: apply f's transform; rc (per lane): move next to
 * f.c. Without rc the shift is t0 = 0 and c = 0, which leaves the ray exactly as it was. */
PYRT_FN pyrt_local_ray pyrt_local(wvec3 ow, wvec3 dw, pyrt_frame f, bool xf, maskv rc)
{
    if (xf) {
        ow = pyrt_xform_point_w(f, ow);
        dw = pyrt_xform_dir_w(f, dw);
    }
    pyrt_local_ray lr;
    vec3 o = v3_of(ow), d = v3_of(dw);
    /* without rc, c·0 = 0 exactly (the mask cannot select wide lanes in a float32 build) */
    wvec3 c = w3_scale(f.c, pyrt_widen(rc ? (realv)R(1.0) : (realv)R(0.0)));
    /* any t0 will do (the shift is exact in wide); the nearest point keeps o small; the same
     * t0 as pyrt_local_real's, bit for bit (the surface stage redoes this one) */
    realv t0 = rc ? v3_dot(v3_sub(v3_of(c), o), d) * (R(1.0) / v3_dot(d, d)) : (realv)R(0.0);
    lr.t0 = t0;
    lr.ow = w3_sub(w3_madd(ow, pyrt_widen(t0), dw), c);
    lr.dw = dw;
    lr.ow_lo = lr.dw_lo = w3((widev)0.0, (widev)0.0, (widev)0.0);
    lr.o = v3_of(lr.ow);
    lr.d = d;
    return lr;
}

/* pyrt_local with no transform, moving next to f.c, in real: for the shapes that read only the
 * rounded local ray (lr.o, lr.d), and cheaper than wide in a float32 build. o − c is split
 * exactly into hi + lo (two-sum) and hi + t0·d rounded once (fma), so the local origin is
 * within about a unit of its own size of the exact one, as from wide. lr.ow, lr.dw: the ray
 * as given (not shifted). */
PYRT_FN pyrt_local_ray pyrt_local_real(wvec3 ow, wvec3 dw, pyrt_frame f)
{
    pyrt_local_ray lr;
    vec3 o = v3_of(ow), d = v3_of(dw), c = v3_of(f.c);
    vec3 hi = v3_sub(o, c);
    vec3 back = v3_sub(hi, o);
    vec3 lo = v3_sub(v3_sub(o, v3_sub(hi, back)), v3_add(c, back));
    /* any t0 will do (the shift is exact up to the one rounding); the nearest point keeps o
     * small; 1/|d|² is shared with the quadratic's a = d·d */
    realv t0 = -v3_dot(hi, d) * (R(1.0) / v3_dot(d, d));
    lr.t0 = t0;
    lr.o = v3_add(v3(pyrt_fma(t0, d.x, hi.x), pyrt_fma(t0, d.y, hi.y), pyrt_fma(t0, d.z, hi.z)),
                  lo);
    lr.d = d;
    lr.ow = ow;
    lr.dw = dw;
    lr.ow_lo = lr.dw_lo = w3((widev)0.0, (widev)0.0, (widev)0.0);
    return lr;
}

/* pyrt_local with no transform and no shift, for a ray of reals (ow, dw): the same ray,
 * without a round trip through wide arithmetic (16 lanes of doubles are 4 AVX2 registers a
 * value). */
PYRT_FN pyrt_local_ray pyrt_local_as_is(wvec3 ow, wvec3 dw)
{
    pyrt_local_ray lr;
    lr.o = v3_of(ow);
    lr.d = v3_of(dw);
    lr.ow = ow;
    lr.dw = dw;
    lr.ow_lo = lr.dw_lo = w3((widev)0.0, (widev)0.0, (widev)0.0);
    lr.t0 = (realv)R(0.0);
    return lr;
}

/* pyrt_local with no shift and, with xf, the transformed ray as double-doubles (common/dd.h):
 * lr.ow + lr.ow_lo and lr.dw + lr.dw_lo are f's map of the world ray to about twice wide's
 * digits, for the float64 build's infinite cone (infinite.cl). */
PYRT_FN pyrt_local_ray pyrt_local_split(wvec3 ow, wvec3 dw, pyrt_frame f, bool xf)
{
    pyrt_local_ray lr = pyrt_local(ow, dw, f, false, PYRT_MASK(false));
    if (xf) {
        widev zero = (widev)0.0;
        pyrt_dd ox = dd_affine_row(f.r0, ow, f.t.x), oy = dd_affine_row(f.r1, ow, f.t.y),
                oz = dd_affine_row(f.r2, ow, f.t.z);
        pyrt_dd dx = dd_affine_row(f.r0, dw, zero), dy = dd_affine_row(f.r1, dw, zero),
                dz = dd_affine_row(f.r2, dw, zero);
        lr.ow = w3(ox.hi, oy.hi, oz.hi);
        lr.ow_lo = w3(ox.lo, oy.lo, oz.lo);
        lr.dw = w3(dx.hi, dy.hi, dz.hi);
        lr.dw_lo = w3(dx.lo, dy.lo, dz.lo);
        lr.o = v3_of(lr.ow);
        lr.d = v3_of(lr.dw);
    }
    return lr;
}

/* The world t of a local t: one correctly rounded sum of two reals. */
PYRT_FN realv pyrt_world_t(pyrt_local_ray lr, realv t_local) { return lr.t0 + t_local; }

#endif /* PYRT_RAY_H */
