/* box.cl: POV-Ray `box { A, B }`, axis-aligned, corners sorted per axis by the host.
 *
 * Math: notes 5.2.3 with ERRATA (t2y = (y2 − Oy)/Dy; the hit face is the slab that set
 * t_near, or t_far for the exit). Slabs are intersected with divisions, not reciprocals, and
 * a direction component of exactly 0 is handled apart (inside that slab: no constraint;
 * outside: miss), so 0·inf never makes a NaN.
 * Record: reference point = the box's centre; parameters: the half extents h.xyz (the local
 * box is [−h, h]). Parts: the face, 0 −x, 1 +x, 2 −y, 3 +y, 4 −z, 5 +z; slot 0 entry, 1 exit.
 * uv: the hit point's position across the face, each in [0, 1] (x then y then z, skipping
 * the face's own axis).
 */
#include "common/hit.h"

PYRT_FN void box_slab(realv o, realv d, real h, int axis, realv *t_near, idxv *f_near,
                      realv *t_far, idxv *f_far, maskv *miss)
{
    realv ta = (-h - o) / d, tb = (h - o) / d;
    maskv flip = ta > tb;
    realv lo = flip ? tb : ta, hi = flip ? ta : tb;
    idxv flo = flip ? (idxv)(2 * axis + 1) : (idxv)(2 * axis);
    idxv fhi = flip ? (idxv)(2 * axis) : (idxv)(2 * axis + 1);
    maskv parallel = d == R(0.0);
    *miss = *miss || (parallel && (o < -h || o > h));
    maskv nearer = !parallel && lo > *t_near, farther = !parallel && hi < *t_far;
    *t_near = nearer ? lo : *t_near;
    *f_near = nearer ? flo : *f_near;
    *t_far = farther ? hi : *t_far;
    *f_far = farther ? fhi : *f_far;
}

PYRT_FN void box_crossings(pyrt_local_ray lr, __global const wide *prm, int flags,
                           pyrt_crossings *out)
{
    realv t_near = (realv)(-INFINITY), t_far = (realv)INFINITY;
    idxv f_near = (idxv)0, f_far = (idxv)0;
    maskv miss = PYRT_MASK(false);
    box_slab(lr.o.x, lr.d.x, prm[0], 0, &t_near, &f_near, &t_far, &f_far, &miss);
    box_slab(lr.o.y, lr.d.y, prm[1], 1, &t_near, &f_near, &t_far, &f_far, &miss);
    box_slab(lr.o.z, lr.d.z, prm[2], 2, &t_near, &f_near, &t_far, &f_far, &miss);
    maskv ok = !miss && t_near < t_far;
    out->t0 = ok ? t_near : (realv)NAN;
    out->p0 = f_near;
    out->t1 = ok ? t_far : (realv)NAN;
    out->p1 = f_far;
}

PYRT_FN vec3 box_normal(vec3 p, idxv part, pyrt_lrec prm)
{
    realv s = (part & 1) != 0 ? (realv)R(1.0) : (realv)R(-1.0);
    idxv axis = part >> 1;
    realv zero = (realv)R(0.0);
    return v3(axis == 0 ? s : zero, axis == 1 ? s : zero, axis == 2 ? s : zero);
}

PYRT_FN vec2 box_uv(vec3 p, idxv part, pyrt_lrec prm)
{
    vec3 h = lrec_v3(prm, 0);
    vec3 q = v3((p.x + h.x) / (R(2.0) * h.x), (p.y + h.y) / (R(2.0) * h.y),
                (p.z + h.z) / (R(2.0) * h.z));
    idxv axis = part >> 1;
    return v2(axis == 0 ? q.y : q.x, axis == 2 ? q.y : q.z);
}
