/* camera.cl: POV-Ray 3.7's primary rays, antialiasing off (povray-semantics §2).
 *
 * Pixel (i, j), column i from the left and row j from the top, is sampled at its centre:
 *   x0 = (i + 0.5)/W − 0.5,   y0 = 0.5 − (j + 0.5)/H
 *   perspective : origin = location,               dir = normalize(D + x0·R + y0·U)
 *   orthographic: origin = location + x0·R + y0·U, dir = normalize(D)
 * D, R, U (direction, right, up) are the camera frame after angle and look_at, computed on
 * the host in float64 (pyrt/camera.py). Directions are unit length, so the hit distance t
 * of a primary ray is the Euclidean distance from its origin.
 *
 * Buffers: frame is 12 real (location, D, R, U); rays is (n, 6) real (origin, direction) for
 * the pixels first_pixel .. first_pixel + n − 1 in row-major order.
 */
#include "common/real.h"

__kernel void camera_rays(__global const real *frame, const int orthographic,
                          const uint width, const uint height, const ulong first_pixel,
                          const ulong n, __global real *rays)
{
    size_t k = get_global_id(0);
    if (k >= n)
        return;
    ulong p = first_pixel + k;
    uint i = (uint)(p % width), j = (uint)(p / width);
    real x0 = ((real)i + R(0.5)) / (real)width - R(0.5);
    real y0 = R(0.5) - ((real)j + R(0.5)) / (real)height;
    real ox = frame[0], oy = frame[1], oz = frame[2];
    real dx = frame[3], dy = frame[4], dz = frame[5];
    real sx = x0 * frame[6] + y0 * frame[9];   /* x0·R + y0·U */
    real sy = x0 * frame[7] + y0 * frame[10];
    real sz = x0 * frame[8] + y0 * frame[11];
    if (orthographic) {
        ox += sx;
        oy += sy;
        oz += sz;
    } else {
        dx += sx;
        dy += sy;
        dz += sz;
    }
    real len = sqrt(dx * dx + dy * dy + dz * dz);
    __global real *r = rays + 6 * k;
    r[0] = ox;
    r[1] = oy;
    r[2] = oz;
    r[3] = dx / len;
    r[4] = dy / len;
    r[5] = dz / len;
}
