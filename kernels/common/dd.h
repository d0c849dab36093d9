/* common/dd.h: double-double arithmetic in `wide` (a value is the unevaluated sum hi + lo,
 * about twice wide's digits), for the few answers that are ill-conditioned at the last bit of
 * their inputs: infinite.cl's cone in a float64 build, where a ray almost along a generator
 * moves its t by 1e-14 relative when the cone's cos²θ or the ray moves by one unit of double.
 * Error-free sums (Knuth's two-sum) and products (fma); the sums are the accurate kind that
 * keep their digits when hi parts cancel (Hida, Li and Bailey's QD library, "ieee add").
 */
#ifndef PYRT_DD_H
#define PYRT_DD_H

#include "common/math.h"

typedef struct {
    widev hi, lo;
} pyrt_dd;

PYRT_FN pyrt_dd dd(widev hi, widev lo)
{
    pyrt_dd r;
    r.hi = hi;
    r.lo = lo;
    return r;
}

/* a + b exactly, as s + e. */
PYRT_FN pyrt_dd dd_two_sum(widev a, widev b)
{
    widev s = a + b, z = s - a;
    return dd(s, (a - (s - z)) + (b - z));
}

/* a + b exactly when |a| ≥ |b|. */
PYRT_FN pyrt_dd dd_fast_two_sum(widev a, widev b)
{
    widev s = a + b;
    return dd(s, b - (s - a));
}

/* a·b exactly, as p + e. */
PYRT_FN pyrt_dd dd_two_prod(widev a, widev b)
{
    widev p = a * b;
    return dd(p, pyrt_fma_w(a, b, -p));
}

PYRT_FN pyrt_dd dd_add(pyrt_dd a, pyrt_dd b)
{
    pyrt_dd s = dd_two_sum(a.hi, b.hi), t = dd_two_sum(a.lo, b.lo);
    s = dd_fast_two_sum(s.hi, s.lo + t.hi);
    return dd_fast_two_sum(s.hi, s.lo + t.lo);
}

PYRT_FN pyrt_dd dd_neg(pyrt_dd a) { return dd(-a.hi, -a.lo); }

/* a·b for a wide b. */
PYRT_FN pyrt_dd dd_mul_w(pyrt_dd a, widev b)
{
    pyrt_dd p = dd_two_prod(a.hi, b);
    return dd_fast_two_sum(p.hi, p.lo + a.lo * b);
}

PYRT_FN pyrt_dd dd_mul(pyrt_dd a, pyrt_dd b)
{
    pyrt_dd p = dd_two_prod(a.hi, b.hi);
    return dd_fast_two_sum(p.hi, p.lo + (a.hi * b.lo + a.lo * b.hi));
}

/* Σ a_i·b_i over a 3-vector of doubles-doubles and one of wides. */
PYRT_FN pyrt_dd dd_dot_w(pyrt_dd ax, pyrt_dd ay, pyrt_dd az, wvec3 b)
{
    return dd_add(dd_add(dd_mul_w(ax, b.x), dd_mul_w(ay, b.y)), dd_mul_w(az, b.z));
}

/* r·p + t (a row of an affine map, all wide) with its rounding error: hi + lo. */
PYRT_FN pyrt_dd dd_affine_row(wvec3 r, wvec3 p, widev t)
{
    pyrt_dd s = dd_add(dd_two_prod(r.x, p.x), dd_two_prod(r.y, p.y));
    return dd_add(dd_add(s, dd_two_prod(r.z, p.z)), dd(t, (widev)0.0));
}

#endif /* PYRT_DD_H */
