/* common/vec.h: real3 helpers that OpenCL C lacks, and the packed (N, 3) layout.
 *
 * Host arrays of 3-vectors are packed (N, 3) C-contiguous, so element i starts at 3·i:
 * vload3/vstore3 read and write exactly that (a real3 in a buffer would be padded to 4).
 */
#ifndef PYRT_VEC_H
#define PYRT_VEC_H

#include "common/real.h"

inline real3 pyrt_load3(size_t i, __global const real *a) { return vload3(i, a); }
inline void pyrt_store3(real3 v, size_t i, __global real *a) { vstore3(v, i, a); }

inline real pyrt_max_component(real3 v) { return fmax(v.x, fmax(v.y, v.z)); }
inline real pyrt_min_component(real3 v) { return fmin(v.x, fmin(v.y, v.z)); }

/* True when every component is finite: NaN and Inf inputs are rejected, never propagated. */
inline bool pyrt_isfinite3(real3 v) { return isfinite(v.x) && isfinite(v.y) && isfinite(v.z); }

/* The 3x3 part and translation of a row-major 4x4 affine matrix m[16] (column vectors:
 * p' = M·p, so the translation is m[3], m[7], m[11]). */
inline real3 pyrt_mul3x3(__global const real *m, real3 v)
{
    return (real3)(m[0] * v.x + m[1] * v.y + m[2] * v.z,
                   m[4] * v.x + m[5] * v.y + m[6] * v.z,
                   m[8] * v.x + m[9] * v.y + m[10] * v.z);
}

inline real3 pyrt_translation(__global const real *m) { return (real3)(m[3], m[7], m[11]); }

#endif /* PYRT_VEC_H */
