/* cone.cl: POV-Ray `cone { B, rB, C, rC [open] }`, a frustum whose radius runs linearly
 * from rB at B to rC at C (a radius may be 0: that end is a point), closed by cap discs
 * unless open. (Equal radii are sent to cylinder.cl by the host, as POV-Ray does.)
 *
 * Math: notes 5.2.8 restricted to the frustum. With va, Δ = O − B, k = (rC − rB)/‖C − B‖ and
 * the radius ρ(s) = rB + k·s at the height s = va·(P − B), the body is
 * ‖Δp + t·Dp‖² = ρ(s0 + t·ds)²: a = ‖Dp‖² − k²ds², h = Dp·Δp − k·ds·ρ(s0),
 * c = ‖Δp‖² − ρ(s0)². The other nappe of the double cone lies beyond the apex, outside
 * 0 ≤ s ≤ ‖C − B‖; a root is kept only when its hit point P(t) lies in that range (ERRATA
 * 5.2.8: the hit point is tested, not the ray origin).
 * Numerics: origin moved near the centre first, then the quadratic of roots.h.
 * Parameters: B.xyz, va.xyz, height, rB, rC. Parts: 0 body, 1 base cap, 2 end cap.
 * Normal of the body: the radial unit vector minus k·va (outward, tilted by the slope).
 * uv: as the cylinder's.
 */
#include "common/hit.h"
#include "common/roots.h"

inline void cone_crossings(real3 o, real3 d, __global const real *prm, bool open,
                           pyrt_crossings *out)
{
    real3 base = (real3)(prm[0], prm[1], prm[2]);
    real3 va = (real3)(prm[3], prm[4], prm[5]);
    real height = prm[6], r_base = prm[7], r_cap = prm[8];
    real k = (r_cap - r_base) / height;
    real t0 = pyrt_nearest_t(o, d, base + (R(0.5) * height) * va);
    real3 delta = (o + t0 * d) - base;
    real s0 = dot(delta, va), ds = dot(d, va);
    real3 dp = d - ds * va, deltap = delta - s0 * va;
    real rho0 = r_base + k * s0;
    real t1, t2;
    if (pyrt_solve_quadratic(dot(dp, dp) - k * k * ds * ds, dot(dp, deltap) - k * ds * rho0,
                             dot(deltap, deltap) - rho0 * rho0, &t1, &t2)) {
        real s1 = s0 + t1 * ds, s2 = s0 + t2 * ds;
        if (s1 >= R(0.0) && s1 <= height)
            pyrt_crossings_push(out, t0 + t1, 0);
        if (s2 >= R(0.0) && s2 <= height)
            pyrt_crossings_push(out, t0 + t2, 0);
    }
    if (open || ds == R(0.0))
        return;
    for (int cap = 0; cap < 2; cap++) {
        real radius = cap ? r_cap : r_base;
        if (radius <= R(0.0))
            continue;
        real tc = ((cap ? height : R(0.0)) - s0) / ds;
        real3 across = deltap + tc * dp;
        if (dot(across, across) <= radius * radius)
            pyrt_crossings_push(out, t0 + tc, 1 + cap);
    }
}

inline real3 cone_normal(real3 p, int part, __global const real *prm)
{
    real3 va = (real3)(prm[3], prm[4], prm[5]);
    if (part == 1)
        return -va;
    if (part == 2)
        return va;
    real3 rel = p - (real3)(prm[0], prm[1], prm[2]);
    real3 across = rel - dot(rel, va) * va;
    real len = length(across);
    real3 radial = len > R(0.0) ? across / len : (real3)(R(0.0), R(0.0), R(0.0));
    real k = (prm[8] - prm[7]) / prm[6];
    return radial - k * va;
}

inline real2 cone_uv(real3 p, int part, __global const real *prm)
{
    real3 va = (real3)(prm[3], prm[4], prm[5]);
    real3 rel = p - (real3)(prm[0], prm[1], prm[2]);
    real s = dot(rel, va);
    real3 across = rel - s * va;
    real turn = pyrt_turn_fraction(across, va);
    if (part == 0)
        return (real2)(turn, s / prm[6]);
    return (real2)(turn, length(across) / (part == 1 ? prm[7] : prm[8]));
}
