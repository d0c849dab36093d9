/* bvh_build.cl: the split of every node of one BVH level by the surface area heuristic
 * (pyrt/bvh.py builds a tree top-down, one launch per level; float32 whatever the query's
 * precision: the boxes that the walk tests are formed afterwards, in float64, from the
 * triangles themselves).
 *
 * Items are 8 floats each (read with vload8: numpy aligns rows to 4 bytes, not 32): box lo
 * xyz, hi xyz, the item's index (an int in a float's bits) and padding. A work-item takes one
 * node, the items [start, stop), and the bounds of their box centres (from the parent's
 * split; NaN for the root, whose work-item finds them): it bins the centres along the axis
 * where those bounds are longest (up to PYRT_SAH_BINS bins), finds the bin boundary where
 * N_L·A_L + N_R·A_R is least (A: a child's box surface area, N: its items; Wald 2007) and
 * partitions the node's items in place around it, so that both children are contiguous
 * ranges again. Where every centre coincides (or the level asks for it, to bound the depth)
 * the node splits at its middle, items left as they are. One axis, not three: a third of the
 * binning; on the 1.3M-face icosphere the tree's SAH cost is 0.90 of the Morton tree's,
 * against 0.86 for a (slow, Python) builder sweeping all three axes.
 * Outputs per node: the split position (first item of the right child); the split's cost
 * relative to the node's own area, (N_L·A_L + N_R·A_R) / A, INFINITY for a middle split; the
 * centre bounds of both children (lo xyz, hi xyz each; a middle split passes its own); and
 * the boxes of both children, the min and max of their items' boxes (NaN for a middle split:
 * the host forms those), so that the host need not reduce over the items again.
 */
#include "common/real.h"

#define PYRT_SAH_BINS 32

/* pyrt/bvh.py builds it as float32 (real is float): three and eight of them */
typedef PYRT_CAT(PYRT_REAL_T, 3) real3;
typedef PYRT_CAT(PYRT_REAL_T, 8) real8;

/* Lane-wise min and max of boxes and centres, which hold no NaN: fmin and fmax, which PoCL
 * calls out of line, cost the binning loop a call an update. */
PYRT_FN real3 pyrt_min3(real3 a, real3 b) { return a < b ? a : b; }
PYRT_FN real3 pyrt_max3(real3 a, real3 b) { return a > b ? a : b; }

/* Item k of `items` (8 reals: box lo, hi, 2 spare), read and written in place: vload8 and
 * vstore8 are calls too. Aligned to a real only (a buffer on numpy's memory need not be
 * aligned to a real8: aligned loads of one faulted). */
typedef real8 __attribute__((aligned(sizeof(real)))) pyrt_real8_unaligned;
#define PYRT_ITEM(items, k) (*(__global pyrt_real8_unaligned *)((items) + 8 * (size_t)(k)))

/* Half the surface area of box lo, hi with lengths in units of 1 / inv (the node's largest
 * extent: areas of boxes 1e19 across would overflow a float32) */
PYRT_FN real pyrt_half_area(real3 lo, real3 hi, real inv)
{
    real3 e = pyrt_max3(hi - lo, (real3)(R(0.0))) * inv;
    return e.x * e.y + e.y * e.z + e.z * e.x;
}

/* The bin of centre coordinate c: one routine for binning and partitioning, so that both
 * classify an item alike. */
PYRT_FN int pyrt_sah_bin(real c, real lo, real scale, int n_bins)
{
    int b = (int)((c - lo) * scale);
    return b < 0 ? 0 : (b >= n_bins ? n_bins - 1 : b);
}

PYRT_FN real pyrt_axis(real3 v, int axis)
{
    return axis == 0 ? v.x : (axis == 1 ? v.y : v.z);
}

typedef struct {
    real3 lo, hi, c_lo, c_hi; /* the items' boxes, their centres */
    int n;
} pyrt_sah_bin_t;

PYRT_FN void pyrt_bin_clear(pyrt_sah_bin_t *b)
{
    b->lo = b->c_lo = (real3)(INFINITY);
    b->hi = b->c_hi = (real3)(-INFINITY);
    b->n = 0;
}

PYRT_FN void pyrt_bin_merge(pyrt_sah_bin_t *into, const pyrt_sah_bin_t *b)
{
    into->lo = pyrt_min3(into->lo, b->lo);
    into->hi = pyrt_max3(into->hi, b->hi);
    into->c_lo = pyrt_min3(into->c_lo, b->c_lo);
    into->c_hi = pyrt_max3(into->c_hi, b->c_hi);
    into->n += b->n;
}

PYRT_FN void pyrt_store_bounds(__global real *out, real3 lo, real3 hi)
{
    vstore3(lo, 0, out);
    vstore3(hi, 1, out);
}

__kernel void bvh_split_level(__global real *items, __global const int *node_start,
                              __global const int *node_stop, __global const real *centre_bounds,
                              __global const uchar *middle, __global int *split_out,
                              __global real *cost_out, __global real *child_bounds,
                              __global real *child_boxes, const int n_nodes)
{
    int g = get_global_id(0);
    if (g >= n_nodes)
        return;
    int s = node_start[g], e = node_stop[g], n = e - s;
    real3 c_lo = vload3(0, centre_bounds + 6 * g), c_hi = vload3(1, centre_bounds + 6 * g);
    if (isnan(c_lo.x)) { /* the root's: not known yet (a pass here costs less than numpy's) */
        c_lo = (real3)(INFINITY);
        c_hi = (real3)(-INFINITY);
        for (int k = s; k < e; k++) {
            real8 it = PYRT_ITEM(items, k);
            real3 c = (it.s012 + it.s345) * R(0.5);
            c_lo = pyrt_min3(c_lo, c);
            c_hi = pyrt_max3(c_hi, c);
        }
    }
    real3 ext = c_hi - c_lo;
    int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
    real extent = pyrt_axis(ext, axis), c0 = pyrt_axis(c_lo, axis);
    split_out[g] = s + n / 2;
    cost_out[g] = INFINITY;
    pyrt_store_bounds(child_bounds + 12 * g, c_lo, c_hi);
    pyrt_store_bounds(child_bounds + 12 * g + 6, c_lo, c_hi);
    pyrt_store_bounds(child_boxes + 12 * g, (real3)(NAN), (real3)(NAN));
    pyrt_store_bounds(child_boxes + 12 * g + 6, (real3)(NAN), (real3)(NAN));
    if (middle[g] || n < 2 || !(extent > R(0.0)) || !isfinite(extent))
        return;
    int n_bins = n < 4 ? 4 : (n > PYRT_SAH_BINS ? PYRT_SAH_BINS : n);
    /* a little under n_bins / extent, so that the largest centre falls in the last bin */
    real scale = (real)n_bins * R(0.99999) / extent;
    /* two sets of bins, for even and odd items: consecutive items often fall in one bin, and
     * a single set made each update wait for the one before */
    pyrt_sah_bin_t bins[2][PYRT_SAH_BINS];
    for (int b = 0; b < n_bins; b++) {
        pyrt_bin_clear(&bins[0][b]);
        pyrt_bin_clear(&bins[1][b]);
    }
    for (int k = s; k < e; k++) {
        real8 it = PYRT_ITEM(items, k);
        real3 lo = it.s012, hi = it.s345, c = (lo + hi) * R(0.5);
        pyrt_sah_bin_t *b = &bins[k & 1][pyrt_sah_bin(pyrt_axis(c, axis), c0, scale, n_bins)];
        b->lo = pyrt_min3(b->lo, lo);
        b->hi = pyrt_max3(b->hi, hi);
        b->c_lo = pyrt_min3(b->c_lo, c);
        b->c_hi = pyrt_max3(b->c_hi, c);
        b->n++;
    }
    pyrt_sah_bin_t all;
    pyrt_bin_clear(&all);
    for (int b = 0; b < n_bins; b++) {
        pyrt_bin_merge(&bins[0][b], &bins[1][b]);
        pyrt_bin_merge(&all, &bins[0][b]);
    }
    real3 size = all.hi - all.lo;
    real inv = R(1.0) / fmax(fmax(size.x, size.y), size.z);
    if (!(inv > R(0.0)) || !isfinite(inv))
        return;
    /* the right side for a split after bin b, swept from the right (kept in bins[1][b]) */
    pyrt_sah_bin_t acc;
    pyrt_bin_clear(&acc);
    for (int b = n_bins - 1; b > 0; b--) {
        pyrt_bin_merge(&acc, &bins[0][b]);
        bins[1][b - 1] = acc;
    }
    real best = INFINITY;
    int best_bin = -1;
    pyrt_bin_clear(&acc);
    for (int b = 0; b < n_bins - 1; b++) {
        pyrt_bin_merge(&acc, &bins[0][b]);
        int rn = bins[1][b].n;
        if (acc.n == 0 || rn == 0)
            continue;
        real cost = (real)acc.n * pyrt_half_area(acc.lo, acc.hi, inv) +
                     (real)rn * pyrt_half_area(bins[1][b].lo, bins[1][b].hi, inv);
        if (cost < best) {
            best = cost;
            best_bin = b;
        }
    }
    if (best_bin < 0)
        return;
    /* items of bins ≤ best_bin first (Hoare's scheme: each item read once from either end) */
    int i = s, j = e - 1;
    while (i <= j) {
        real8 it = PYRT_ITEM(items, i);
        real c = pyrt_axis((it.s012 + it.s345) * R(0.5), axis);
        if (pyrt_sah_bin(c, c0, scale, n_bins) <= best_bin) {
            i++;
        } else {
            PYRT_ITEM(items, i) = PYRT_ITEM(items, j);
            PYRT_ITEM(items, j) = it;
            j--;
        }
    }
    if (i == s || i == e)
        return; /* cannot happen (both sides counted items); the middle if it did */
    pyrt_sah_bin_t left;
    pyrt_bin_clear(&left);
    for (int b = 0; b <= best_bin; b++)
        pyrt_bin_merge(&left, &bins[0][b]);
    real area = pyrt_half_area(all.lo, all.hi, inv);
    split_out[g] = i;
    cost_out[g] = area > R(0.0) ? best / area : (real)n;
    pyrt_store_bounds(child_bounds + 12 * g, left.c_lo, left.c_hi);
    pyrt_store_bounds(child_bounds + 12 * g + 6, bins[1][best_bin].c_lo, bins[1][best_bin].c_hi);
    pyrt_store_bounds(child_boxes + 12 * g, left.lo, left.hi);
    pyrt_store_bounds(child_boxes + 12 * g + 6, bins[1][best_bin].lo, bins[1][best_bin].hi);
}
