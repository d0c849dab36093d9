/* cylinder.cl: POV-Ray `cylinder { B, C, r [open] }`, closed by two cap discs unless open.
 *
 * Math: notes 5.2.9 with ERRATA: with the unit axis va and Δ = O − B, the body is
 * a·t² + 2h·t + c = 0 for a = ‖Dp‖², h = Dp·Δp, c = ‖Δp‖² − r², where Xp = X − (X·va)va is
 * the part across the axis; a body root counts when 0 ≤ va·(P − B) ≤ ‖C − B‖. The caps are
 * the discs of radius r at both ends.
 * Numerics: the origin is moved to the point of the line nearest the cylinder's centre first
 * (pyrt_nearest_t), then the quadratic of roots.h. A ray parallel to the axis (a = 0) meets
 * only the caps.
 * Parameters: B.xyz, va.xyz, height ‖C − B‖, r. Parts: 0 body, 1 base cap (at B), 2 end cap.
 * uv: body (turn around the axis in [0, 1), height fraction); caps (turn, ρ / r).
 */
#include "common/hit.h"
#include "common/roots.h"

inline void cylinder_crossings(real3 o, real3 d, __global const real *prm, bool open,
                               pyrt_crossings *out)
{
    real3 base = (real3)(prm[0], prm[1], prm[2]);
    real3 va = (real3)(prm[3], prm[4], prm[5]);
    real height = prm[6], radius = prm[7];
    real t0 = pyrt_nearest_t(o, d, base + (R(0.5) * height) * va);
    real3 delta = (o + t0 * d) - base;
    real s0 = dot(delta, va), ds = dot(d, va);
    real3 dp = d - ds * va, deltap = delta - s0 * va;
    real t1, t2;
    if (pyrt_solve_quadratic(dot(dp, dp), dot(dp, deltap), dot(deltap, deltap) - radius * radius,
                             &t1, &t2)) {
        real s1 = s0 + t1 * ds, s2 = s0 + t2 * ds;
        if (s1 >= R(0.0) && s1 <= height)
            pyrt_crossings_push(out, t0 + t1, 0);
        if (s2 >= R(0.0) && s2 <= height)
            pyrt_crossings_push(out, t0 + t2, 0);
    }
    if (open || ds == R(0.0))
        return;
    for (int cap = 0; cap < 2; cap++) {
        real tc = ((cap ? height : R(0.0)) - s0) / ds;
        real3 across = deltap + tc * dp;
        if (dot(across, across) <= radius * radius)
            pyrt_crossings_push(out, t0 + tc, 1 + cap);
    }
}

inline real3 cylinder_normal(real3 p, int part, __global const real *prm)
{
    real3 va = (real3)(prm[3], prm[4], prm[5]);
    if (part == 1)
        return -va;
    if (part == 2)
        return va;
    real3 rel = p - (real3)(prm[0], prm[1], prm[2]);
    return rel - dot(rel, va) * va;
}

inline real2 cylinder_uv(real3 p, int part, __global const real *prm)
{
    real3 va = (real3)(prm[3], prm[4], prm[5]);
    real3 rel = p - (real3)(prm[0], prm[1], prm[2]);
    real s = dot(rel, va);
    real3 across = rel - s * va;
    real turn = pyrt_turn_fraction(across, va);
    if (part == 0)
        return (real2)(turn, s / prm[6]);
    return (real2)(turn, length(across) / prm[7]);
}
