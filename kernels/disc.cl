/* disc.cl: POV-Ray `disc { C, N, r [, hole] }`: the points of the plane through C
 * perpendicular to N̂ with hole² ≤ ‖P − C‖² ≤ r².
 *
 * Math: the plane of notes 5.2.2 (ERRATA sign: t = ((C − O)·N̂)/(D·N̂)), then the radius test
 * on the hit point. The local ray starts next to C, so t_local = −(O·N̂)/(D·N̂), both dot
 * products taken with pyrt_dot_accurate as for the plane.
 * Record: reference point C; parameters: N̂.xyz, r, hole. Part 0, slot 0.
 * uv: (turn around N̂, ρ / r).
 */
#include "common/hit.h"

PYRT_FN void disc_crossings(pyrt_local_ray lr, __global const wide *prm, int flags,
                            pyrt_crossings *out)
{
    wvec3 n = w3((widev)prm[0], (widev)prm[1], (widev)prm[2]);
    widev denom = pyrt_dot_accurate(n, lr.dw);
    realv t = pyrt_narrow(-pyrt_dot_accurate(n, lr.ow) / denom);
    vec3 rel = v3_madd(lr.o, t, lr.d);
    realv rho2 = v3_dot(rel, rel);
    real r = prm[3], hole = prm[4];
    maskv ok = pyrt_narrow(denom) != R(0.0) && rho2 <= r * r && rho2 >= hole * hole;
    out->t0 = ok ? t : (realv)NAN;
}

PYRT_FN vec3 disc_normal(vec3 p, idxv part, pyrt_lrec prm) { return lrec_v3(prm, 0); }

PYRT_FN vec2 disc_uv(vec3 p, idxv part, pyrt_lrec prm)
{
    return v2(pyrt_turn_fraction(p, lrec_v3(prm, 0)), v3_length(p) / lrec_at(prm, 3));
}
