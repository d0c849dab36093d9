/* infinite.cl: the notes' unbounded quadrics, which POV-Ray has no named primitive for.
 *
 * Infinite cylinder (notes 5.2.4, any axis): the points at distance r from the line through
 * the point q along the unit axis a. With p = o + t·d relative to q and ⊥ the part normal to
 * a, ‖p⊥‖² = r²: A = ‖d⊥‖², h = d⊥·o⊥, C = ‖o⊥‖² − r². Normal p⊥ (outward).
 *
 * Infinite cone (notes 5.2.8, one nappe): apex q, unit axis a, half-angle θ < 90°:
 * (p·a)² = cos²θ·‖p‖² with p·a > 0. A = (d·a)² − cos²θ‖d‖², h = (d·a)(o·a) − cos²θ(d·o),
 * C = (o·a)² − cos²θ‖o‖². ERRATA 5.2.8: the false nappe is rejected at the hit point,
 * (P(t) − apex)·a > 0, not by the side the ray origin is on. Normal cos²θ·p − (p·a)·a
 * (outward: away from the axis).
 *
 * Numerics: unbounded shapes are met far from any reference point, so the ray is not moved
 * next to one (t0 = 0: the world t is the t found, with no sum t0 + t_local to cancel); each
 * root of the quadratic is polished by two Newton steps in `wide` on f(t) evaluated at the
 * root itself, which a ray almost parallel to the surface (a cone's generator, a cylinder's
 * axis) needs.
 * Record: reference point 0; parameters a.xyz, r (cylinder) or cos²θ·|a|² (cone; its
 * rounding error in slot 7, see infinite_cone_polish_dd), q.xyz.
 * Both: one part (0); uv = (turn around a, as a fraction in [0, 1), from pyrt_frame_from_axis's
 * e1 toward e2; signed distance along a from q). A ray parallel to a cylinder's axis (A = 0)
 * crosses nothing; a ray parallel to a cone's surface line (A = 0) crosses it once, and one
 * through the apex inside the cone's angle crosses there (see infinite_crossings).
 */
#include "common/hit.h"
#include "common/roots.h"

/* Two Newton steps from t on the cylinder's (cone = 0; k = r²) or the cone's (cone = 1;
 * k = cos²θ) implicit function along o + t·d, in wide; the root in wide. */
PYRT_FN widev infinite_polish_w(wvec3 o, wvec3 d, wvec3 a, widev k, int cone, realv t)
{
    widev tw = pyrt_widen(t);
    for (int step = 0; step < 2; ++step) {
        wvec3 p = w3_madd(o, tw, d);
        widev pa = w3_dot(p, a), da = w3_dot(d, a);
        widev f, g;
        if (cone) {
            f = pa * pa - k * w3_dot(p, p);
            g = (widev)2.0 * (pa * da - k * w3_dot(p, d));
        } else {
            wvec3 pp = w3_madd(p, -pa, a), dp = w3_madd(d, -da, a);
            f = w3_dot(pp, pp) - k;
            g = (widev)2.0 * w3_dot(pp, dp);
        }
        widev next = tw - f / g;
        /* a step that fails (g = 0 at a double root such as the apex, non-finite) keeps the
         * root as it is; compared in wide, whose masks select wide lanes (next − next is 0
         * exactly where next is finite) */
        tw = next - next == (widev)0.0 && g != (widev)0.0 ? next : tw;
    }
    return tw;
}

/* The polished root in real, or NaN when the residual there is above the rounding of the
 * function's terms (64·eps of them, in real's eps): a quadratic whose rounded coefficients
 * show two roots where the ray only passes near the surface (by the apex, far away) then
 * crosses nothing, as its exact form says. */
PYRT_FN realv infinite_polish(wvec3 o, wvec3 d, wvec3 a, widev k, int cone, realv t)
{
    widev tw = infinite_polish_w(o, d, a, k, cone, t);
    wvec3 p = w3_madd(o, tw, d);
    widev pa = w3_dot(p, a), pp = w3_dot(p, p);
    widev f = cone ? pa * pa - k * pp : (pp - pa * pa) - k;
    /* the terms' size, and that of o and t·d whose difference p is: their rounding, times 2|p|,
     * is what a true root's residual can be */
    widev m = pyrt_sqrt_w(w3_dot(o, o)) + pyrt_sqrt_w(tw * tw * w3_dot(d, d));
    widev scale = (cone ? pa * pa + k * pp : pp + k) + (widev)2.0 * m * pyrt_sqrt_w(pp);
    realv out = pyrt_narrow(tw);
    maskv near = pyrt_narrow(f * f) <= pyrt_narrow(scale * scale) * (R(64.0) * REAL_EPS) *
                                           (R(64.0) * REAL_EPS);
    return pyrt_isfinite(t) && pyrt_isfinite(out) && near ? out : (realv)NAN;
}

#if PYRT_REAL_DOUBLE
/* A float64 build's cone root t polished by two Newton steps with f evaluated in
 * double-double (common/dd.h), from the ray as double-doubles (pyrt_local_split, the apex
 * subtracted exactly) and cos²θ·|a|² as hi + lo (record slots 3 and 7, pack.py): a ray almost
 * along a generator is so ill-conditioned that one unit of double in cos²θ, in the ray or in
 * f's evaluation moves its t by up to 1e-14 relative. NaN stays NaN. */
PYRT_FN realv infinite_cone_polish_dd(pyrt_local_ray lr, __global const wide *prm, realv t)
{
    wvec3 a = w3_rec(prm);
    pyrt_dd k = dd((widev)prm[3], (widev)prm[7]);
    pyrt_dd ox = dd_add(dd(lr.ow.x, lr.ow_lo.x), dd((widev)-prm[4], (widev)0.0));
    pyrt_dd oy = dd_add(dd(lr.ow.y, lr.ow_lo.y), dd((widev)-prm[5], (widev)0.0));
    pyrt_dd oz = dd_add(dd(lr.ow.z, lr.ow_lo.z), dd((widev)-prm[6], (widev)0.0));
    pyrt_dd dx = dd(lr.dw.x, lr.dw_lo.x), dy = dd(lr.dw.y, lr.dw_lo.y);
    pyrt_dd dz = dd(lr.dw.z, lr.dw_lo.z);
    widev da = w3_dot(lr.dw, a);
    for (int step = 0; step < 2; ++step) {
        pyrt_dd px = dd_add(ox, dd_mul_w(dx, t)), py = dd_add(oy, dd_mul_w(dy, t));
        pyrt_dd pz = dd_add(oz, dd_mul_w(dz, t));
        pyrt_dd pa = dd_dot_w(px, py, pz, a);
        pyrt_dd pp = dd_add(dd_add(dd_mul(px, px), dd_mul(py, py)), dd_mul(pz, pz));
        pyrt_dd f = dd_add(dd_mul(pa, pa), dd_neg(dd_mul(k, pp)));
        widev g = R(2.0) * (pa.hi * da - k.hi * w3_dot(w3(px.hi, py.hi, pz.hi), lr.dw));
        widev next = t - (f.hi + f.lo) / g;
        t = pyrt_isfinite(next) && g != R(0.0) ? next : t;
    }
    return t;
}
#endif

PYRT_FN void infinite_crossings(pyrt_local_ray lr, __global const wide *prm, int cone,
                                pyrt_crossings *out)
{
    /* the quadratic in wide: the origin is not moved next to the surface, so in real its
     * coefficients would lose the digits that decide a near-tangent ray's discriminant */
    wvec3 a = w3_rec(prm), o = w3_sub(lr.ow, w3_rec(prm + 4)), d = lr.dw;
    widev s = (widev)prm[3];
    widev k = cone ? s : s * s;
    widev da = w3_dot(d, a), oa = w3_dot(o, a);
    widev qa, qh, qc;
    if (cone) {
        qa = da * da - s * w3_dot(d, d);
        qh = da * oa - s * w3_dot(d, o);
        qc = oa * oa - s * w3_dot(o, o);
    } else {
        wvec3 dp = w3_madd(d, -da, a), op = w3_madd(o, -oa, a);
        qa = w3_dot(dp, dp);
        qh = w3_dot(dp, op);
        qc = w3_dot(op, op) - s * s;
    }
    /* roots.h's cancellation-free form, in wide; selections go through 0/1 factors in real,
     * since a float32 build's wide lanes have another mask type */
    widev disc = qh * qh - qa * qc;
    /* A cone's direction inside its angle (qa > 0) meets the double cone once on each nappe:
     * h² − a·c ≥ 0 exactly (reverse Cauchy-Schwarz for the quadric's Lorentzian form), 0 for a
     * line through the apex, where the ray enters or leaves the nappe; one outside the angle
     * through the apex only touches it (0 as well). Near the apex (disc < 1e-2·h²) rounding
     * makes a pair complex or moves it by √eps either way, which the residual test then
     * rejects, and the nappe test cannot tell the nappes apart there: those lanes take their
     * roots from the discriminant written without that rounding (below), and inside the angle
     * the axis side's root alone. */
    maskv near_apex = PYRT_MASK(cone) && pyrt_narrow(qa) != R(0.0) &&
                      pyrt_narrow(disc) < R(1e-2) * pyrt_narrow(qh * qh);
    maskv inside_angle = near_apex && pyrt_narrow(qa) > R(0.0);
    maskv positive = pyrt_narrow(disc) > R(0.0);
    widev root = pyrt_sqrt_w(disc * pyrt_widen(positive ? (realv)R(1.0) : (realv)R(0.0)));
    widev sign = pyrt_widen(pyrt_copysign((realv)R(1.0), pyrt_narrow(qh)));
    widev q = -(qh + sign * root);
    /* qa = 0 (a cone's direction along a generator: exact for 45° and other simple angles)
     * leaves one root, qc/q; q/qa is then infinite and polishes to NaN */
    realv r1 = pyrt_narrow(q / qa), r2 = pyrt_narrow(qc / q);
    maskv ok = positive && pyrt_narrow(q) != R(0.0);
    realv lo = ok ? pyrt_min(r1, r2) : (realv)NAN, hi = ok ? pyrt_max(r1, r2) : (realv)NAN;
    realv t_axis_side = (realv)NAN;
    if (cone && pyrt_any(near_apex)) {
        /* h² − a·c again, as Lagrange's identity for the form M = a·aᵀ − s·I writes it,
         * −(o × d)ᵀ·adj(M)·(o × d) = s·(|a|² − s)·‖o × d‖² − s·((o × d)·a)²: o × d is small for
         * a line near the apex, so its rounding is eps times that, not eps·h² */
        wvec3 x = w3_cross(o, d);
        widev xa = w3_dot(x, a);
        widev disc_l = s * (w3_dot(a, a) - s) * w3_dot(x, x) - s * xa * xa;
        maskv positive_l = pyrt_narrow(disc_l) > R(0.0);
        widev ql = -(qh + sign * pyrt_sqrt_w(disc_l * pyrt_widen(positive_l ? (realv)R(1.0)
                                                                              : (realv)R(0.0))));
        realv ra = pyrt_narrow(ql / qa), rb = pyrt_narrow(qc / ql);
        maskv ok_l = (positive_l || inside_angle) && pyrt_narrow(ql) != R(0.0);
        realv lo_l = ok_l ? pyrt_min(ra, rb) : (realv)NAN, hi_l = ok_l ? pyrt_max(ra, rb)
                                                                      : (realv)NAN;
        /* inside the angle p·a = oa + t·da is linear in t: the axis side's root is the larger
         * one where it rises (not polished on f, whose root is double there) */
        t_axis_side = pyrt_narrow(da) > R(0.0) ? hi_l : lo_l;
        lo = near_apex ? lo_l : lo;
        hi = near_apex ? hi_l : hi;
    }
    realv t1 = infinite_polish(o, d, a, k, cone, lo);
    realv t2 = infinite_polish(o, d, a, k, cone, hi);
    t1 = inside_angle ? t_axis_side : t1;
    t2 = inside_angle ? (realv)NAN : t2;
#if PYRT_REAL_DOUBLE
    if (cone) { /* near a generator, the apex pairs' too (lines almost along one pass by it) */
        t1 = infinite_cone_polish_dd(lr, prm, t1);
        t2 = infinite_cone_polish_dd(lr, prm, t2);
    }
#endif
    if (cone) { /* the nappe on the axis side, tested at the hit point (in wide) */
        t1 = inside_angle || pyrt_narrow(oa + pyrt_widen(t1) * da) > R(0.0) ? t1 : (realv)NAN;
        t2 = pyrt_narrow(oa + pyrt_widen(t2) * da) > R(0.0) ? t2 : (realv)NAN;
    }
    out->t0 = t1;
    out->t1 = t2;
}

PYRT_FN void infinite_cylinder_crossings(pyrt_local_ray lr, __global const wide *prm,
                                         pyrt_crossings *out)
{
    infinite_crossings(lr, prm, 0, out);
}

PYRT_FN void infinite_cone_crossings(pyrt_local_ray lr, __global const wide *prm,
                                     pyrt_crossings *out)
{
    infinite_crossings(lr, prm, 1, out);
}

PYRT_FN vec3 infinite_cylinder_normal(vec3 p, idxv part, pyrt_lrec prm)
{
    vec3 a = lrec_v3(prm, 0), r = v3_sub(p, lrec_v3(prm, 4));
    return v3_madd(r, -v3_dot(r, a), a);
}

PYRT_FN vec3 infinite_cone_normal(vec3 p, idxv part, pyrt_lrec prm)
{
    vec3 a = lrec_v3(prm, 0), r = v3_sub(p, lrec_v3(prm, 4));
    realv ra = v3_dot(r, a);
    /* at the apex itself, or rounded past it (a ray through it inside the cone's angle):
     * the axis, outward */
    return v3_select(ra > R(0.0), v3_madd(v3_scale(r, lrec_at(prm, 3)), -ra, a), v3_neg(a));
}

PYRT_FN vec2 infinite_uv(vec3 p, pyrt_lrec prm)
{
    vec3 a = lrec_v3(prm, 0), r = v3_sub(p, lrec_v3(prm, 4));
    return v2(pyrt_turn_fraction(r, a), v3_dot(r, a));
}

PYRT_FN vec2 infinite_cylinder_uv(vec3 p, idxv part, pyrt_lrec prm) { return infinite_uv(p, prm); }
PYRT_FN vec2 infinite_cone_uv(vec3 p, idxv part, pyrt_lrec prm) { return infinite_uv(p, prm); }

/* The normal at local t `tl` computed in wide from the ray (lr.ow, lr.dw), for lanes holding
 * a cylinder or a cone (`cone` per lane): far along the axis, p − q is large and p⊥ small,
 * and in real their difference would keep few digits. */
PYRT_FN vec3 infinite_normal_refined(pyrt_local_ray lr, realv tl, pyrt_lrec prm, maskv cone)
{
    wvec3 a = w3(lrec_at_w(prm, 0), lrec_at_w(prm, 1), lrec_at_w(prm, 2));
    wvec3 q = w3(lrec_at_w(prm, 4), lrec_at_w(prm, 5), lrec_at_w(prm, 6));
    widev k = lrec_at_w(prm, 3);
    /* the hit itself first refined in wide: a real t's rounding moves p along the ray */
    wvec3 o = w3_sub(lr.ow, q);
    widev tc = infinite_polish_w(o, lr.dw, a, k, 1, tl);
    widev ty = infinite_polish_w(o, lr.dw, a, k * k, 0, tl);
    /* each shape's point on its own (a blend of the two would carry the other's NaN) */
    wvec3 ry = w3_madd(o, ty, lr.dw), rc = w3_madd(o, tc, lr.dw);
    widev rya = w3_dot(ry, a), rca = w3_dot(rc, a);
    vec3 cyl = v3_of(w3_madd(ry, -rya, a));
    vec3 con = v3_of(w3_madd(w3_scale(rc, k), -rca, a));
    /* at the apex itself, or rounded past it (a ray through it inside the cone's angle):
     * the axis, outward */
    con = v3_select(pyrt_narrow(rca) > R(0.0), con, v3_neg(v3_of(a)));
    return v3_select(cone, con, cyl);
}
