/* sphere.cl: POV-Ray `sphere { C, r }`.
 *
 * Math: notes 5.2.1 with ERRATA (t = −D·(O−C) ± √((D·(O−C))² − ‖O−C‖² + r²) for unit D; here
 * D is not unit, so a·t² + 2h·t + c = 0 with a = D·D, h = D·(O−C), c = ‖O−C‖² − r²).
 * Numerics: the origin is first moved to the point of the line nearest C, where h ≈ 0 and
 * c ≈ (distance of the line from C)² − r², so the discriminant carries no cancellation from
 * a far origin; then the cancellation-free quadratic of roots.h.
 * Parameters (prm): C.xyz, r. Part 0. uv: u = atan2(x, z)/2π in [0, 1), v = acos(y/r)/π
 * (object space, relative to C).
 */
#include "common/hit.h"
#include "common/roots.h"

inline void sphere_crossings(real3 o, real3 d, __global const real *prm, pyrt_crossings *out)
{
    real3 c = (real3)(prm[0], prm[1], prm[2]);
    real radius = prm[3];
    real t0 = pyrt_nearest_t(o, d, c);
    real3 oc = (o + t0 * d) - c;
    real t1, t2;
    if (pyrt_solve_quadratic(dot(d, d), dot(d, oc), dot(oc, oc) - radius * radius, &t1, &t2)) {
        pyrt_crossings_push(out, t0 + t1, 0);
        pyrt_crossings_push(out, t0 + t2, 0);
    }
}

inline real3 sphere_normal(real3 p, int part, __global const real *prm)
{
    return p - (real3)(prm[0], prm[1], prm[2]);
}

inline real2 sphere_uv(real3 p, int part, __global const real *prm)
{
    real3 q = (p - (real3)(prm[0], prm[1], prm[2])) / prm[3];
    real u = atan2(q.x, q.z) / (R(2.0) * PYRT_PI);
    u = u < R(0.0) ? u + R(1.0) : u;
    return (real2)(u, acos(clamp(q.y, R(-1.0), R(1.0))) / PYRT_PI);
}
