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
#include "common/real.h"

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
    real x = values_in[3 * i], y = values_in[3 * i + 1], z = values_in[3 * i + 2];
    real rx = m[0] * x + m[1] * y + m[2] * z;
    real ry = m[4] * x + m[5] * y + m[6] * z;
    real rz = m[8] * x + m[9] * y + m[10] * z;
    if (kind == PYRT_TRANSFORM_POINT) {
        rx += m[3];
        ry += m[7];
        rz += m[11];
        real w = m[12] * x + m[13] * y + m[14] * z + m[15];
        if (w != R(1.0)) {
            rx /= w;
            ry /= w;
            rz /= w;
        }
    }
    values_out[3 * i] = rx;
    values_out[3 * i + 1] = ry;
    values_out[3 * i + 2] = rz;
}
