"""Bounding volume hierarchies over triangles, built without a Python loop per node.

Two builders make the same kind of tree: every node a contiguous range of the reordered items,
built top-down one whole level at a time.

* ``"sah"`` (meshes, and the top level over objects): each node splits where the surface area
  heuristic says, binned (Wald 2007): a kernel (kernels/bvh_build.cl, on the CPU OpenCL
  device) bins the box centres of each node of a level along their longest axis, picks the
  cheapest bin boundary and partitions the node's items in place. A node of up to
  ``LEAF_SIZE`` items stays a leaf unless splitting it costs less, counting a node visit as
  ``SAH_NODE_COST`` face tests; in trees of more than ``SMALL_SPLITS_MAX`` items it stays a
  leaf.
* ``"morton"`` (where no CPU OpenCL device exists): a linear BVH (Lauterbach et al. 2009,
  Karras 2012): items sorted along a 63-bit Morton curve of their centres; each node splits
  its range where the highest differing bit of the range's first and last codes flips (found
  for every node of a level at once with one ``searchsorted``); ranges of at most
  ``leaf_size`` items become leaves.

Boxes are formed bottom-up level by level, in float64, from the items' own boxes.

Layout (pack.py places it in the kernels' node records, kernels/triangle.cl): node k has the
box ``box[k] = (lo xyz, hi xyz)`` and ``node[k] = (a, b)``: an inner node has children a and
b (b > 0); a leaf holds the ``-b`` triangles a, a + 1, … of the reordered triangle list. The
root is node 0. ``order[i]`` is the original index of reordered triangle i.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pyopencl as cl

from . import buffers
from .device import get_device
from .errors import PyrtError
from .programs import get_program

LEAF_SIZE = 8
MAX_DEPTH = 127  # the traversal stack (kernels/triangle.cl, PYRT_BVH_STACK) holds 128
# A node visit (two child boxes for a packet) against one face test, in the SAH's cost: what
# a camera packet's walk pays here, about 70 instructions for the pair against 120 a face; 4
# made the closest hits of icospheres of 82k and 1.3M faces fastest (against 1 and 8).
SAH_NODE_COST = 4.0
# Trees of more items than this do not try to split their nodes of up to leaf_size items: on
# the 1.3M-face icosphere those tries took 0.15-0.2 s of a 1.1 s build (the last levels, 10^5
# nodes each), for 1.5 % more nodes and walks no faster (camera and random rays, sub 6 and 8,
# one-process A/B, session 22). Smaller meshes keep them (two far clusters of faces in one
# small node become two leaves).
SMALL_SPLITS_MAX = 1 << 16
# Below this depth SAH splits give way to middle splits: a pathological mesh (ever more
# lopsided splits) cannot outgrow the kernels' stack.
SAH_MAX_DEPTH = 64
METHODS = ("sah", "morton")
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


# _spread of every 11-bit value: a 21-bit coordinate spreads as two table lookups (5 shifts and
# masks each on the whole array took 3x longer)
_SPREAD_11 = _spread(np.arange(1 << 11, dtype=np.uint64))


def _spread21(v: np.ndarray) -> np.ndarray:
    """_spread for v < 2**21 (uint64), by table."""
    return _SPREAD_11[v & np.uint64(0x7FF)] | (_SPREAD_11[v >> np.uint64(11)] << np.uint64(33))


def morton_codes(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """63-bit Morton codes of the centres of the boxes ``lo``, ``hi`` (F, 3) float64, on a grid
    over the centres' bounding box."""
    c = (lo + hi).T.copy()  # twice the centres (the same codes once normalised), axis-major:
    # reductions and casts along a contiguous row, not down a strided column (10x faster)
    c_lo = c.min(axis=1)
    extent = np.maximum(c.max(axis=1) - c_lo, 1e-300)
    c -= c_lo[:, None]
    c *= (((1 << _BITS) - 1) / extent)[:, None]
    np.clip(c, 0, (1 << _BITS) - 1, out=c)
    q = c.astype(np.uint64)
    return (_spread21(q[0]) << np.uint64(2)) | (_spread21(q[1]) << np.uint64(1)) | _spread21(q[2])


def _highest_bit(x: np.ndarray) -> np.ndarray:
    """floor(log2(x)) for uint64 x > 0, exactly (float64 rounds above 2**53)."""
    hi = (x >> np.uint64(32)).astype(np.float64)
    lo = (x & np.uint64(0xFFFFFFFF)).astype(np.float64)
    return np.where(hi > 0, 32 + np.floor(np.log2(np.maximum(hi, 1))),
                    np.floor(np.log2(np.maximum(lo, 1)))).astype(np.int64)


def build(triangles: np.ndarray, method: str = "sah") -> BVH:
    """The BVH of ``triangles`` (F, 3, 3) float (F ≥ 1); boxes in float64. ``method``: one of
    ``METHODS`` (the module docstring)."""
    tri = np.asarray(triangles)
    # elementwise over the 3 vertices: a reduction over the middle axis is 10x slower; float32
    # triangles keep float32 boxes until the tree's own (min and max are exact either way)
    tri_lo = np.minimum(np.minimum(tri[:, 0], tri[:, 1]), tri[:, 2])
    tri_hi = np.maximum(np.maximum(tri[:, 0], tri[:, 1]), tri[:, 2])
    return build_boxes(tri_lo, tri_hi, method=method)


def build_boxes(lo: np.ndarray, hi: np.ndarray, leaf_size: int = LEAF_SIZE,
                method: str = "morton") -> BVH:
    """The BVH of items with boxes ``lo``, ``hi`` (F, 3) (F ≥ 1; float32 kept, anything else
    as float64), split by ``method`` (the module docstring); its boxes in float64."""
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, not {method!r}")
    # float32 boxes stay float32 (the SAH kernel's items, whose child boxes it then hands back,
    # and half the bytes for the host's takes and reductions; min and max round nothing, so
    # the float64 tree boxes are the same), float64 otherwise
    keep = np.float32 if np.asarray(lo).dtype == np.float32 == np.asarray(hi).dtype \
        else np.float64
    lo, hi = np.asarray(lo, keep), np.asarray(hi, keep)
    built = _sah_levels(lo, hi, leaf_size) if method == "sah" else None
    level_boxes = None
    if built is not None:
        order, levels, level_boxes, items = built
    else:
        lo, hi = lo.astype(np.float64), hi.astype(np.float64)
        codes = morton_codes(lo, hi)
        order = np.argsort(codes, kind="stable")
        levels = _split_levels(codes[order], leaf_size)
    node, box = _number_depth_first(levels)
    # leaf boxes: the leaves' ranges tile [0, n) in start order
    leaf_ids, leaf_start, leaf_stop = (np.concatenate([lv[j][~lv[2]] for lv in levels])
                                       for j in (3, 0, 1))
    node[leaf_ids, 0] = leaf_start
    node[leaf_ids, 1] = leaf_start - leaf_stop  # −count
    if level_boxes is not None:
        # the kernel's: every node's box came out of its parent's split (the root's from the
        # items' bounds), the min and max of its items' float32 boxes, what the reductions
        # below give; those of a middle split's children are formed here (0.2 s of sub 8's
        # build went to reordering, reducing and merging boxes on the host)
        _fill_boxes(box, levels, level_boxes, items[:, :3], items[:, 3:6])
        return BVH(box, node.astype(np.int32), order, len(levels))
    lo, hi = np.take(lo, order, axis=0), np.take(hi, order, axis=0)
    by_start = np.argsort(leaf_start)
    cuts = leaf_start[by_start]
    box[leaf_ids[by_start], :3] = np.minimum.reduceat(lo, cuts, axis=0)
    box[leaf_ids[by_start], 3:] = np.maximum.reduceat(hi, cuts, axis=0)
    for start, stop, inner, ids in reversed(levels[:-1]):  # deepest level first
        parent = ids[inner]
        a, b = node[parent, 0], node[parent, 1]
        box[parent, :3] = np.minimum(box[a, :3], box[b, :3])
        box[parent, 3:] = np.maximum(box[a, 3:], box[b, 3:])
    return BVH(box, node.astype(np.int32), order, len(levels))


def _fill_boxes(box: np.ndarray, levels: list, level_boxes: list, lo: np.ndarray,
                hi: np.ndarray) -> None:
    """``box`` rows from each level's kernel boxes, the ones it left NaN (a middle split's
    children) reduced over their items ``lo``, ``hi`` (in the final order), a level at a time
    (one level's ranges are disjoint and in start order)."""
    for (start, stop, _inner, ids), b in zip(levels, level_boxes, strict=True):
        box[ids] = b
        missing = np.flatnonzero(np.isnan(b[:, 0]))
        if len(missing) == 0:
            continue
        # [s, e) of each as segment 2i of a reduceat (e == n: the last runs to the end)
        cuts = np.stack([start[missing], stop[missing]], 1).ravel()
        if cuts[-1] == len(lo):
            cuts = cuts[:-1]
        box[ids[missing], :3] = np.minimum.reduceat(lo, cuts, axis=0)[::2]
        box[ids[missing], 3:] = np.maximum.reduceat(hi, cuts, axis=0)[::2]


def _builder_device():
    """The CPU OpenCL device that runs the SAH kernel, or None (the Morton build then): a
    GPU would run its first levels, one node per work-item, on single threads."""
    try:
        return get_device("cpu")
    except (PyrtError, cl.Error):
        return None


def _sah_levels(lo: np.ndarray, hi: np.ndarray, leaf_size: int):
    """(order, levels, boxes, items) with (order, levels) as _split_levels gives them, the
    splits chosen by the SAH kernel; None where no CPU OpenCL device exists. For float32
    boxes (kept as given), ``boxes`` holds each level's node boxes (lo xyz, hi xyz, in the
    level's order; NaN where the kernel made a middle split, whose children it did not
    bound) and ``items`` the boxes in the final order, (n, 8) float32; else both are None."""
    cd = _builder_device()
    if cd is None:
        return None
    knl = get_program(cd, "bvh_build", "float32", ("-D", "PYRT_LANES=1")).kernel(
        "bvh_split_level")
    n = len(lo)
    # column by column: numpy's reduction over the first axis of (F, 3) took 9x longer
    low = np.array([lo[:, k].min() for k in range(3)], np.float64)
    high = np.array([hi[:, k].max() for k in range(3)], np.float64)
    size = float(np.max(high - low))
    # float32 holds the split choice (the boxes the walk tests are float64, formed later); the
    # SAH does not change under a shift and a uniform scale, which keep meshes far outside
    # float32's range (1e200 across, or 1e-200) from overflowing to inf or flushing to 0
    exact = lo.dtype == np.float32 == hi.dtype  # the kernel's boxes are then the tree's
    if not (size > 1e-30 and max(np.max(np.abs(low)), np.max(np.abs(high))) < 1e37):
        centre, unit = (low + high) / 2, 1 / size if 0 < size < np.inf else 1.0
        lo, hi = (lo.astype(np.float64) - centre) * unit, (hi.astype(np.float64) - centre) * unit
        exact = False
    items = np.zeros((n, 8), np.float32)
    items[:, :3] = lo
    items[:, 3:6] = hi
    items[:, 6].view(np.int32)[:] = np.arange(n, dtype=np.int32)
    items_buf = buffers.inout_buffer(cd, items)
    levels = []
    start, stop = np.array([0]), np.array([n])
    bounds = np.full((1, 6), np.nan, np.float32)  # the root's centre bounds: the kernel's
    boxes = [np.concatenate([low, high]).astype(np.float32)[None]] if exact else None
    while True:
        count = stop - start
        # nodes of one item are leaves; the kernel splits the others (and each of them of at
        # most leaf_size items stays a leaf unless the split costs less than its face tests;
        # in a large tree, those stay leaves untried)
        todo = np.flatnonzero(count > (1 if n <= SMALL_SPLITS_MAX else leaf_size))
        inner = np.zeros(len(start), bool)
        if len(todo):
            middle = np.full(len(todo), len(levels) >= SAH_MAX_DEPTH, np.uint8)
            split = np.empty(len(todo), np.int32)
            cost = np.empty(len(todo), np.float32)
            child_bounds = np.empty((len(todo), 12), np.float32)
            child_boxes = np.empty((len(todo), 12), np.float32)
            outs = [split, cost, child_bounds, child_boxes]
            out = [buffers.output_buffer(cd, a) for a in outs]
            args = [items_buf, buffers.input_buffer(cd, start[todo].astype(np.int32)),
                    buffers.input_buffer(cd, stop[todo].astype(np.int32)),
                    buffers.input_buffer(cd, np.ascontiguousarray(bounds[todo], np.float32)),
                    buffers.input_buffer(cd, middle), *out, np.int32(len(todo))]
            buffers.launch(cd, knl, len(todo), 1, args, list(zip(out, outs, strict=True)))
            inner[todo] = (count[todo] > leaf_size) | (SAH_NODE_COST + cost < count[todo])
        levels.append([start, stop, inner])
        if not inner.any():
            break
        split_here = inner[todo]
        s, e, m = start[inner], stop[inner], split[split_here]
        start = np.stack([s, m], 1).ravel()
        stop = np.stack([m, e], 1).ravel()
        bounds = child_bounds[split_here].reshape(-1, 6)
        if exact:
            boxes.append(child_boxes[split_here].reshape(-1, 6))
    buffers.read_back(cd, items_buf, items)
    order = np.ascontiguousarray(items[:, 6]).view(np.int32).astype(np.int64)
    return order, levels, boxes, items if exact else None


def _split_levels(codes: np.ndarray, leaf_size: int) -> list:
    """The tree top-down, one level at a time: per level the nodes' item ranges [start, stop)
    of the sorted ``codes``, in start order, and which of them are inner (more than
    ``leaf_size`` items). An inner node splits where the highest bit differing between its
    first and last codes flips (its middle if they are equal); its two children are adjacent
    in the next level, which keeps that level in start order too."""
    levels = []
    start, stop = np.array([0]), np.array([len(codes)])
    while True:
        inner = stop - start > leaf_size
        levels.append([start, stop, inner])
        if not inner.any():
            return levels
        s, e = start[inner], stop[inner]
        first, last = codes[s], codes[e - 1]
        same = first == last
        diff = np.where(same, np.uint64(1), first ^ last)
        bit = _highest_bit(diff).astype(np.uint64)
        probe = ((first >> bit) | np.uint64(1)) << bit
        # the probes ascend with the ranges, which numpy's search uses (3x faster)
        split = np.searchsorted(codes, probe, side="left")
        split = np.where(same, (s + e) // 2, np.clip(split, s + 1, e - 1))
        start = np.stack([s, split], 1).ravel()
        stop = np.stack([split, e], 1).ravel()


def _number_depth_first(levels: list):
    """Node ids for ``levels`` (appended to each level's entry), and the node and box arrays
    they index, children filled in: the root is 0 and the children of the inner node that
    comes r-th in pre-order are 1 + 2r and 2 + 2r. Sibling pairs stay adjacent (the walk
    reads both children from one cache line) and lie in the depth-first order of their
    parents, so that a walk down the tree reads nearby records, not one level's nodes spread
    over the whole array as a breadth-first numbering leaves them (icosphere sub 8: +38 %
    closest hits). A node's pre-order rank is its parent's + 1, plus for a right child the
    inner nodes under its left sibling, counted bottom-up first."""
    inner_below = None  # per node of the level below: inner nodes in its subtree
    counts = []
    for start, stop, inner in reversed(levels):
        c = inner.astype(np.int64)
        if inner_below is not None:
            c[inner] += inner_below[0::2] + inner_below[1::2]
        counts.append(c)
        inner_below = c
    counts.reverse()
    total = 1 + 2 * int(counts[0][0])
    node = np.empty((total, 2), np.int64)
    box = np.empty((total, 6))
    levels[0].append(np.array([0]))
    rank = np.zeros(int(levels[0][2][0]), np.int64)  # the root's, if it is inner
    for k in range(len(levels) - 1):
        inner, ids = levels[k][2], levels[k][3]
        child_ids = np.stack([1 + 2 * rank, 2 + 2 * rank], 1).ravel()
        levels[k + 1].append(child_ids)
        node[ids[inner], 0] = child_ids[0::2]
        node[ids[inner], 1] = child_ids[1::2]
        child_rank = np.stack([rank + 1, rank + 1 + counts[k + 1][0::2]], 1).ravel()
        rank = child_rank[levels[k + 1][2]]
    return node, box
