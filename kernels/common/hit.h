/* common/hit.h: the crossings one analytic primitive reports, shared by the closest-hit,
 * any-hit, count and list epilogs in scene.cl.
 *
 * A primitive's routine reports every crossing of the whole line with its surface, in the
 * local t of pyrt_local_ray (unrestricted, unsorted), each with a part index (the box face,
 * the cylinder body or cap, ...). Slots are fixed per primitive (slot j always means the same
 * candidate) and an empty slot holds NaN, which no window accepts, so the epilogs treat all
 * four slots alike, with no branch.
 */
#ifndef PYRT_HIT_H
#define PYRT_HIT_H

#include "common/ray.h"

#define PYRT_MAX_CROSSINGS 4

typedef struct {
    realv t0, t1, t2, t3;
    idxv p0, p1, p2, p3;
} pyrt_crossings;

PYRT_FN void pyrt_crossings_clear(pyrt_crossings *c)
{
    c->t0 = c->t1 = c->t2 = c->t3 = (realv)NAN;
    c->p0 = c->p1 = c->p2 = c->p3 = (idxv)0;
}

/* Slot j's t and part, for code that loops over slots. */
PYRT_FN realv pyrt_slot_t(const pyrt_crossings *c, int j)
{
    return j == 0 ? c->t0 : (j == 1 ? c->t1 : (j == 2 ? c->t2 : c->t3));
}
PYRT_FN idxv pyrt_slot_part(const pyrt_crossings *c, int j)
{
    return j == 0 ? c->p0 : (j == 1 ? c->p1 : (j == 2 ? c->p2 : c->p3));
}

/* Each lane's own object's parameters, for the surface stage (normal and uv): field i of the
 * record at base + offset, per lane. The crossing routines read one object's parameters,
 * the same in every lane, as plain reals (prm[i]). */
typedef struct {
    __global const wide *base;
    idxv offset;
    int uniform; /* ≥ 0: every lane's offset is this one (plain loads, no gather) */
} pyrt_lrec;

PYRT_FN realv lrec_at(pyrt_lrec q, int i)
{
    return q.uniform >= 0 ? (realv)(real)q.base[q.uniform + i]
                          : pyrt_narrow(pyrt_gather_wide(q.base + i, q.offset));
}
PYRT_FN widev lrec_at_w(pyrt_lrec q, int i)
{
    return q.uniform >= 0 ? (widev)q.base[q.uniform + i] : pyrt_gather_wide(q.base + i, q.offset);
}
PYRT_FN vec3 lrec_v3(pyrt_lrec q, int i)
{
    return v3(lrec_at(q, i), lrec_at(q, i + 1), lrec_at(q, i + 2));
}

#endif /* PYRT_HIT_H */
