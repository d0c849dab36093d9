/* common/frustum.h: the one routine behind cylinder.cl and cone.cl.
 *
 * A frustum around the unit axis va, centred on the local origin (the record's reference
 * point is the middle of the axis), from s = −hh (the base, radius rB) to s = +hh (the cap,
 * radius rC); the radius runs linearly, ρ(s) = rB + k·(s + hh) with k = (rC − rB)/(2·hh), and
 * a cylinder is the case k = 0.
 * Math: notes 5.2.9 (cylinder) and 5.2.8 (cone) with ERRATA: with s0 = va·O, ds = va·D and
 * Xp = X − (X·va)va the part across the axis, the body is ‖Op + t·Dp‖² = ρ(s0 + t·ds)²:
 * a = ‖Dp‖² − k²ds², h = Dp·Op − k·ds·ρ(s0), c = ‖Op‖² − ρ(s0)². A root counts only when its
 * hit point lies in −hh ≤ s ≤ hh: this also rejects the cone's other nappe, beyond the apex
 * (ERRATA 5.2.8: the hit point is tested, not the ray origin). The caps are the discs of
 * radius rB and rC at the ends (none for a radius of 0, none when open). A ray parallel to
 * the axis (ds = 0) meets no cap; for the cylinder then a = 0 and it meets nothing.
 * Parameters: va.xyz, hh, rB, rC. Slots: 0, 1 body (part 0); 2 base cap (part 1); 3 end cap
 * (part 2).
 */
#ifndef PYRT_FRUSTUM_H
#define PYRT_FRUSTUM_H

#include "common/hit.h"
#include "common/roots.h"

#define PYRT_FLAG_OPEN 2

PYRT_FN void frustum_crossings(pyrt_local_ray lr, vec3 va, real hh, real r_base, real r_cap,
                               bool open, pyrt_crossings *out)
{
    real k = (r_cap - r_base) / (R(2.0) * hh);
    realv s0 = v3_dot(lr.o, va), ds = v3_dot(lr.d, va);
    vec3 dp = v3_madd(lr.d, -ds, va), op = v3_madd(lr.o, -s0, va);
    realv rho0 = r_base + k * (s0 + hh);
    realv t1, t2;
    pyrt_solve_quadratic(v3_dot(dp, dp) - k * k * ds * ds, v3_dot(dp, op) - k * ds * rho0,
                         v3_dot(op, op) - rho0 * rho0, &t1, &t2);
    realv s1 = s0 + t1 * ds, s2 = s0 + t2 * ds;
    out->t0 = s1 >= -hh && s1 <= hh ? t1 : (realv)NAN;
    out->t1 = s2 >= -hh && s2 <= hh ? t2 : (realv)NAN;
    maskv caps = PYRT_MASK(!open) && ds != R(0.0);
    realv tb = (-hh - s0) / ds, tc = (hh - s0) / ds;
    vec3 ab = v3_madd(op, tb, dp), ac = v3_madd(op, tc, dp);
    maskv base_ok = caps && PYRT_MASK(r_base > R(0.0)) && v3_dot(ab, ab) <= r_base * r_base;
    maskv cap_ok = caps && PYRT_MASK(r_cap > R(0.0)) && v3_dot(ac, ac) <= r_cap * r_cap;
    out->t2 = base_ok ? tb : (realv)NAN;
    out->p2 = (idxv)1;
    out->t3 = cap_ok ? tc : (realv)NAN;
    out->p3 = (idxv)2;
}

/* Outward normal at the local point p (not unit); per-lane parameters. */
PYRT_FN vec3 frustum_normal(vec3 p, idxv part, vec3 va, realv hh, realv r_base, realv r_cap)
{
    realv k = (r_cap - r_base) / (R(2.0) * hh);
    vec3 across = v3_madd(p, -v3_dot(p, va), va);
    vec3 radial = v3_normalize(across);
    vec3 body = v3_madd(radial, -k, va);
    return v3_select(part == 1, v3_neg(va), v3_select(part == 2, va, body));
}

/* uv: body (turn around the axis in [0, 1), height fraction from the base); caps (turn,
 * ρ / that cap's radius). */
PYRT_FN vec2 frustum_uv(vec3 p, idxv part, vec3 va, realv hh, realv r_base, realv r_cap)
{
    realv s = v3_dot(p, va);
    vec3 across = v3_madd(p, -s, va);
    realv turn = pyrt_turn_fraction(across, va);
    realv v = part == 0 ? (s + hh) / (R(2.0) * hh)
                        : v3_length(across) / (part == 1 ? r_base : r_cap);
    return v2(turn, v);
}

#endif /* PYRT_FRUSTUM_H */
