/* sphere.cl: POV-Ray `sphere { C, r }`.
 *
 * Math: notes 5.2.1 with ERRATA (t = −D·(O−C) ± √((D·(O−C))² − ‖O−C‖² + r²) for unit D; here
 * D is not unit, so a·t² + 2h·t + c = 0 with a = D·D, h = D·(O−C), c = ‖O−C‖² − r²).
 * Numerics: the local ray (common/ray.h) starts at the point of the line nearest C, where
 * h ≈ 0 and c ≈ (distance of the line from C)² − r², so the discriminant carries no
 * cancellation from a far origin; then the cancellation-free quadratic of roots.h.
 * Record: reference point C; parameters: r. Part 0, slots 0 and 1.
 * uv (object space, relative to C): u = atan2(x, z)/2π in [0, 1), v = acos(y/r)/π.
 */
#include "common/hit.h"
#include "common/roots.h"

PYRT_FN void sphere_crossings(pyrt_local_ray lr, __global const wide *prm, int flags,
                              pyrt_crossings *out)
{
    real radius = prm[0];
    realv a = v3_dot(lr.d, lr.d);
    pyrt_solve_quadratic_local(a, R(1.0) / a, v3_dot(lr.d, lr.o),
                               v3_dot(lr.o, lr.o) - radius * radius, &out->t0, &out->t1);
}

/* p: the hit point relative to C. */
PYRT_FN vec3 sphere_normal(vec3 p, idxv part, pyrt_lrec prm) { return p; }

PYRT_FN vec2 sphere_uv(vec3 p, idxv part, pyrt_lrec prm)
{
    /* both angles are ratios of p's components: no division by r (acos(y/r) = atan2 of
     * √(x² + z²) and y, accurate at the poles too) */
    realv u = pyrt_atan2(p.x, p.z) * (R(0.5) / PYRT_PI);
    u = u < R(0.0) ? u + R(1.0) : u;
    return v2(u, pyrt_atan2(pyrt_sqrt(p.x * p.x + p.z * p.z), p.y) * (R(1.0) / PYRT_PI));
}
