/* common/roots.h: the cancellation-free quadratic.
 *
 * a·t² + 2·h·t + c = 0 (note the half coefficient h) has the roots
 *   q = −(h + sign(h)·√(h² − a·c)),  t1 = q / a,  t2 = c / q,
 * which never subtract two nearly equal numbers (the textbook (−b ± √disc)/2a does, for the
 * root nearer zero). Callers first move the ray origin to the point of the line nearest the
 * object (see pyrt_recentre in scene.cl), so h² and a·c are of the object's size and their
 * difference keeps its digits even for origins far away.
 */
#ifndef PYRT_ROOTS_H
#define PYRT_ROOTS_H

#include "common/real.h"

/* Returns the number of real roots (0 or 2; a double root counts as none, a tangent ray
 * touches without crossing). Roots come back in t1 <= t2. */
inline int pyrt_solve_quadratic(real a, real h, real c, real *t1, real *t2)
{
    if (a == R(0.0))
        return 0;
    real disc = h * h - a * c;
    if (!(disc > R(0.0)))
        return 0;
    real s = sqrt(disc);
    real q = -(h + copysign(s, h));
    if (q == R(0.0))
        return 0;
    real r1 = q / a;
    real r2 = c / q;
    *t1 = fmin(r1, r2);
    *t2 = fmax(r1, r2);
    return 2;
}

#endif /* PYRT_ROOTS_H */
