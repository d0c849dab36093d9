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

/* Component k (0, 1, 2) of v, for loops over axes. */
inline real pyrt_comp(real3 v, int k) { return k == 0 ? v.x : (k == 1 ? v.y : v.z); }

/* Two unit vectors completing the unit axis `a` to an orthonormal frame (e1, e2, a): the
 * cross product with the coordinate axis least aligned with `a`, which never degenerates. */
inline void pyrt_frame_from_axis(real3 a, real3 *e1, real3 *e2)
{
    real3 least = fabs(a.x) <= fabs(a.y) && fabs(a.x) <= fabs(a.z) ? (real3)(R(1.0), R(0.0), R(0.0))
                  : fabs(a.y) <= fabs(a.z)                       ? (real3)(R(0.0), R(1.0), R(0.0))
                                                                   : (real3)(R(0.0), R(0.0), R(1.0));
    *e1 = normalize(cross(a, least));
    *e2 = cross(a, *e1);
}

/* The angle of `v` around `a` in the frame of pyrt_frame_from_axis, as a fraction in [0, 1). */
inline real pyrt_turn_fraction(real3 v, real3 a)
{
    real3 e1, e2;
    pyrt_frame_from_axis(a, &e1, &e2);
    real u = atan2(dot(v, e2), dot(v, e1)) / (R(2.0) * PYRT_PI);
    return u < R(0.0) ? u + R(1.0) : u;
}

/* Object records: 12 reals of object_from_world (3x4, row-major: A row then t, three times)
 * followed by the shape's parameters. */
inline real3 pyrt_xform_point(__global const real *m, real3 p)
{
    return (real3)(m[0] * p.x + m[1] * p.y + m[2] * p.z + m[3],
                   m[4] * p.x + m[5] * p.y + m[6] * p.z + m[7],
                   m[8] * p.x + m[9] * p.y + m[10] * p.z + m[11]);
}

inline real3 pyrt_xform_dir(__global const real *m, real3 v)
{
    return (real3)(m[0] * v.x + m[1] * v.y + m[2] * v.z,
                   m[4] * v.x + m[5] * v.y + m[6] * v.z,
                   m[8] * v.x + m[9] * v.y + m[10] * v.z);
}

/* Aᵀ·n with A = object_from_world's 3x3: world_from_object's inverse transpose, which
 * carries object-space normals to world space. */
inline real3 pyrt_xform_normal_to_world(__global const real *m, real3 n)
{
    return (real3)(m[0] * n.x + m[4] * n.y + m[8] * n.z,
                   m[1] * n.x + m[5] * n.y + m[9] * n.z,
                   m[2] * n.x + m[6] * n.y + m[10] * n.z);
}

#endif /* PYRT_VEC_H */
