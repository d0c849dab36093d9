/* cone.cl: POV-Ray `cone { B, rB, C, rC [open] }`, a frustum whose radius runs linearly
 * from rB at B to rC at C (a radius may be 0: that end is a point), closed by cap discs
 * unless open. Equal radii are sent to cylinder.cl by the host, as POV-Ray does.
 *
 * The frustum of common/frustum.h (notes 5.2.8 restricted to the frustum, with ERRATA: the
 * false nappe is rejected at the hit point).
 * Record: reference point (B + C)/2; parameters: va.xyz, hh = ‖C − B‖/2, rB, rC.
 * Parts: 0 body, 1 base cap, 2 end cap. Body normal: the radial unit vector minus k·va.
 */
#include "common/frustum.h"

PYRT_FN void cone_crossings(pyrt_local_ray lr, __global const wide *prm, int flags,
                            pyrt_crossings *out)
{
    frustum_crossings(lr, v3_rec(prm), prm[3], prm[4], prm[5],
                      (flags & PYRT_FLAG_OPEN) != 0, true, out);
}

PYRT_FN vec3 cone_normal(vec3 p, idxv part, pyrt_lrec prm)
{
    return frustum_normal(p, part, lrec_v3(prm, 0), lrec_at(prm, 3), lrec_at(prm, 4),
                          lrec_at(prm, 5));
}

PYRT_FN vec2 cone_uv(vec3 p, idxv part, pyrt_lrec prm)
{
    return frustum_uv(p, part, lrec_v3(prm, 0), lrec_at(prm, 3), lrec_at(prm, 4),
                      lrec_at(prm, 5));
}
