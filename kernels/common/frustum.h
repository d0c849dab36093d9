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
 * (ERRATA 5.2.8: the hit point is tested, not the ray origin); a direction inside the
 * cone's angle keeps the true nappe's root alone, so that a ray through a pointed end's apex
 * crosses there (see frustum_crossings). The caps are the discs of radius rB and rC at the
 * ends (none for a radius of 0, none when open). A ray parallel to the axis (ds = 0) meets no
 * cap; for the cylinder then a = 0 and it meets nothing; a cone's ray along a generator
 * (a = 0) meets the body once.
 * Parameters: va.xyz, hh, rB, rC. Slots: 0, 1 body (part 0); 2 base cap (part 1); 3 end cap
 * (part 2).
 */
#ifndef PYRT_FRUSTUM_H
#define PYRT_FRUSTUM_H

#include "common/hit.h"

#define PYRT_FLAG_OPEN 2

PYRT_FN void frustum_crossings(pyrt_local_ray lr, vec3 va, real hh, real r_base, real r_cap,
                               bool open, bool cone, pyrt_crossings *out)
{
    real k = (r_cap - r_base) / (R(2.0) * hh);
    realv s0 = v3_dot(lr.o, va), ds = v3_dot(lr.d, va);
    vec3 dp = v3_madd(lr.d, -ds, va), op = v3_madd(lr.o, -s0, va);
    realv rho0 = r_base + k * (s0 + hh);
    realv qa = v3_dot(dp, dp) - k * k * ds * ds, qh = v3_dot(dp, op) - k * ds * rho0;
    realv qc = v3_dot(op, op) - rho0 * rho0;
    realv disc = qh * qh - qa * qc;
    /* A direction inside the cone's angle (qa < 0) meets each nappe of the double cone once:
     * h² − a·c ≥ 0 holds exactly (reverse Cauchy-Schwarz for the quadric's Lorentzian form),
     * 0 for a line through the apex, where the ray enters or leaves the solid; one outside
     * the angle (qa > 0) through the apex only touches it (0 as well). Near the apex
     * (disc < 1e-2·h²) rounding makes a pair complex or moves it by √eps either way, and the
     * s test cannot tell the nappes apart there: those lanes take their roots from the
     * discriminant written without that rounding (below), and inside the angle the true
     * nappe's root alone. Only where the apex is the shape's own or near it (an end radius
     * within 1 % of the other's: a truncated cone's roots near its apex lie outside it, and a
     * cylinder, `cone` false at its call, has none and compiles without it); other cones
     * pay only for the masks (about 6 % of their instructions, benchmarks/HISTORY.md,
     * session 21). */
    bool sharp = cone && (r_base <= R(0.01) * r_cap || r_cap <= R(0.01) * r_base);
    /* outside the angle, only pairs whose middle t = −qh/qa lies within 0.1·hh of the apex
     * along the axis (s* = −hh − rB/k): a ray grazing the body elsewhere keeps the usual
     * roots (a tangency there is rounding's call either way) and the common path */
    real s_apex = sharp ? -hh - r_base / k : R(0.0);
    maskv by_apex = pyrt_fabs(s0 * qa - qh * ds - s_apex * qa) <= R(0.1) * hh * pyrt_fabs(qa);
    maskv near_apex = PYRT_MASK(sharp) && qa != R(0.0) && disc < R(1e-2) * qh * qh &&
                      (qa < R(0.0) || by_apex);
    maskv inside_angle = near_apex && qa < R(0.0);
    realv q = -(qh + pyrt_copysign(pyrt_sqrt(pyrt_max(disc, (realv)R(0.0))), qh));
    /* qa = 0 (a cone's direction along a generator, exact for simple radii and heights)
     * leaves one root, c/q: q/qa is then infinite and fails the s test */
    maskv ok = (disc > R(0.0) || inside_angle) && q != R(0.0);
    realv r1 = q / qa, r2 = qc / q;
    realv t1 = pyrt_min(r1, r2), t2 = pyrt_max(r1, r2);
    if (pyrt_any(near_apex)) {
        /* h² − a·c again, as Lagrange's identity for the quadric's form writes it:
         * ‖ρ0·dp − k·ds·op‖² − ‖op × dp‖², both vectors small near the apex, so that its
         * rounding is eps times their size, not eps·h² */
        realv kds = k * ds;
        vec3 e = v3_sub(v3_scale(dp, rho0), v3_scale(op, kds)), x = v3_cross(op, dp);
        realv disc_l = v3_dot(e, e) - v3_dot(x, x);
        realv ql = -(qh + pyrt_copysign(pyrt_sqrt(pyrt_max(disc_l, (realv)R(0.0))), qh));
        realv ra = ql / qa, rb = qc / ql;
        realv lo = pyrt_min(ra, rb), hi = pyrt_max(ra, rb);
        /* inside the angle the signed radius ρ(s0 + t·ds), linear in t with slope k·ds, is
         * the larger at the true nappe's root (ρ ≥ 0): the larger root where it rises */
        realv t = kds > R(0.0) ? hi : lo;
        maskv real_pair = (disc_l > R(0.0) || inside_angle) && ql != R(0.0);
        t1 = near_apex ? (inside_angle ? t : lo) : t1;
        t2 = near_apex ? (inside_angle ? (realv)NAN : hi) : t2;
        ok = near_apex ? real_pair : ok;
    }
    realv s1 = s0 + t1 * ds, s2 = s0 + t2 * ds;
    /* a root inside the angle near a pointed end is not tested against that end, where
     * rounding puts a crossing through the apex on either side of it */
    realv s1_lo = inside_angle && PYRT_MASK(r_base == R(0.0)) ? (realv)(-INFINITY) : (realv)(-hh);
    realv s1_hi = inside_angle && PYRT_MASK(r_cap == R(0.0)) ? (realv)INFINITY : (realv)hh;
    out->t0 = ok && s1 >= s1_lo && s1 <= s1_hi ? t1 : (realv)NAN;
    out->t1 = ok && s2 >= -hh && s2 <= hh ? t2 : (realv)NAN;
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
