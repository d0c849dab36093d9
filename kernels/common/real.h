/* common/real.h: the one place that names float or double.
 *
 * Every pyrt kernel is written once in terms of `real`, `real2`, `real3` and `real4`.
 * The host chooses the precision with the build option -D PYRT_REAL_DOUBLE=0|1, so the
 * option is part of every program cache key (pyrt's, PyOpenCL's and PoCL's).
 *
 * Literals in geometry code are written R(0.5): in a float32 build a bare 0.5 is a double
 * and would silently promote the arithmetic around it (or fail on devices without fp64).
 *
 * FP_CONTRACT is off: error bounds in the kernels assume one rounding per operation, and
 * fused multiply-adds are used only where a routine asks for fma() explicitly.
 */
#ifndef PYRT_REAL_H
#define PYRT_REAL_H

#pragma OPENCL FP_CONTRACT OFF

#ifndef PYRT_REAL_DOUBLE
#error "build pyrt kernels with -D PYRT_REAL_DOUBLE=0 or -D PYRT_REAL_DOUBLE=1"
#endif

#if PYRT_REAL_DOUBLE
#if __OPENCL_C_VERSION__ < 120
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#endif
typedef double real;
typedef double2 real2;
typedef double3 real3;
typedef double4 real4;
#define REAL_EPS DBL_EPSILON
#define REAL_MAX DBL_MAX
#define R(x) ((double)(x))
#else
typedef float real;
typedef float2 real2;
typedef float3 real3;
typedef float4 real4;
#define REAL_EPS FLT_EPSILON
#define REAL_MAX FLT_MAX
#define R(x) ((float)(x))
#endif

#define PYRT_PI R(3.14159265358979323846)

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
#else
typedef float wide;
#endif

/* Unit roundoff u = eps/2, and pbrt's gamma(n) = n·u / (1 − n·u): the bound on the
 * relative error of n consecutive roundings. */
#define REAL_UNIT_ROUNDOFF (R(0.5) * REAL_EPS)
inline real pyrt_err_gamma(int n)
{
    real nu = (real)n * REAL_UNIT_ROUNDOFF;
    return nu / (R(1.0) - nu);
}

#endif /* PYRT_REAL_H */
