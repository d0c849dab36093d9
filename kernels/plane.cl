/* plane.cl: POV-Ray `plane { N, d }`: the points with N̂·P = d, N normalised by the host.
 *
 * Math: notes 5.2.2 with ERRATA (t = ((Pp − O)·n)/(D·n), here with n·Pp = d:
 * t = (d − n·O)/(n·D)). A ray parallel to the plane (n·D = 0) misses.
 * Parameters: N̂.xyz, d. Part 0. uv: the hit point's coordinates along two fixed unit vectors
 * of the plane (u along N̂ × a, v along N̂ × u, a the axis least aligned with N̂).
 */
#include "common/hit.h"

inline void plane_crossings(real3 o, real3 d, __global const real *prm, pyrt_crossings *out)
{
    real3 n = (real3)(prm[0], prm[1], prm[2]);
    real denom = dot(n, d);
    if (denom != R(0.0))
        pyrt_crossings_push(out, (prm[3] - dot(n, o)) / denom, 0);
}

inline real3 plane_normal(real3 p, int part, __global const real *prm)
{
    return (real3)(prm[0], prm[1], prm[2]);
}

inline real2 plane_uv(real3 p, int part, __global const real *prm)
{
    real3 n = (real3)(prm[0], prm[1], prm[2]);
    real3 a = fabs(n.x) <= fabs(n.y) && fabs(n.x) <= fabs(n.z) ? (real3)(R(1.0), R(0.0), R(0.0))
              : fabs(n.y) <= fabs(n.z)                       ? (real3)(R(0.0), R(1.0), R(0.0))
                                                               : (real3)(R(0.0), R(0.0), R(1.0));
    real3 u = normalize(cross(n, a));
    real3 v = cross(n, u);
    return (real2)(dot(p, u), dot(p, v));
}
