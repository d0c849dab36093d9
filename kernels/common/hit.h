/* common/hit.h: the crossings one analytic primitive reports, shared by the closest-hit,
 * any-hit, count and list epilogs in scene.cl.
 *
 * A primitive's routine reports every crossing of the whole line o + t·d with its surface
 * (t unrestricted, unsorted, at most PYRT_MAX_CROSSINGS) with a part index (the box face,
 * the cylinder body or cap, ...). The epilogs keep those with t_min < t < t_max.
 */
#ifndef PYRT_HIT_H
#define PYRT_HIT_H

#include "common/ray.h"

#define PYRT_MAX_CROSSINGS 4

typedef struct {
    real t[PYRT_MAX_CROSSINGS];
    int part[PYRT_MAX_CROSSINGS];
    int n;
} pyrt_crossings;

inline void pyrt_crossings_clear(pyrt_crossings *c) { c->n = 0; }

inline void pyrt_crossings_push(pyrt_crossings *c, real t, int part)
{
    if (c->n < PYRT_MAX_CROSSINGS && isfinite(t)) {
        c->t[c->n] = t;
        c->part[c->n] = part;
        c->n++;
    }
}

#endif /* PYRT_HIT_H */
