"""Bounding volume hierarchies over triangles, built without a Python loop per node.

A linear BVH (Lauterbach et al. 2009, Karras 2012): triangles sorted along a 63-bit Morton curve
of their centroids; each node splits its contiguous range where the highest differing bit of
the range's first and last codes flips (found for every node of a level at once with one
``searchsorted``), ranges of at most ``LEAF_SIZE`` triangles become leaves, and boxes are formed
bottom-up level by level. Cost: a sort plus one vectorised pass per tree level.

Layout (pack.py places it in the kernels' node records, kernels/triangle.cl): node k has the
box ``box[k] = (lo xyz, hi xyz)`` and ``node[k] = (a, b)``: an inner node has children a and
b (b > 0); a leaf holds the ``-b`` triangles a, a + 1, … of the reordered triangle list. The
root is node 0. ``order[i]`` is the original index of reordered triangle i.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

LEAF_SIZE = 8
MAX_DEPTH = 127  # the traversal stack (kernels/triangle.cl, PYRT_BVH_STACK) holds 128
_BITS = 21  # per axis: 63-bit Morton codes


@dataclass
class BVH:
    box: np.ndarray    # (N, 6) float64: lo xyz, hi xyz
    node: np.ndarray   # (N, 2) int32
    order: np.ndarray  # (F,) int64: reordered triangle i is original triangle order[i]
    depth: int = 1     # levels, the root's included


def _spread(v: np.ndarray) -> np.ndarray:
    """Insert two zero bits between the low 21 bits of v (uint64)."""
    v = v & np.uint64(0x1FFFFF)
    for shift, mask in ((32, 0x1F00000000FFFF), (16, 0x1F0000FF0000FF), (8, 0x100F00F00F00F00F),
                        (4, 0x10C30C30C30C30C3), (2, 0x1249249249249249)):
        v = (v | (v << np.uint64(shift))) & np.uint64(mask)
    return v


def morton_codes(points: np.ndarray) -> np.ndarray:
    lo = points.min(axis=0)
    extent = np.maximum(points.max(axis=0) - lo, 1e-300)
    q = np.clip((points - lo) / extent * ((1 << _BITS) - 1), 0, (1 << _BITS) - 1)
    q = q.astype(np.uint64)
    return (_spread(q[:, 0]) << np.uint64(2)) | (_spread(q[:, 1]) << np.uint64(1)) | _spread(
        q[:, 2])


def _highest_bit(x: np.ndarray) -> np.ndarray:
    """floor(log2(x)) for uint64 x > 0, exactly (float64 rounds above 2**53)."""
    hi = (x >> np.uint64(32)).astype(np.float64)
    lo = (x & np.uint64(0xFFFFFFFF)).astype(np.float64)
    return np.where(hi > 0, 32 + np.floor(np.log2(np.maximum(hi, 1))),
                    np.floor(np.log2(np.maximum(lo, 1)))).astype(np.int64)


def build(triangles: np.ndarray) -> BVH:
    """The BVH of ``triangles`` (F, 3, 3) float (F ≥ 1); boxes in float64."""
    tri = np.asarray(triangles)
    # elementwise over the 3 vertices: a reduction over the middle axis is 10x slower
    tri_lo = np.minimum(np.minimum(tri[:, 0], tri[:, 1]), tri[:, 2]).astype(np.float64)
    tri_hi = np.maximum(np.maximum(tri[:, 0], tri[:, 1]), tri[:, 2]).astype(np.float64)
    return build_boxes(tri_lo, tri_hi)


def build_boxes(lo: np.ndarray, hi: np.ndarray, leaf_size: int = LEAF_SIZE) -> BVH:
    """The BVH of items with boxes ``lo``, ``hi`` (F, 3) float64 (F ≥ 1), sorted by the Morton
    codes of the box centres."""
    lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
    n = len(lo)
    codes = morton_codes((lo + hi) * 0.5)
    order = np.argsort(codes, kind="stable")
    codes = codes[order]
    lo, hi = lo[order], hi[order]

    # top-down, one level at a time: every node is a range [start, stop) of sorted items
    starts, stops = [np.array([0])], [np.array([n])]
    level_start, level_stop, level_id = starts[0], stops[0], np.array([0])
    count = 1
    inner_levels = []
    while True:
        size = level_stop - level_start
        inner = size > leaf_size
        if not inner.any():
            break
        s, e, ids = level_start[inner], level_stop[inner], level_id[inner]
        first, last = codes[s], codes[e - 1]
        same = first == last
        diff = np.where(same, np.uint64(1), first ^ last)
        bit = _highest_bit(diff).astype(np.uint64)
        probe = ((first >> bit) | np.uint64(1)) << bit
        split = np.searchsorted(codes, probe, side="left")
        split = np.where(same, (s + e) // 2, np.clip(split, s + 1, e - 1))
        m = len(s)
        left = count + np.arange(m) * 2
        right = left + 1
        count += 2 * m
        inner_levels.append((ids, left, right))
        level_start = np.concatenate([s, split])
        level_stop = np.concatenate([split, e])
        level_id = np.concatenate([left, right])
        starts.append(level_start)
        stops.append(level_stop)
    all_ids = np.concatenate([np.array([0])] +
                             [np.concatenate([lv[1], lv[2]]) for lv in inner_levels])
    all_start = np.concatenate(starts)
    all_stop = np.concatenate(stops)
    node = np.zeros((count, 2), np.int64)
    box = np.empty((count, 6))
    is_leaf = np.ones(count, bool)
    for ids, left, right in inner_levels:
        is_leaf[ids] = False
        node[ids, 0] = left
        node[ids, 1] = right
    start_of = np.empty(count, np.int64)
    stop_of = np.empty(count, np.int64)
    start_of[all_ids] = all_start
    stop_of[all_ids] = all_stop
    leaves = np.flatnonzero(is_leaf)
    node[leaves, 0] = start_of[leaves]
    node[leaves, 1] = start_of[leaves] - stop_of[leaves]  # −count
    # leaf boxes: the leaves' ranges tile [0, n) in start order
    by_start = leaves[np.argsort(start_of[leaves], kind="stable")]
    cuts = start_of[by_start]
    box[by_start, :3] = np.minimum.reduceat(lo, cuts, axis=0)
    box[by_start, 3:] = np.maximum.reduceat(hi, cuts, axis=0)
    for ids, left, right in reversed(inner_levels):  # deepest level first
        box[ids, :3] = np.minimum(box[left, :3], box[right, :3])
        box[ids, 3:] = np.maximum(box[left, 3:], box[right, 3:])
    box, node = _depth_first(box, node, is_leaf, start_of, stop_of)
    return BVH(box, node.astype(np.int32), order, len(inner_levels) + 1)


def _depth_first(box, node, is_leaf, start_of, stop_of):
    """The nodes renumbered so that sibling pairs lie in the depth-first order of their
    parents (a pair stays adjacent: the walk reads both children from one cache line), so that
    a walk down the tree reads nearby records, not one level's nodes spread over the whole
    array as levels built breadth-first leave them (icosphere sub 8: +38 % closest hits for
    +15 % build time)."""
    inner = np.flatnonzero(~is_leaf)
    # pre-order of the parents: by range start, the larger (enclosing) range first
    parents = inner[np.lexsort((-stop_of[inner], start_of[inner]))]
    new = np.empty(len(node), np.int64)
    new[0] = 0
    j = np.arange(len(parents))
    new[node[parents, 0]] = 1 + 2 * j
    new[node[parents, 1]] = 2 + 2 * j
    out_node = np.empty_like(node)
    out_box = np.empty_like(box)
    out_node[new] = node
    out_box[new] = box
    moved = ~is_leaf
    out_node[new[moved], 0] = new[node[moved, 0]]
    out_node[new[moved], 1] = new[node[moved, 1]]
    return out_box, out_node
