/* torus.cl: POV-Ray `torus { R, r }`: centred at the origin, the ring in the x–z plane, around
 * the y axis: the points with (√(x² + z²) − R)² + y² = r². Spindle and horn tori (r ≥ R) are
 * allowed; their surface is that same set (the quartic's other factor, the inner "lemon" with
 * (√(x² + z²) + R)² + y² = r², is not part of it and its roots are dropped).
 *
 * Math: notes 5.2.5 (the quartic in t of the ray o + t·d), solved by Ferrari's method made
 * robust as ../shared/reference/torus-quartic.md §7 describes:
 *  1. the local ray (common/ray.h) starts at the point of the line nearest the centre;
 *  2. space is scaled by the power of two S nearest R + r (exact), and d normalised (so the
 *     quartic is monic);
 *  3. the origin is moved to the entry of the bounding sphere |p| = R + r, with
 *     h = Rb² − |o − (o·d)d|² (no b² − c cancellation); the shift te is kept apart;
 *  4. coefficients c3 = 2H, c2 = H² + 2I − J, c1 = 2HI − K, c0 = I² − L with H = 2d·o,
 *     I = |o|² + R² − r², J = 4R²(dx² + dz²), K = 8R²(dx·ox + dz·oz), L = 4R²(ox² + oz²);
 *  5. depressed (x = y − c3/4): y⁴ + p·y² + q·y + rr;
 *  6. the largest real root m of the resolvent m³ + p·m² + (p²/4 − rr)·m − q²/8 (trigonometric
 *     or Cardano form), polished by one Newton step kept only where |F| decreases;
 *  7. s = √(2m), u = p/2 + m, v = q/(2s) or ±√(u² − rr), whichever moves the quartic less
 *     (the absolute backward error, not the reference's relative one: see torus_roots);
 *     β1 = u − v, β2 = u + v, the smaller one replaced by rr/the larger;
 *  8. y² + s·y + β1 = 0 and y² − s·y + β2 = 0 by the cancellation-free quadratic; on a
 *     spindle torus a near-double pair across which g changes sign (at a cusp: one root of g,
 *     one of h) is replaced by its root of g (torus_cusp_pair);
 *  9. one Newton step per root on f = g·h (the factored quartic,
 *     §5: g = (ρ − R)² + y² − r²,
 *     h = (ρ + R)² + y² − r²), a step rejected if it moves more than r/2.
 * Notes 5.2.6 (a torus off the origin): by the transform, never by an expanded polynomial.
 * Record: reference point 0; parameters: R, r, S, 1/S. Part 0; slots 0..3, the four roots.
 * Normal: P − Q, Q the point of the ring nearest P. uv: (turn around y from +z toward +x,
 * turn around the tube from the outer equator toward +y), each in [0, 1).
 */
#include "common/hit.h"

/* cos φ for φ in [0, π/3]: 1 + φ²·P(φ²), P fitted like atan's (math.h), < 1 ulp. */
PYRT_FN realv torus_cos_third(realv x)
{
    realv s = x * x;
#if PYRT_REAL_DOUBLE
    realv p = (realv)R(-1.1288702544635875e-11);
    p = p * s + R(2.0874019069122545e-9);
    p = p * s + R(-2.7557298778879537e-7);
    p = p * s + R(2.4801587223175679e-5);
    p = p * s + R(-0.0013888888888745649);
    p = p * s + R(0.041666666666665685);
    p = p * s + R(-0.49999999999999999);
#else
    realv p = (realv)R(2.4204196990276797e-5);
    p = p * s + R(-0.0013884810395069572);
    p = p * s + R(0.041666577389865086);
    p = p * s + R(-0.49999999694411655);
#endif
    return R(1.0) + s * p;
}

/* ∛x: a power-of-two-exact first guess from the exponent bits, then Halley steps (each
 * triples the correct digits). */
PYRT_FN realv torus_cbrt(realv x)
{
    realv a = pyrt_fabs(x);
    /* bits/3 + (bias − bias/3)·2^mantissa: exact for powers of 8, within 26 % elsewhere */
#if PYRT_REAL_DOUBLE
    realv y = pyrt_from_bits(pyrt_bits(a) / 3 + (PYRT_MASK_T)0x2AA0000000000000L);
#else
    realv y = pyrt_from_bits(pyrt_bits(a) / 3 + (PYRT_MASK_T)0x2A555555);
#endif
    for (int i = 0; i < 3; i++) {
        realv y3 = y * y * y;
        y = y * (y3 + R(2.0) * a) / (R(2.0) * y3 + a);
    }
    y = a > R(0.0) ? y : (realv)R(0.0);
    return pyrt_copysign(y, x);
}

/* Newton steps on the resolvent, whose roots are then polished on the quartic anyway: one in
 * both precisions. The reference's float64 recipe takes two here and two on the quartic; with
 * one each, issue 4's sweep (benchmarks.torus_accuracy, 9 tori × 20 000 rays) kept its float64
 * figures to within 2e-17 at the 99.9th percentile and its maxima, for +23 % speed. */
#define PYRT_RESOLVENT_NEWTON 1

/* The largest real root of m³ + a·m² + b·m + c. */
PYRT_FN realv torus_resolvent(realv a, realv b, realv c)
{
    realv a3 = a * (R(1.0) / R(3.0));
    realv Q = (a * a - R(3.0) * b) * (R(1.0) / R(9.0));
    realv Rc = (R(2.0) * a * a * a - R(9.0) * a * b + R(27.0) * c) * (R(1.0) / R(54.0));
    realv Q3 = Q * Q * Q;
    maskv three = Rc * Rc < Q3;
    realv sq = pyrt_sqrt(pyrt_max(Q, (realv)R(0.0)));
    realv ratio = three ? Rc / (sq * Q) : (realv)R(0.0);
    realv theta = pyrt_acos(ratio);
    /* largest of the three: −2√Q·cos((θ + 2π)/3) − a/3 = 2√Q·cos((π − θ)/3) − a/3 */
    realv m_trig = R(2.0) * sq * torus_cos_third((PYRT_PI - theta) * (R(1.0) / R(3.0))) - a3;
    realv A = -pyrt_copysign(torus_cbrt(pyrt_fabs(Rc) + pyrt_sqrt(pyrt_max(Rc * Rc - Q3,
                                                                             (realv)R(0.0)))),
                             Rc);
    realv m_card = A + (A != R(0.0) ? Q / A : (realv)R(0.0)) - a3;
    realv m = three ? m_trig : m_card;
    for (int i = 0; i < PYRT_RESOLVENT_NEWTON; i++) {
        realv f = ((m + a) * m + b) * m + c;
        realv fp = (R(3.0) * m + R(2.0) * a) * m + b;
        realv mn = m - f / fp;
        realv fn = ((mn + a) * mn + b) * mn + c;
        m = fp != R(0.0) && pyrt_fabs(fn) < pyrt_fabs(f) ? mn : m;
    }
    return m;
}

/* g and h of the factored quartic at o + x·d (d unit), and their derivatives in x. */
PYRT_FN void torus_factors(vec3 o, vec3 d, real ra, real rt, realv x, realv *g, realv *h,
                           realv *gp, realv *hp)
{
    vec3 p = v3_madd(o, x, d);
    realv rho = pyrt_sqrt(p.x * p.x + p.z * p.z);
    realv drho = rho > R(0.0) ? (p.x * d.x + p.z * d.z) / rho : (realv)R(0.0);
    realv yy = p.y * p.y - rt * rt;
    *g = (rho - ra) * (rho - ra) + yy;
    *h = (rho + ra) * (rho + ra) + yy;
    *gp = R(2.0) * ((rho - ra) * drho + p.y * d.y);
    *hp = R(2.0) * ((rho + ra) * drho + p.y * d.y);
}

/* Newton steps per root: one is enough for float32 (torus-quartic.md §6) and, measured on
 * issue 4's sweep, for float64 too (see PYRT_RESOLVENT_NEWTON). */
#define PYRT_TORUS_NEWTON 1

/* x − (g·h)/(g·h)′ at o + x·d with both sides of the quotient multiplied by ρ, so that ρ′ = s/ρ
 * costs no division of its own. */
PYRT_FN realv torus_newton_step(vec3 o, vec3 d, real ra, real rt, realv x, realv *step)
{
    vec3 p = v3_madd(o, x, d);
    realv rho = pyrt_sqrt(p.x * p.x + p.z * p.z);
    realv s = p.x * d.x + p.z * d.z, ydy = p.y * d.y;
    realv yy = p.y * p.y - rt * rt;
    realv g = (rho - ra) * (rho - ra) + yy, h = (rho + ra) * (rho + ra) + yy;
    realv gpr = R(2.0) * ((rho - ra) * s + ydy * rho), hpr = R(2.0) * ((rho + ra) * s + ydy * rho);
    realv fpr = gpr * h + g * hpr; /* ρ·(g·h)′ */
    *step = g * h * rho / fpr;
    return fpr;
}

/* A root x of the quartic made more accurate (guarded Newton steps on g·h), or NaN where
 * it belongs to the h factor (the spindle torus's inner surface) or is spurious: rounding can
 * turn a complex pair of one quadratic factor into two real roots, which lie off the surface
 * (|g| far above its rounding level, 64·eps·(R + r)² in the scaled units). */
PYRT_FN realv torus_polish(vec3 o, vec3 d, real ra, real rt, realv x)
{
    realv g, h, gp, hp;
    for (int i = 0; i < PYRT_TORUS_NEWTON; i++) {
        realv step;
        realv fpr = torus_newton_step(o, d, ra, rt, x, &step);
        x = fpr != R(0.0) && pyrt_fabs(step) <= R(0.5) * rt ? x - step : x;
    }
    torus_factors(o, d, ra, rt, x, &g, &h, &gp, &hp);
    real rb = ra + rt;
    real band = R(64.0) * REAL_EPS * rb * rb;
    maskv on_surface = pyrt_fabs(g) <= band;
    /* g's root rather than h's, or a spindle torus's cusp, where both vanish (h − g = 4Rρ is
     * below rounding: the point is on the axis, and torus_cusp_pair kept one root of the
     * pair; a horn torus's centre, where h vanishes too, is a tangency, not a cusp) */
    maskv cusp = PYRT_MASK(rt > ra) && pyrt_fabs(h) <= band;
    return on_surface && (pyrt_fabs(g) <= pyrt_fabs(h) || cusp) ? x : (realv)NAN;
}

/* The two roots of y² + B·y + C = 0 (cancellation-free), NaN where not real and distinct;
 * *disc: the discriminant. */
PYRT_FN void torus_quadratic(realv B, realv C, realv *y1, realv *y2, realv *disc)
{
    *disc = B * B - R(4.0) * C;
    realv q = R(-0.5) * (B + pyrt_copysign(pyrt_sqrt(pyrt_max(*disc, (realv)R(0.0))), B));
    maskv ok = *disc > R(0.0) && q != R(0.0);
    *y1 = ok ? q : (realv)NAN;
    *y2 = ok ? C / q : (realv)NAN;
}

/* A spindle torus's cusps, where the apple g = 0 and the lemon h = 0 meet: a ray
 * along or near the axis meets g there once and h once, close together, so one quadratic
 * factor holds that pair as a near-double root, which rounding turns complex (float32: every
 * ray within 2e-3·R of the axis missed; float64 within 1e-6·R) or leaves too close for the
 * polish on g·h to tell apart. A factor whose discriminant is within CUSP_BAND·B² of 0 and
 * across whose pair g changes sign (an odd number of g's roots: one g and one h, not a
 * tangency of g, whose two roots or none keep the path of before) is replaced by that one
 * root of g, found by a Newton iteration on g kept inside the bracket. */
#if PYRT_REAL_DOUBLE
#define PYRT_CUSP_BAND 1e-4 /* pairs 1e-2·|B| apart: one Newton step on g·h left them short */
#else
#define PYRT_CUSP_BAND 3.4526698e-04 /* √eps */
#endif
PYRT_FN void torus_cusp_pair(vec3 oe, vec3 d, real ra, real rt, realv B, realv disc, realv sh,
                             realv *xa, realv *xb)
{
    maskv near = pyrt_fabs(disc) <= R(PYRT_CUSP_BAND) * B * B && B != R(0.0);
    if (!pyrt_any(near))
        return;
    /* the pair lies within √band·|B|/2 of the double root −B/2 */
    realv mid = R(-0.5) * B - sh, span = pyrt_sqrt(R(PYRT_CUSP_BAND)) * pyrt_fabs(B);
    realv lo = mid - span, hi = mid + span;
    realv g_lo, g_hi, h, gp, hp;
    torus_factors(oe, d, ra, rt, lo, &g_lo, &h, &gp, &hp);
    torus_factors(oe, d, ra, rt, hi, &g_hi, &h, &gp, &hp);
    maskv cusp = near && ((g_lo < R(0.0) && g_hi > R(0.0)) || (g_lo > R(0.0) && g_hi < R(0.0)));
    if (!pyrt_any(cusp))
        return;
    realv x = mid;
    for (int i = 0; i < 6; i++) { /* Newton, or bisection where a step leaves the bracket */
        realv g;
        torus_factors(oe, d, ra, rt, x, &g, &h, &gp, &hp);
        maskv below = (g < R(0.0)) == (g_lo < R(0.0)); /* x on lo's side of the root */
        lo = below ? x : lo;
        hi = below ? hi : x;
        realv step = gp != R(0.0) ? x - g / gp : (realv)NAN;
        realv next = step >= lo && step <= hi ? step : R(0.5) * (lo + hi);
        x = g == R(0.0) ? x : next;
    }
    *xa = cusp ? x : *xa;
    *xb = cusp ? (realv)NAN : *xb;
}

/* False where the chord oe + x·d, 0 ≤ x ≤ chord, of the bounding sphere cannot meet the tube:
 * it never enters the slab |y| ≤ r, or its part in the slab stays inside the hole's cylinder
 * ρ < R − r (ρ² is convex along a line, so its largest value is at an end). A packet with no
 * such lane skips the quartic. Conservative: the slab and the hole are widened by 1 % of R + r
 * plus the width of the band torus_polish accepts as on the surface (|g| ≤ 64·eps·(R + r)²,
 * within 64·eps·(R + r)²/r of it), so no crossing the quartic would report is dropped. */
PYRT_FN maskv torus_may_meet_tube(vec3 oe, vec3 d, realv chord, real ra, real rt)
{
    real rb = ra + rt;
    real margin = R(0.01) * rb + R(64.0) * REAL_EPS * rb * rb / rt;
    real y_max = rt + margin;
    /* the chord's stretch inside the slab (NaN-safe: a NaN bound culls nothing) */
    realv inv_dy = R(1.0) / d.y;
    realv xa = (-y_max - oe.y) * inv_dy, xb = (y_max - oe.y) * inv_dy;
    realv lo = pyrt_max(pyrt_min(xa, xb), (realv)R(0.0));
    realv hi = pyrt_min(pyrt_max(xa, xb), chord);
    maskv flat = d.y == R(0.0);
    lo = flat ? (realv)R(0.0) : lo;
    hi = flat ? chord : hi;
    maskv off_slab = flat ? pyrt_fabs(oe.y) > y_max : lo > hi;
    real hole = ra - rt - margin;
    if (hole <= R(0.0))
        return !off_slab;
    vec3 pa = v3_madd(oe, lo, d), pb = v3_madd(oe, hi, d);
    realv rho2 = pyrt_max(pa.x * pa.x + pa.z * pa.z, pb.x * pb.x + pb.z * pb.z);
    return !(off_slab || rho2 < hole * hole);
}

/* The ray in the frame torus_roots solves in: from the bounding sphere's entry oe (scaled by
 * 1/S, unit direction d), with the local t of a root x at (te + x)·inv_len. */
typedef struct {
    vec3 oe, d;
    real ra, rt;
    realv te, inv_len;
    maskv reach; /* lanes that meet the bounding sphere */
} torus_frame;

/* The quartic's four roots x along tf->d from tf->oe, unpolished, NaN where not real (steps
 * 1-8 above); false when no lane can meet the tube (nothing is written to the roots). */
PYRT_FN bool torus_roots(pyrt_local_ray lr, __global const wide *prm, torus_frame *tf,
                         realv *x0, realv *x1, realv *x2, realv *x3)
{
    real inv_s = (real)prm[3];
    real ra = (real)prm[0] * inv_s, rt = (real)prm[1] * inv_s, rb = ra + rt;
    vec3 o = v3_scale(lr.o, inv_s);
    realv inv_dlen = R(1.0) / v3_length(lr.d);
    vec3 d = v3_scale(lr.d, inv_dlen);
    /* entry of the bounding sphere */
    realv b = v3_dot(o, d);
    vec3 f = v3_madd(o, -b, d);
    realv hh = rb * rb - v3_dot(f, f);
    maskv reach = hh > R(0.0);
    if (!pyrt_any(reach))
        return false; /* every lane misses the bounding sphere */
    realv root_hh = pyrt_sqrt(pyrt_max(hh, (realv)R(0.0)));
    realv te = -b - root_hh;
    vec3 oe = v3_madd(o, te, d);
    if (!pyrt_any(reach && torus_may_meet_tube(oe, d, R(2.0) * root_hh, ra, rt)))
        return false; /* the lanes' chords stay off the tube's slab or inside its hole */
    tf->oe = oe;
    tf->d = d;
    tf->ra = ra;
    tf->rt = rt;
    tf->te = te;
    tf->inv_len = inv_dlen * (real)prm[2]; /* t_local = x / (|d|/S), S a power of two */
    tf->reach = reach;
    /* the monic quartic in x (the ray from oe) */
    real R2 = ra * ra;
    realv H = R(2.0) * v3_dot(d, oe);
    realv I = v3_dot(oe, oe) + (R2 - rt * rt);
    realv J = R(4.0) * R2 * (d.x * d.x + d.z * d.z);
    realv K = R(8.0) * R2 * (d.x * oe.x + d.z * oe.z);
    realv L = R(4.0) * R2 * (oe.x * oe.x + oe.z * oe.z);
    realv c3 = R(2.0) * H, c2 = H * H + R(2.0) * I - J, c1 = R(2.0) * H * I - K;
    realv c0 = I * I - L;
    /* depressed: x = y − c3/4 */
    realv sh = R(0.25) * c3, sh2 = sh * sh;
    realv p = c2 - R(6.0) * sh2;
    realv q = c1 - R(2.0) * c2 * sh + R(8.0) * sh2 * sh;
    realv rr = c0 - c1 * sh + c2 * sh2 - R(3.0) * sh2 * sh2;
    realv m = pyrt_max(torus_resolvent(p, R(0.25) * p * p - rr, R(-0.125) * q * q),
                       (realv)R(0.0));
    realv s = pyrt_sqrt(R(2.0) * m);
    realv u = R(0.5) * p + m;
    realv v1 = s > R(0.0) ? q / (R(2.0) * s) : (realv)R(0.0);
    realv v2 = pyrt_copysign(pyrt_sqrt(pyrt_max(u * u - rr, (realv)R(0.0))), q);
    /* what each choice leaves unmatched: v1 the constant term, by e1, v2 the linear one, by
     * e2 (a change of e2·y at a root y ~ Y, Y² ~ |u| + |v|, β's size). Compared as they move
     * the polynomial, not relative to rr and q: rays parallel to the ring's plane or to the
     * axis have q = 0 up to rounding (their root set is symmetric), where e2/|q| is huge even
     * for the right v2 and q/(2s) (s ≈ 0 too) is noise. */
    realv e1 = pyrt_fabs(u * u - v1 * v1 - rr);
    realv e2 = pyrt_fabs(R(2.0) * s * v2 - q);
    realv v = s > R(0.0) && e1 * e1 <= e2 * e2 * (pyrt_fabs(u) + pyrt_fabs(v2)) ? v1 : v2;
    realv beta1 = u - v, beta2 = u + v;
    /* the smaller of the two from the larger (β1·β2 = rr): one division */
    maskv first_small = pyrt_fabs(beta1) < pyrt_fabs(beta2);
    realv big = first_small ? beta2 : beta1;
    realv small = big != R(0.0) ? rr / big : (first_small ? beta1 : beta2);
    beta1 = first_small ? small : beta1;
    beta2 = first_small ? beta2 : small;
    realv y0, y1, y2, y3, disc1, disc2;
    torus_quadratic(s, beta1, &y0, &y1, &disc1);
    torus_quadratic(-s, beta2, &y2, &y3, &disc2);
    *x0 = y0 - sh;
    *x1 = y1 - sh;
    *x2 = y2 - sh;
    *x3 = y3 - sh;
    if (rt > ra) { /* only spindle tori have cusps (a horn torus's centre is a tangency) */
        torus_cusp_pair(oe, d, ra, rt, s, disc1, sh, x0, x1);
        torus_cusp_pair(oe, d, ra, rt, -s, disc2, sh, x2, x3);
    }
    return true;
}

/* The local t of root x of torus_roots (NaN in lanes that miss the bounding sphere). */
PYRT_FN realv torus_local_t(const torus_frame *tf, realv x)
{
    return tf->reach ? (tf->te + x) * tf->inv_len : (realv)NAN;
}

/* How far torus_polish may move a root, widened by 1/64 against rounding. */
PYRT_FN real torus_polish_reach(const torus_frame *tf)
{
    return (real)PYRT_TORUS_NEWTON * R(0.5) * tf->rt * (R(1.0) + R(1.0) / R(64.0));
}

/* The roots in ascending order, NaN (not real) as +∞ at the end: a sorting network. */
PYRT_FN void torus_sort4(realv *a, realv *b, realv *c, realv *d)
{
    realv inf = (realv)INFINITY; /* x == x: false for NaN only */
    realv x0 = *a == *a ? *a : inf, x1 = *b == *b ? *b : inf;
    realv x2 = *c == *c ? *c : inf, x3 = *d == *d ? *d : inf;
    realv lo01 = pyrt_min(x0, x1), hi01 = pyrt_max(x0, x1);
    realv lo23 = pyrt_min(x2, x3), hi23 = pyrt_max(x2, x3);
    *a = pyrt_min(lo01, lo23);
    *d = pyrt_max(hi01, hi23);
    realv m1 = pyrt_max(lo01, lo23), m2 = pyrt_min(hi01, hi23);
    *b = pyrt_min(m1, m2);
    *c = pyrt_max(m1, m2);
}

/* The local t of root x of torus_roots once torus_polish has made it more accurate. */
PYRT_FN realv torus_polished_t(const torus_frame *tf, realv x)
{
    return torus_local_t(tf, torus_polish(tf->oe, tf->d, tf->ra, tf->rt, x));
}

/* torus_roots in ascending order: the order in which the closest and any-hit searches
 * (scene.cl) polish them, stopping early. */
PYRT_FN bool torus_sorted_roots(pyrt_local_ray lr, __global const wide *prm, torus_frame *tf,
                                realv x[4])
{
    if (!torus_roots(lr, prm, tf, &x[0], &x[1], &x[2], &x[3]))
        return false;
    torus_sort4(&x[0], &x[1], &x[2], &x[3]);
    return true;
}

/* For sorted root x (world window t_min .. t_hi): closes the lanes of *open whose root cannot
 * come before t_hi even once polished (their later roots are larger: closed for good), and
 * returns the open lanes where it may also lie beyond t_min, the ones worth polishing. */
PYRT_FN maskv torus_root_in_reach(const torus_frame *tf, pyrt_local_ray lr, realv x,
                                  realv t_min, realv t_hi, maskv *open)
{
    real slack = torus_polish_reach(tf);
    *open = *open && pyrt_world_t(lr, torus_local_t(tf, x - slack)) < t_hi;
    return *open && pyrt_world_t(lr, torus_local_t(tf, x + slack)) > t_min;
}

/* Every crossing, each root polished (count and list queries; the closest and any-hit
 * searches polish only the roots they need, scene.cl's pyrt_closest_torus, pyrt_torus_any). */
PYRT_FN void torus_crossings(pyrt_local_ray lr, __global const wide *prm, int flags,
                             pyrt_crossings *out)
{
    torus_frame tf;
    realv x0, x1, x2, x3;
    if (!torus_roots(lr, prm, &tf, &x0, &x1, &x2, &x3))
        return;
    out->t0 = torus_polished_t(&tf, x0);
    out->t1 = torus_polished_t(&tf, x1);
    out->t2 = torus_polished_t(&tf, x2);
    out->t3 = torus_polished_t(&tf, x3);
}

/* The normal at the crossing of lr at local t `tl`, with the hit point first put back on the
 * surface by one Newton step on g in `wide` (a thin tube turns a point error δ into a normal
 * error δ/r: float32 hit points alone give ~2e-5 rad for r = R/50). scene.cl uses it for
 * tubes thinner than (R + r)/10; torus_normal below serves the others (≤ 2.3e-6 rad). */
PYRT_FN vec3 torus_normal_refined(pyrt_local_ray lr, realv tl, pyrt_lrec prm)
{
    widev ra = lrec_at_w(prm, 0), rt = lrec_at_w(prm, 1);
    widev t = pyrt_widen(tl);
    wvec3 o = lr.ow, d = lr.dw;
    wvec3 p = w3_madd(o, t, d);
    widev rho = pyrt_sqrt_w(p.x * p.x + p.z * p.z);
    widev g = (rho - ra) * (rho - ra) + p.y * p.y - rt * rt;
    widev gp = (widev)2.0 * ((rho - ra) * (p.x * d.x + p.z * d.z) / rho + p.y * d.y);
    t = rho > (widev)0.0 && gp != (widev)0.0 ? t - g / gp : t;
    p = w3_madd(o, t, d);
    rho = pyrt_sqrt_w(p.x * p.x + p.z * p.z);
    widev k = rho > (widev)0.0 ? ra / rho : (widev)0.0;
    return v3_of(w3(p.x - k * p.x, p.y, p.z - k * p.z));
}

/* p: the hit point relative to the centre, object space. */
PYRT_FN vec3 torus_normal(vec3 p, idxv part, pyrt_lrec prm)
{
    realv ra = lrec_at(prm, 0);
    realv rho = pyrt_sqrt(p.x * p.x + p.z * p.z);
    realv k = rho > R(0.0) ? ra / rho : (realv)R(0.0);
    return v3(p.x - k * p.x, p.y, p.z - k * p.z);
}

PYRT_FN vec2 torus_uv(vec3 p, idxv part, pyrt_lrec prm)
{
    realv ra = lrec_at(prm, 0);
    realv rho = pyrt_sqrt(p.x * p.x + p.z * p.z);
    realv u = pyrt_atan2(p.x, p.z) * (R(0.5) / PYRT_PI);
    realv v = pyrt_atan2(p.y, rho - ra) * (R(0.5) / PYRT_PI);
    return v2(u < R(0.0) ? u + R(1.0) : u, v < R(0.0) ? v + R(1.0) : v);
}
