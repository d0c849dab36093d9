/* common/real.h: the one place that names float or double, and the SIMD lanes.
 *
 * Every pyrt kernel is written once in terms of `real` (one number) and `realv` (PYRT_LANES
 * numbers, one per ray). The host chooses the precision with -D PYRT_REAL_DOUBLE=0|1 and the
 * lanes with -D PYRT_LANES=1|2|4|8|16, so both are part of every program cache key.
 *
 * Why explicit lanes: PoCL's CPU driver can spread work-items over SIMD lanes only through
 * LLVM's loop vectoriser, which gives up on any short vector that LLVM's SLP vectoriser has
 * already formed from x, y, z arithmetic (measured here: the sphere kernel ran 20 Mrays/s
 * scalar). A work-item that carries 16 rays in float16 registers is vectorised by
 * construction. GPUs run one ray per work-item (PYRT_LANES=1), where realv is just real.
 *
 * Literals in geometry code are written R(0.5): in a float32 build a bare 0.5 is a double
 * and would silently promote the arithmetic around it (or fail on devices without fp64).
 * FP_CONTRACT is off: error bounds in the kernels assume one rounding per operation, and
 * fused multiply-adds are used only where a routine asks for fma() explicitly.
 */
#ifndef PYRT_REAL_H
#define PYRT_REAL_H

#pragma OPENCL FP_CONTRACT OFF

/* PoCL compiles with `inline` defined away; static keeps helpers private to the program. */
#if defined(__clang__)
#define PYRT_FN static inline __attribute__((always_inline))
/* Without AVX-512, clang warns that a vector wider than the SIMD registers changes the ABI of
 * the function it is passed to: harmless here (every helper is inlined, nothing leaves the
 * program), but PoCL turns the warnings into build logs that PyOpenCL reports as
 * CompilerWarning; `-Wno-psabi` is not a build option that PoCL accepts. */
#pragma clang diagnostic ignored "-Wpsabi"
#else
#define PYRT_FN static inline
#endif

/* A hint to start loading the cache line at p: clang's builtin where the compiler has it
 * (PoCL's), nothing elsewhere (a GPU driver's OpenCL compiler need not know it). */
#if defined(__has_builtin)
#if __has_builtin(__builtin_prefetch)
#define PYRT_PREFETCH(p) __builtin_prefetch(p)
#endif
#endif
#ifndef PYRT_PREFETCH
#define PYRT_PREFETCH(p) ((void)(p))
#endif

#ifndef PYRT_REAL_DOUBLE
#error "build pyrt kernels with -D PYRT_REAL_DOUBLE=0 or -D PYRT_REAL_DOUBLE=1"
#endif

#if PYRT_REAL_DOUBLE
#if __OPENCL_C_VERSION__ < 120
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#endif
typedef double real;
#define REAL_EPS DBL_EPSILON
#define REAL_MAX DBL_MAX
#define R(x) ((double)(x))
#define PYRT_REAL_T double
#define PYRT_MASK_T long
#else
typedef float real;
#define REAL_EPS FLT_EPSILON
#define REAL_MAX FLT_MAX
#define R(x) ((float)(x))
#define PYRT_REAL_T float
#define PYRT_MASK_T int
#endif

#define PYRT_PI R(3.14159265358979323846)

/* Material and light records are float32 whatever the precision of the geometry (render.cl). */
typedef float colour_t;

/* A float32 build may still widen a sensitive step to double where the device has fp64
 * (the host passes -D PYRT_HAS_FP64=1 then). */
#ifndef PYRT_HAS_FP64
#define PYRT_HAS_FP64 0
#endif
#if PYRT_HAS_FP64 && !PYRT_REAL_DOUBLE && __OPENCL_C_VERSION__ < 120
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#endif

/* `wide`: double where the device has it, for the few steps that a float32 build widens. */
#if PYRT_REAL_DOUBLE || PYRT_HAS_FP64
typedef double wide;
#define PYRT_WIDE_T double
#else
typedef float wide;
#define PYRT_WIDE_T float
#endif
/* 1 when `wide` carries more digits than `real` (the float32 build on an fp64 device). */
#define PYRT_WIDE_IS_WIDER (!PYRT_REAL_DOUBLE && PYRT_HAS_FP64)

/* ---- lanes ------------------------------------------------------------------------------ */
#ifndef PYRT_LANES
#define PYRT_LANES 1
#endif
#define PYRT_CAT_(a, b) a##b
#define PYRT_CAT(a, b) PYRT_CAT_(a, b)

#if PYRT_LANES == 1
typedef real realv;
typedef wide widev;
typedef PYRT_MASK_T maskv; /* a comparison's result: non-zero is true */
typedef PYRT_MASK_T idxv;  /* integers carried beside realv (ids, parts) */
#define pyrt_widen(x) ((widev)(x))
#define pyrt_narrow(x) ((realv)(x))
#define pyrt_any(m) ((m) != 0)
#define pyrt_reduce_max(v) (v)
#define pyrt_reduce_min(v) (v)
#define pyrt_reduce_min_real(v) (v)
#define pyrt_reduce_max_real(v) (v)
#define pyrt_lane0(v) (v)
#define pyrt_bits(x) PYRT_CAT(as_, PYRT_MASK_T)(x)
#define pyrt_from_bits(b) PYRT_CAT(as_, PYRT_REAL_T)(b)
#else
typedef PYRT_CAT(PYRT_REAL_T, PYRT_LANES) realv;
typedef PYRT_CAT(PYRT_WIDE_T, PYRT_LANES) widev;
typedef PYRT_CAT(PYRT_MASK_T, PYRT_LANES) maskv; /* true is −1 in every lane */
typedef PYRT_CAT(PYRT_MASK_T, PYRT_LANES) idxv;
#define pyrt_widen(x) __builtin_convertvector((x), widev)
#define pyrt_narrow(x) __builtin_convertvector((x), realv)
#define pyrt_any(m) (__builtin_reduce_or(m) != 0)
#define pyrt_reduce_max(v) __builtin_reduce_max(v)
#define pyrt_reduce_min(v) __builtin_reduce_min(v)
#define pyrt_lane0(v) ((v).s0)
#define pyrt_bits(x) PYRT_CAT(as_, PYRT_CAT(PYRT_MASK_T, PYRT_LANES))(x)
#define pyrt_from_bits(b) PYRT_CAT(as_, PYRT_CAT(PYRT_REAL_T, PYRT_LANES))(b)
#endif
#define PYRT_FOR_LANES(l) _Pragma("unroll") for (int l = 0; l < PYRT_LANES; l++)

#if PYRT_LANES > 1
/* The smallest lane of a real vector with no NaN in it, by halving (log2 LANES steps):
 * __builtin_reduce_min keeps fmin's NaN rules and becomes a chain of LANES dependent scalar
 * steps, which the BVH walk's child ordering waited on at every node. */
#define PYRT_HALF_MIN(v) ((v).lo < (v).hi ? (v).lo : (v).hi)
#define PYRT_HALF_MAX(v) ((v).lo > (v).hi ? (v).lo : (v).hi)
#if PYRT_LANES == 16
#define PYRT_HALVES(HALF, v) HALF(HALF(HALF(HALF(v))))
#elif PYRT_LANES == 8
#define PYRT_HALVES(HALF, v) HALF(HALF(HALF(v)))
#elif PYRT_LANES == 4
#define PYRT_HALVES(HALF, v) HALF(HALF(v))
#else
#define PYRT_HALVES(HALF, v) HALF(v)
#endif
PYRT_FN real pyrt_reduce_min_real(realv v) { return PYRT_HALVES(PYRT_HALF_MIN, v); }
/* The largest lane, likewise. */
PYRT_FN real pyrt_reduce_max_real(realv v) { return PYRT_HALVES(PYRT_HALF_MAX, v); }
#endif

/* Unit roundoff u = eps/2, and pbrt's gamma(n) = n·u / (1 − n·u): the bound on the
 * relative error of n consecutive roundings. */
#define REAL_UNIT_ROUNDOFF (R(0.5) * REAL_EPS)
PYRT_FN real pyrt_err_gamma(int n)
{
    real nu = (real)n * REAL_UNIT_ROUNDOFF;
    return nu / (R(1.0) - nu);
}

#endif /* PYRT_REAL_H */
