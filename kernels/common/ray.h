/* common/ray.h: the ray every intersection routine takes.
 *
 * A ray is P(t) = o + t·d with d of any non-zero length, so t is measured in units of |d|
 * (the convention of Open3D, Embree and POV-Ray's object space). A hit counts when
 * t_min < t < t_max, with NaN-aware comparisons so that a NaN t never counts.
 */
#ifndef PYRT_RAY_H
#define PYRT_RAY_H

#include "common/vec.h"

typedef struct {
    real3 o;
    real3 d;
    real t_min;
    real t_max;
} pyrt_ray;

inline pyrt_ray pyrt_ray_make(real3 o, real3 d, real t_min, real t_max)
{
    pyrt_ray r;
    r.o = o;
    r.d = d;
    r.t_min = t_min;
    r.t_max = t_max;
    return r;
}

inline real3 pyrt_ray_at(pyrt_ray r, real t) { return r.o + t * r.d; }

/* A NaN t, or one outside the open window, is rejected. */
inline bool pyrt_t_in_window(real t, real t_min, real t_max) { return t > t_min && t < t_max; }

/* A ray with a non-finite component or a zero direction can hit nothing. */
inline bool pyrt_ray_valid(pyrt_ray r)
{
    return pyrt_isfinite3(r.o) && pyrt_isfinite3(r.d) && (r.d.x != R(0.0) || r.d.y != R(0.0) || r.d.z != R(0.0));
}

#endif /* PYRT_RAY_H */

#ifndef PYRT_RAY_RECENTRE
#define PYRT_RAY_RECENTRE
/* The parameter of the point of the line nearest `centre`. Solving a quadric from o + t0·d
 * instead of o keeps every coefficient at the object's scale, so a far origin costs no
 * digits to cancellation (the quadric's t is then t0 + t'). */
inline real pyrt_nearest_t(real3 o, real3 d, real3 centre)
{
    return dot(centre - o, d) / dot(d, d);
}
#endif
