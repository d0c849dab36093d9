/* disc.cl: POV-Ray `disc { C, N, r [, hole] }`: the points of the plane through C
 * perpendicular to N̂ with hole² ≤ ‖P − C‖² ≤ r².
 *
 * Math: the plane of notes 5.2.2 (ERRATA sign: t = ((C − O)·N̂)/(D·N̂)), then the radius test
 * on the hit point. Parameters: C.xyz, N̂.xyz, r, hole. Part 0. uv: (turn around N̂, ρ / r).
 */
#include "common/hit.h"

inline void disc_crossings(real3 o, real3 d, __global const real *prm, pyrt_crossings *out)
{
    real3 c = (real3)(prm[0], prm[1], prm[2]);
    real3 n = (real3)(prm[3], prm[4], prm[5]);
    real denom = dot(n, d);
    if (denom == R(0.0))
        return;
    real t = dot(c - o, n) / denom;
    real3 rel = (o + t * d) - c;
    real rho2 = dot(rel, rel);
    if (rho2 <= prm[6] * prm[6] && rho2 >= prm[7] * prm[7])
        pyrt_crossings_push(out, t, 0);
}

inline real3 disc_normal(real3 p, int part, __global const real *prm)
{
    return (real3)(prm[3], prm[4], prm[5]);
}

inline real2 disc_uv(real3 p, int part, __global const real *prm)
{
    real3 n = (real3)(prm[3], prm[4], prm[5]);
    real3 rel = p - (real3)(prm[0], prm[1], prm[2]);
    return (real2)(pyrt_turn_fraction(rel, n), length(rel) / prm[6]);
}
