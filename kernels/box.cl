/* box.cl: POV-Ray `box { A, B }`, axis-aligned, corners sorted per axis by the host.
 *
 * Math: notes 5.2.3 with ERRATA (t2y = (y2 − Oy)/Dy; the hit face is the slab that set
 * t_near, or t_far for the exit). Slabs are intersected with divisions, not reciprocals, and
 * a direction component of exactly 0 is handled apart (inside that slab: no constraint;
 * outside: miss), so 0·inf never makes a NaN.
 * Parameters: lo.xyz, hi.xyz. Parts: the face, 0 −x, 1 +x, 2 −y, 3 +y, 4 −z, 5 +z.
 * uv: the hit point's position across the face, each in [0, 1] (x then y then z, skipping
 * the face's own axis).
 */
#include "common/hit.h"

inline void box_crossings(real3 o, real3 d, __global const real *prm, pyrt_crossings *out)
{
    real lo[3] = {prm[0], prm[1], prm[2]};
    real hi[3] = {prm[3], prm[4], prm[5]};
    real oo[3] = {o.x, o.y, o.z};
    real dd[3] = {d.x, d.y, d.z};
    real t_near = -INFINITY, t_far = INFINITY;
    int face_near = -1, face_far = -1;
    for (int axis = 0; axis < 3; axis++) {
        if (dd[axis] == R(0.0)) {
            if (oo[axis] < lo[axis] || oo[axis] > hi[axis])
                return;
            continue;
        }
        real ta = (lo[axis] - oo[axis]) / dd[axis];
        real tb = (hi[axis] - oo[axis]) / dd[axis];
        int fa = 2 * axis, fb = 2 * axis + 1;
        if (ta > tb) {
            real tt = ta; ta = tb; tb = tt;
            int ff = fa; fa = fb; fb = ff;
        }
        if (ta > t_near) { t_near = ta; face_near = fa; }
        if (tb < t_far) { t_far = tb; face_far = fb; }
    }
    if (t_near < t_far) {
        pyrt_crossings_push(out, t_near, face_near);
        pyrt_crossings_push(out, t_far, face_far);
    }
}

inline real3 box_normal(real3 p, int part, __global const real *prm)
{
    real s = (part & 1) ? R(1.0) : R(-1.0);
    int axis = part >> 1;
    return (real3)(axis == 0 ? s : R(0.0), axis == 1 ? s : R(0.0), axis == 2 ? s : R(0.0));
}

inline real2 box_uv(real3 p, int part, __global const real *prm)
{
    real3 lo = (real3)(prm[0], prm[1], prm[2]);
    real3 q = (p - lo) / ((real3)(prm[3], prm[4], prm[5]) - lo);
    int axis = part >> 1;
    return axis == 0 ? (real2)(q.y, q.z) : axis == 1 ? (real2)(q.x, q.z) : (real2)(q.x, q.y);
}
