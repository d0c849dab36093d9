/* camera.cl: POV-Ray 3.7's primary rays, antialiasing off (povray-semantics §2).
 *
 * Pixel (i, j), column i from the left and row j from the top, is sampled at its centre:
 *   x0 = (i + 0.5)/W − 0.5,   y0 = 0.5 − (j + 0.5)/H
 *   perspective (projection 0) : origin = location,               dir = normalize(D + x0·R + y0·U)
 *   orthographic (1)           : origin = location + x0·R + y0·U, dir = normalize(D)
 *   spherical (2)              : origin = location,
 *       dir = normalize(rot(U, x0·h, rot(R, −y0·v, D))), h and v the spans in radians and
 *       rot(a, θ, w) = cos θ·w + (1 − cos θ)(â·w)·â + sin θ·(â × w), the formula of POV-Ray's
 *       Compute_Axis_Rotation_Transform (tracepixel.cpp: latitude about right, then
 *       longitude about up; verified against the binary's directions to its 16-bit quantum)
 * D, R, U (direction, right, up) are the camera frame after angle and look_at, computed on
 * the host in float64 (pyrt/camera.py). Directions are unit length, so the hit distance t
 * of a primary ray is the Euclidean distance from its origin.
 *
 * Buffers: frame is 14 real (location, D, R, U, h, v); rays is (n, 6) real (origin,
 * direction) for the pixels first_pixel .. first_pixel + n − 1 in row-major order.
 */
#include "common/real.h"

/* w turned by angle θ about axis a (any length), as POV-Ray's axis rotation turns it */
PYRT_FN void camera_turn(real ax, real ay, real az, real angle, real *wx, real *wy, real *wz)
{
    real inv = R(1.0) / sqrt(ax * ax + ay * ay + az * az);
    ax *= inv;
    ay *= inv;
    az *= inv;
    real c = cos(angle), s = sin(angle);
    real k = (R(1.0) - c) * (ax * *wx + ay * *wy + az * *wz);
    real x = c * *wx + k * ax + s * (ay * *wz - az * *wy);
    real y = c * *wy + k * ay + s * (az * *wx - ax * *wz);
    real z = c * *wz + k * az + s * (ax * *wy - ay * *wx);
    *wx = x;
    *wy = y;
    *wz = z;
}

__kernel void camera_rays(__global const real *frame, const int projection,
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
    if (projection == 2) {
        camera_turn(frame[6], frame[7], frame[8], -y0 * frame[13], &dx, &dy, &dz);
        camera_turn(frame[9], frame[10], frame[11], x0 * frame[12], &dx, &dy, &dz);
    } else if (projection == 1) {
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
