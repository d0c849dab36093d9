/* transform.cl: a 4x4 matrix applied to batches of points, directions and normals.
 *
 * Math: notes ch. 4 (homogeneous coordinates; ERRATA: the last row of an affine matrix is
 * [0 0 0 1]). Column vectors, p' = M·p, M row-major in m[16]:
 *   point      p' = (A·p + t) / w',  w' = m[12..14]·p + m[15]  (w' = 1 for affine M, exact)
 *   direction  d' = A·d               (no translation)
 *   normal     n' = A·n               where the host passes A = inverse-transpose of M's 3x3
 *                                     (normals are not normalised: callers that want unit
 *                                     normals normalise, as POV-Ray's shapes do)
 * Numerics: each component is three products and three sums, evaluated left to right with
 * FP_CONTRACT off, the same order as the float64 reference, so a float64 build agrees with
 * numpy to a few ulps.
 *
 * Buffers: values_in and values_out are (n, 3) real, packed; m is 16 real.
 * A non-finite input gives a non-finite output (no special casing: this is plain algebra).
 */
#include "common/vec.h"

#define PYRT_TRANSFORM_POINT 0
#define PYRT_TRANSFORM_VECTOR 1

__kernel void transform_apply(__global const real *values_in, /* (n, 3) */
                              __global real *values_out,      /* (n, 3) */
                              __global const real *m,         /* (4, 4) row-major */
                              const int kind,                 /* POINT or VECTOR */
                              const ulong n)
{
    size_t i = get_global_id(0);
    if (i >= n)
        return;
    real3 v = pyrt_load3(i, values_in);
    real3 r = pyrt_mul3x3(m, v);
    if (kind == PYRT_TRANSFORM_POINT) {
        r += pyrt_translation(m);
        real w = m[12] * v.x + m[13] * v.y + m[14] * v.z + m[15];
        if (w != R(1.0))
            r /= w;
    }
    pyrt_store3(r, i, values_out);
}
