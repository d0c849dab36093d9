/* cylinder.cl: POV-Ray `cylinder { B, C, r [open] }`, closed by two cap discs unless open.
 *
 * The frustum of common/frustum.h with equal radii (notes 5.2.9 with ERRATA).
 * Record: reference point (B + C)/2; parameters: va.xyz (unit, B toward C), hh = ‖C − B‖/2, r.
 * Parts: 0 body, 1 base cap (at B), 2 end cap (at C).
 */
#include "common/frustum.h"

PYRT_FN void cylinder_crossings(pyrt_local_ray lr, __global const wide *prm, int flags,
                                pyrt_crossings *out)
{
    frustum_crossings(lr, v3_rec(prm), prm[3], prm[4], prm[4],
                      (flags & PYRT_FLAG_OPEN) != 0, false, out);
}

PYRT_FN vec3 cylinder_normal(vec3 p, idxv part, pyrt_lrec prm)
{
    realv r = lrec_at(prm, 4);
    return frustum_normal(p, part, lrec_v3(prm, 0), lrec_at(prm, 3), r, r);
}

PYRT_FN vec2 cylinder_uv(vec3 p, idxv part, pyrt_lrec prm)
{
    realv r = lrec_at(prm, 4);
    return frustum_uv(p, part, lrec_v3(prm, 0), lrec_at(prm, 3), r, r);
}
