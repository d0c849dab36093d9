/* common/roots.h: the quadratic a·t² + 2·h·t + c = 0 (note the half coefficient h).
 *
 * Its cancellation-free roots q = −(h + sign(h)·√(h² − a·c)), t1 = q / a, t2 = c / q never
 * subtract two nearly equal numbers (the textbook (−b ± √disc)/2a does, for the root nearer
 * zero); common/frustum.h and infinite.cl write that form out, since which double roots
 * count differs between shapes. Callers first move the ray origin next to the object
 * (pyrt_local_ray), so h² and a·c are of the object's size and their difference keeps its
 * digits even for origins far away.
 */
#ifndef PYRT_ROOTS_H
#define PYRT_ROOTS_H

#include "common/math.h"

/* The two roots for a ray already moved next to the centre of a shape of about the origin's
 * size (pyrt_local_ray): there |h| is at most of the order of √(h² − a·c) or the roots are of the
 * shape's size, so the textbook (−h ± √disc)/a loses no more than a rounding of the local
 * origin, and with 1/a at hand (inv_a) nothing waits on a division after the square root. */
PYRT_FN void pyrt_solve_quadratic_local(realv a, realv inv_a, realv h, realv c, realv *t1,
                                        realv *t2)
{
    realv disc = h * h - a * c;
    realv s = pyrt_sqrt(pyrt_max(disc, (realv)R(0.0)));
    maskv ok = disc > R(0.0) && a != R(0.0);
    *t1 = ok ? (-h - s) * inv_a : (realv)NAN;
    *t2 = ok ? (-h + s) * inv_a : (realv)NAN;
}

#endif /* PYRT_ROOTS_H */
