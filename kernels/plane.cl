/* plane.cl: POV-Ray `plane { N, d }`: the points with N̂·P = d, N normalised by the host.
 *
 * Math: notes 5.2.2 with ERRATA (t = ((Pp − O)·n)/(D·n), here with n·Pp = d:
 * t = (d − n·O)/(n·D)). A ray parallel to the plane (n·D = 0) misses.
 * Numerics: near-parallel rays amplify the rounding of n·D and n·O by 1/cos, so both are
 * taken with pyrt_dot_accurate (math.h). A transformed plane is intersected as the world-space
 * plane it is (the host computes it in float64), so that no rounded transform of the ray
 * origin enters t; it is not recentred either (reference point 0, t0 = 0).
 * Parameters: N̂.xyz, d (object space, for the normal and uv), then N'.xyz, d' (world space).
 * Part 0, slot 0. uv: the hit point's coordinates along two fixed unit
 * vectors of the plane (u along N̂ × a, v along N̂ × u, a the axis least aligned with N̂).
 */
#include "common/hit.h"

PYRT_FN void plane_crossings(pyrt_local_ray lr, __global const wide *prm, int flags,
                             pyrt_crossings *out)
{
    /* the world-space plane (prm[4..7]) met by the world ray (scene.cl passes it untouched) */
    wvec3 n = w3_rec(prm + 4);
    widev nd = pyrt_dot_accurate(n, lr.dw);
    realv denom = pyrt_narrow(nd);
    realv t = pyrt_narrow(((widev)prm[7] - pyrt_dot_accurate(n, lr.ow)) / nd);
    out->t0 = denom != R(0.0) ? t : (realv)NAN;
}

PYRT_FN vec3 plane_normal(vec3 p, idxv part, pyrt_lrec prm) { return lrec_v3(prm, 0); }

PYRT_FN vec2 plane_uv(vec3 p, idxv part, pyrt_lrec prm)
{
    vec3 u, v;
    pyrt_frame_from_axis(lrec_v3(prm, 0), &u, &v);
    return v2(v3_dot(p, u), v3_dot(p, v));
}
