/* common/math.h: lane-wise arithmetic: 3-vectors, loads, the accurate dot product, atan2.
 *
 * Everything here works on realv (one ray per lane, see real.h); values shared by all lanes
 * (an object's parameters) are plain reals, which OpenCL C broadcasts in mixed arithmetic.
 */
#ifndef PYRT_MATH_H
#define PYRT_MATH_H

#include "common/real.h"

/* ---- elementary functions without library calls ----------------------------------------- */
/* PoCL's CPU driver calls its built-ins (fabs, fmin, sqrt, ...) out of line, and a call
 * clobbers every vector register, so each one spills the lanes' live state: in lane code these
 * are written with bit operations, comparisons and clang's scalar __builtin_sqrt per lane
 * (which LLVM merges into one vector square root). All are exact, as the built-ins. */
#if PYRT_REAL_DOUBLE
#define PYRT_SIGN_BIT ((PYRT_MASK_T)0x8000000000000000UL)
#define PYRT_EXP_BITS ((PYRT_MASK_T)0x7ff0000000000000L)
#define pyrt_sqrt1(x) __builtin_sqrt(x)
#define pyrt_fma1(a, b, c) __builtin_fma(a, b, c)
#else
#define PYRT_SIGN_BIT ((PYRT_MASK_T)0x80000000U)
#define PYRT_EXP_BITS ((PYRT_MASK_T)0x7f800000)
#define pyrt_sqrt1(x) __builtin_sqrtf(x)
#define pyrt_fma1(a, b, c) __builtin_fmaf(a, b, c)
#endif

/* One ray a work-item on a CPU (the single-ray walks of scattered rays): the same clang
 * builtins, inlined, in place of OpenCL's sqrt and fma, which PoCL calls out of line there too
 * (random rays at an icosphere of 82k faces, AVX2 host: +2-6 % in three alternations; at 1.3M
 * faces within the noise). GPU compilers (no x86-64 or AArch64 target) keep the built-ins. */
#if PYRT_LANES == 1 && defined(__clang__) && (defined(__x86_64__) || defined(__aarch64__))
#define PYRT_INLINE_SCALAR 1
#else
#define PYRT_INLINE_SCALAR 0
#endif
#if PYRT_REAL_DOUBLE || PYRT_HAS_FP64
#define pyrt_sqrt1_w(x) __builtin_sqrt(x)
#define pyrt_fma1_w(a, b, c) __builtin_fma(a, b, c)
#else
#define pyrt_sqrt1_w(x) __builtin_sqrtf(x)
#define pyrt_fma1_w(a, b, c) __builtin_fmaf(a, b, c)
#endif

PYRT_FN realv pyrt_sqrt(realv x)
{
#if PYRT_INLINE_SCALAR
    return pyrt_sqrt1(x);
#elif PYRT_LANES == 1
    return sqrt(x);
#else
    realv r;
    PYRT_FOR_LANES(l) r[l] = pyrt_sqrt1(x[l]);
    return r;
#endif
}
PYRT_FN realv pyrt_fabs(realv x) { return pyrt_from_bits(pyrt_bits(x) & ~PYRT_SIGN_BIT); }
PYRT_FN maskv pyrt_signbit(realv x) { return pyrt_bits(x) < 0; }
/* |a| with b's sign */
PYRT_FN realv pyrt_copysign(realv a, realv b)
{
    return pyrt_from_bits((pyrt_bits(a) & ~PYRT_SIGN_BIT) | (pyrt_bits(b) & PYRT_SIGN_BIT));
}
PYRT_FN maskv pyrt_isfinite(realv x) { return (pyrt_bits(x) & PYRT_EXP_BITS) != PYRT_EXP_BITS; }
/* min and max of two non-NaN numbers (with a NaN, the second argument) */
PYRT_FN realv pyrt_min(realv a, realv b) { return a < b ? a : b; }
PYRT_FN realv pyrt_max(realv a, realv b) { return a > b ? a : b; }

/* ---- 3-vectors -------------------------------------------------------------------------- */
typedef struct {
    realv x, y, z;
} vec3;

typedef struct {
    realv u, v;
} vec2;

PYRT_FN vec3 v3(realv x, realv y, realv z)
{
    vec3 r;
    r.x = x;
    r.y = y;
    r.z = z;
    return r;
}
PYRT_FN vec2 v2(realv u, realv v)
{
    vec2 r;
    r.u = u;
    r.v = v;
    return r;
}
PYRT_FN vec3 v3_zero(void) { return v3((realv)R(0.0), (realv)R(0.0), (realv)R(0.0)); }
PYRT_FN vec3 v3_add(vec3 a, vec3 b) { return v3(a.x + b.x, a.y + b.y, a.z + b.z); }
PYRT_FN vec3 v3_sub(vec3 a, vec3 b) { return v3(a.x - b.x, a.y - b.y, a.z - b.z); }
PYRT_FN vec3 v3_neg(vec3 a) { return v3(-a.x, -a.y, -a.z); }
PYRT_FN vec3 v3_scale(vec3 a, realv s) { return v3(a.x * s, a.y * s, a.z * s); }
/* a + s·b */
PYRT_FN vec3 v3_madd(vec3 a, realv s, vec3 b)
{
    return v3(a.x + s * b.x, a.y + s * b.y, a.z + s * b.z);
}
PYRT_FN realv v3_dot(vec3 a, vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
PYRT_FN vec3 v3_cross(vec3 a, vec3 b)
{
    return v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
PYRT_FN realv v3_length(vec3 v) { return pyrt_sqrt(v3_dot(v, v)); }
/* v / |v|; the zero vector stays zero. */
PYRT_FN vec3 v3_normalize(vec3 v)
{
    realv len = v3_length(v);
    realv inv = len > R(0.0) ? R(1.0) / len : (realv)R(1.0);
    return v3_scale(v, inv);
}
PYRT_FN vec3 v3_select(maskv c, vec3 a, vec3 b)
{
    return v3(c ? a.x : b.x, c ? a.y : b.y, c ? a.z : b.z);
}
/* Component k (0, 1, 2; per lane) of v, for code that picks an axis. */
PYRT_FN realv v3_comp(vec3 v, idxv k) { return k == 0 ? v.x : (k == 1 ? v.y : v.z); }

/* The 3 reals at p, the same in every lane. */
PYRT_FN vec3 v3_uniform(__global const real *p)
{
    return v3((realv)p[0], (realv)p[1], (realv)p[2]);
}

/* Object records are stored in `wide` (real.h): a float32 build on an fp64 device then
 * intersects exactly the geometry the user gave (in float64), not a rounded copy of it. */
PYRT_FN vec3 v3_rec(__global const wide *p)
{
    return v3((realv)(real)p[0], (realv)(real)p[1], (realv)(real)p[2]);
}

/* ---- per-lane loads and stores --------------------------------------------------------- */
/* base[index] in each lane (a gather; one load when PYRT_LANES is 1), for the three element
 * types a lane carries. */
#if PYRT_LANES == 1
#define PYRT_DEFINE_GATHER(name, V, E)                                                     \
    PYRT_FN V name(__global const E *base, idxv index) { return base[index]; }
#else
#define PYRT_DEFINE_GATHER(name, V, E)                                                     \
    PYRT_FN V name(__global const E *base, idxv index)                                      \
    {                                                                                      \
        V r;                                                                               \
        PYRT_FOR_LANES(l) r[l] = base[index[l]];                                           \
        return r;                                                                          \
    }
#endif
PYRT_DEFINE_GATHER(pyrt_gather, realv, real)
PYRT_DEFINE_GATHER(pyrt_gather_int, idxv, int)
PYRT_DEFINE_GATHER(pyrt_gather_wide, widev, wide)
#undef PYRT_DEFINE_GATHER

PYRT_FN vec3 v3_gather(__global const real *base, idxv index)
{
    return v3(pyrt_gather(base, index), pyrt_gather(base + 1, index), pyrt_gather(base + 2, index));
}

/* ---- wide 3-vectors: the float32 build's double steps (see real.h) -------------------- */
typedef struct {
    widev x, y, z;
} wvec3;

PYRT_FN wvec3 w3(widev x, widev y, widev z)
{
    wvec3 r;
    r.x = x;
    r.y = y;
    r.z = z;
    return r;
}
PYRT_FN wvec3 w3_of(vec3 v) { return w3(pyrt_widen(v.x), pyrt_widen(v.y), pyrt_widen(v.z)); }
PYRT_FN vec3 v3_of(wvec3 v) { return v3(pyrt_narrow(v.x), pyrt_narrow(v.y), pyrt_narrow(v.z)); }
PYRT_FN widev pyrt_sqrt_w(widev x)
{
#if PYRT_INLINE_SCALAR
    return pyrt_sqrt1_w(x);
#elif PYRT_LANES == 1
    return sqrt(x);
#else
    widev r;
    PYRT_FOR_LANES(l) r[l] = pyrt_sqrt1_w(x[l]);
    return r;
#endif
}
PYRT_FN wvec3 w3_sub(wvec3 a, wvec3 b) { return w3(a.x - b.x, a.y - b.y, a.z - b.z); }
/* a + s·b */
PYRT_FN wvec3 w3_madd(wvec3 a, widev s, wvec3 b)
{
    return w3(a.x + s * b.x, a.y + s * b.y, a.z + s * b.z);
}
PYRT_FN widev w3_dot(wvec3 a, wvec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
PYRT_FN wvec3 w3_scale(wvec3 a, widev s) { return w3(a.x * s, a.y * s, a.z * s); }
PYRT_FN wvec3 w3_cross(wvec3 a, wvec3 b)
{
    return w3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
PYRT_FN wvec3 w3_rec(__global const wide *p) { return w3((widev)p[0], (widev)p[1], (widev)p[2]); }
PYRT_FN wvec3 w3_gather(__global const wide *base, idxv index)
{
    return w3(pyrt_gather_wide(base, index), pyrt_gather_wide(base + 1, index),
              pyrt_gather_wide(base + 2, index));
}

/* a·b + c with one rounding, in real (lane by lane, see above). */
PYRT_FN realv pyrt_fma(realv a, realv b, realv c)
{
#if PYRT_INLINE_SCALAR
    return pyrt_fma1(a, b, c);
#elif PYRT_LANES == 1
    return fma(a, b, c);
#else
    realv r;
    PYRT_FOR_LANES(l) r[l] = pyrt_fma1(a[l], b[l], c[l]);
    return r;
#endif
}

/* The same in wide. */
PYRT_FN widev pyrt_fma_w(widev a, widev b, widev c)
{
#if PYRT_INLINE_SCALAR
    return pyrt_fma1_w(a, b, c);
#elif PYRT_LANES == 1
    return fma(a, b, c);
#else
    widev r;
    PYRT_FOR_LANES(l) r[l] = pyrt_fma1_w(a[l], b[l], c[l]);
    return r;
#endif
}

/* a·b with a relative error of a few units of `real` even when the sum cancels (the
 * float32 build widens; the float64 build uses Ogita-Rump-Oishi's compensated dot product,
 * error-free products by fma and error-free sums). Used where 1/cos amplifies rounding:
 * planes and discs met at grazing angles. */
PYRT_FN widev pyrt_dot_accurate(wvec3 a, wvec3 b)
{
#if PYRT_WIDE_IS_WIDER
    return w3_dot(a, b);
#else
    widev p1 = a.x * b.x, p2 = a.y * b.y, p3 = a.z * b.z;
    widev e1 = pyrt_fma_w(a.x, b.x, -p1), e2 = pyrt_fma_w(a.y, b.y, -p2);
    widev e3 = pyrt_fma_w(a.z, b.z, -p3);
    widev s = p1 + p2;
    widev z = s - p1;
    widev err = (p1 - (s - z)) + (p2 - z);
    widev s2 = s + p3;
    z = s2 - s;
    err += (s - (s2 - z)) + (p3 - z);
    return s2 + (err + (e1 + e2 + e3));
#endif
}

/* ---- atan2 --------------------------------------------------------------------------- */
/* Reduction: a = min/max of |y|, |x| in [0, 1]; above tan(π/8), atan(a) = π/4 + atan(b) with
 * b = (a − 1)/(a + 1), so |b| ≤ tan(π/8) and atan(b) = b + b·s·P(s), s = b². P's coefficients
 * are a least-squares fit of (atan(b) − b)/(b·s) at Chebyshev nodes (mpmath, 50 digits):
 * < 1 ulp on the reduced range. Lane-wise, with no library call. */
PYRT_FN realv pyrt_atan_reduced(realv b)
{
    realv s = b * b;
#if PYRT_REAL_DOUBLE
    realv p = (realv)R(-0.019202529268412281);
    p = p * s + R(0.039253696320618563);
    p = p * s + R(-0.050862548858231431);
    p = p * s + R(0.05858311810501153);
    p = p * s + R(-0.066645313698050088);
    p = p * s + R(0.076921846993717773);
    p = p * s + R(-0.090909046476956795);
    p = p * s + R(0.11111111017100327);
    p = p * s + R(-0.14285714284691381);
    p = p * s + R(0.19999999999995651);
    p = p * s + R(-0.3333333333333333);
#else
    realv p = (realv)R(-0.0645937627745962);
    p = p * s + R(0.10746298434090443);
    p = p * s + R(-0.1426423255302208);
    p = p * s + R(0.19999550075913806);
    p = p * s + R(-0.33333331813419262);
#endif
    return b + b * s * p;
}

/* atan2(y, x) in [−π, π], with atan2(±0, x) = ±0 or ±π as the C library gives. */
PYRT_FN realv pyrt_atan2(realv y, realv x)
{
    realv ax = pyrt_fabs(x), ay = pyrt_fabs(y);
    realv hi = pyrt_max(ax, ay), lo = pyrt_min(ax, ay);
    /* a = lo/hi; above tan(π/8) the reduced b = (a − 1)/(a + 1) = (lo − hi)/(lo + hi): one
     * division either way */
    maskv big = lo > R(0.41421356237309504) * hi;
    realv num = big ? lo - hi : lo, den = big ? lo + hi : hi;
    realv b = hi > R(0.0) ? num / den : (realv)R(0.0);
    realv r = pyrt_atan_reduced(b) + (big ? (realv)(R(0.25) * PYRT_PI) : (realv)R(0.0));
    r = ay > ax ? R(0.5) * PYRT_PI - r : r;
    r = pyrt_signbit(x) ? PYRT_PI - r : r;
    return pyrt_copysign(r, y);
}

/* acos(c) for c in [−1, 1], as atan2(√((1 − c)(1 + c)), c): no cancellation near ±1. */
PYRT_FN realv pyrt_acos(realv c)
{
    c = pyrt_min(pyrt_max(c, (realv)R(-1.0)), (realv)R(1.0));
    return pyrt_atan2(pyrt_sqrt((R(1.0) - c) * (R(1.0) + c)), c);
}

#endif /* PYRT_MATH_H */
