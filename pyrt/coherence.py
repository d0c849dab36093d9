"""Reordering incoherent ray batches before a BVH walk.

On PoCL's CPU driver a work-item traces 16 consecutive rays as one packet (kernels/scene.cl):
in a scene with a BVH the packet visits the union of its rays' paths, so rays in random order
(random directions, origins scattered over the scene) make that union most of the tree, and
every node visit waits on memory. Such a batch (`scattered`) is traced one ray per work-item
instead (queries._Launch), and when even that walk is slow (two probes of its first rays, timed),
the rest in another order, sorted so that neighbours start near each other and point the same
way; the results are put back in the caller's order. Every ray's result is computed on its own,
so the answers are the same bit for bit (tests/test_bvh.py); only the time changes
(benchmarks/objects.py).
"""

from __future__ import annotations

import numpy as np

from .rays import RayBatch, Source

PACKET = 16            # rays per packet (kernels/common/real.h, 16 lanes)
SAMPLE_PACKETS = 256   # packets sampled to judge a batch (at most; see packet_spread)
MIN_SAMPLE_PACKETS = 64
MIN_RAYS = 4096        # below this the sort costs more than it could save
# nor do single rays pay in a BVH this small: random rays (2^16, closest hit t and ids), packets'
# time over single rays' on a top level of spheres: 357 nodes 0.72, 1,223 nodes 0.97, 3,729
# nodes 1.26; in a mesh, whose face tests cost more in packets: icosphere(1) 29 nodes 0.84,
# (2) 117 nodes 1.17, (3) 455 nodes 1.40, (4) 1,801 nodes 1.52
MIN_NODES = 1536       # a top level over analytic objects alone
MIN_MESH_NODES = 96    # a scene with a mesh
INCOHERENT = 0.05      # median packet spread (see packet_spread) above which a batch may be sorted
# Random directions from origins clustered inside the scene stay in packets (incoherent):
# packets' speed over single rays' (2^18 rays, Zen 5 host, session 28): from the centre of an
# 82k- / 1.3M-face icosphere (origins spread 0.1, 23 % of the box's diagonal) 1.03x / 1.15x,
# from one point inside 1.13x / 1.06x; a lidar at a point among 10^4 / 10^5 random spheres
# 1.56x / 4.22x, a cluster of radius 0.5 there 1.34x / 1.53x. Not outside the box: from a
# point 5 units outside the spheres' cube 0.88x / 0.83x (at 2 radii from the icospheres,
# 1.32x / 1.40x, left to single rays with them). Random origins over the scene: 0.81-0.90x.
CLUSTERED = 0.25
# Nor do batches of which few rays meet the scene's box leave packets (box_reach): packets'
# speed over single rays' from a point or a cluster of radius 0.2 at a distance D from the
# centre of a unit icosphere of 1,280 / 82k / 1.3M faces (fraction of rays meeting its box):
# D = 30 (0.000) 5.3-6.8x, D = 10 (0.004) 3.2-7.9x, D = 3 (0.063) 1.2-2.2x; D = 1.5 (0.294)
# 0.69-0.85x, origins uniform over [-2, 2]^3 (0.268) 0.81-0.90x, a point 5 outside the
# spheres' cube (0.307) 0.83-0.88x.
FEW_REACH = 0.15
CLUSTER_SAMPLE = 1024  # rays sampled to judge these (clustered_inside, box_reach)
# A scattered batch in a scene of at most this many objects with a top level (pack.TOP_LEVEL_MIN
# or more) times the plain loop over the objects, in packets, against the walk (queries._Launch.
# trace) and keeps the faster: 2^17 random rays among N random spheres (closest hit t and ids,
# Zen 5 host, session 29), the top level's speed over the loop's: N = 300 0.53-0.54x (packets),
# 1,000 0.78-0.87x (packets), 2,000 0.93-1.04x, 3,162 1.15-1.20x, 5,000 1.9-2.1x (single
# rays); a camera's rays, which stay in packets, 3.4x at 316 and 11x at 3,162 (never timed)
LOOP_TRY_OBJECTS = 2048
# Which of the two is faster is remembered per packed scene and query (queries._Launch.trace):
# the fastest probe of each in the last LOOP_MEMO_CALLS calls that timed both; once there are
# that many, calls take the faster without probes, and every LOOP_MEMO_RECHECK-th call times
# both again (the host's speed drifts). The probes are small launches, slower a ray than a
# whole batch and noisy: on the AVX2 host (session 31), random rays among 300 / 1,000 / 2,000
# spheres (2^18 rays) ran 0.91-0.94x / 0.80-0.94x / 0.90-0.92x as fast with both timed on
# every call as with the walk alone (the loop alone 0.94-1.09x / 0.64-0.70x), and 0.96x /
# 0.96-0.99x / 0.96x with this memory.
LOOP_MEMO_CALLS = 2
LOOP_MEMO_RECHECK = 16


def new_memo() -> dict:
    """An empty memory of the walk's and the loop's probes for settled_choice."""
    return {"walk": [], "loop": [], "untimed": 0}


def remember_probes(memo: dict, walk: float, loop: float) -> None:
    """Record one call's fastest probes (seconds a ray) of the walk and the loop."""
    for name, value in (("walk", walk), ("loop", loop)):
        memo[name] = (memo[name] + [value])[-LOOP_MEMO_CALLS:]
    memo["untimed"] = 0


def settled_choice(memo: dict) -> str | None:
    """"walk" or "loop", the faster in `memo`'s recent probes, for a call that need not time
    them (counted as such); None where this call should time both."""
    if len(memo["walk"]) < LOOP_MEMO_CALLS or memo["untimed"] + 1 >= LOOP_MEMO_RECHECK:
        return None
    memo["untimed"] += 1
    return "loop" if min(memo["loop"]) < min(memo["walk"]) else "walk"


PROBE_RAYS = 8192      # traced unsorted first, to time the walk (queries._Launch.trace)
PROBES = 2             # probes of PROBE_RAYS each, the fastest judged: at 10^5 random spheres
                       # (Zen 5 host, session 28) single probes ranged over 1.1-2.2e-6 s a ray,
                       # whole batches 1.1e-6, and a sort there cost 35 %
SLOW_RAY_SECONDS = 2e-6  # the probe's time per ray above which the rest is sorted. Sorting
                         # costs 3-6e-7 s a ray and sped single-ray walks (queries._Launch) up
                         # 1.1-1.5x, which paid only on walks this slow: from unsorted walks of
                         # 5e-7 to 1.5e-6 s a ray, sorted ones came out 9 % faster (1.3M-face
                         # icosphere, 10^5 spheres) to 28-58 % slower (82k faces, 10^4 spheres).
                         # Zen 5 host (session 28), sorted against not: 10^5 spheres 0.65x
                         # (1.1e-6 s a ray unsorted), 3x10^5 1.05-1.25x (1.5-2.2e-6), 10^6
                         # 1.0-1.3x (2.7-3.1e-6); random rays at 82k and 1.3M faces 0.23x, 0.47x

# bit-interleaving table: 10-bit integer → its bits at every third position
_SPREAD10 = np.zeros(1024, np.uint64)
for _bit in range(10):
    _SPREAD10 |= ((np.arange(1024, dtype=np.uint64) >> np.uint64(_bit)) & np.uint64(1)) << \
        np.uint64(3 * _bit)


def rows(src: Source, n: int) -> np.ndarray:
    """The (n, 3) vectors a Source stands for (a view; a broadcast for stride 0)."""
    if src.stride == 0:
        return np.broadcast_to(src.rows.reshape(-1, 3)[src.offset], (n, 3))
    return src.rows.reshape(-1, 3)[src.offset::src.stride][:n]


def packet_spread(origins: np.ndarray, directions: np.ndarray) -> float:
    """How far apart the rays of a packet are, as the median over packets of consecutive
    rays sampled evenly through the batch of: the packet's largest origin distance from its
    mean origin over the diagonal of all origins' box, plus 1 − |mean unit direction| (0 for
    parallel rays, about 1 for random ones). A camera's rays score about 1e-5, random rays
    about 1. Computed on each component's (packets, rays) array (numpy's reductions across
    rows of 3-vectors made this 1 ms of every batch it judged), on a quarter of a small
    batch's packets: 4,096 rays are judged in ~0.2 ms."""
    n = len(origins)
    # a quarter of a small batch's packets, at least MIN_SAMPLE_PACKETS, at most SAMPLE_PACKETS
    count = max(1, min(n // PACKET, max(MIN_SAMPLE_PACKETS, min(SAMPLE_PACKETS, n // 64))))
    starts = np.arange(count) * (n - PACKET) // max(count - 1, 1)
    idx = starts[:, None] + np.arange(PACKET)
    # (3, packets, rays) float64 arrays: every reduction below runs along contiguous rows
    o = np.ascontiguousarray(np.moveaxis(np.asarray(origins[idx], np.float64), 2, 0))
    d = np.ascontiguousarray(np.moveaxis(np.asarray(directions[idx], np.float64), 2, 0))
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        u = d / np.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
        # rays that cannot hit (NaN, infinite, zero direction: a caller's masked rays) are
        # left out, so that a batch with many of them is still judged by the others
        valid = np.isfinite(o).all(axis=0) & np.isfinite(u).all(axis=0)
        flat = np.where(valid, o, np.nan).reshape(3, -1)
        o, u = np.where(valid, o, 0.0), np.where(valid, u, 0.0)
        per_packet = valid.sum(axis=1)  # packets without a valid ray give NaN, dropped below
        lo, hi = np.fmin.reduce(flat, axis=1), np.fmax.reduce(flat, axis=1)  # NaN-blind
        diagonal = float(np.sqrt(np.sum((hi - lo) ** 2)))
        off = np.where(valid, o - (o.sum(axis=2) / per_packet)[..., None], 0.0)
        reach = np.sqrt(off[0] ** 2 + off[1] ** 2 + off[2] ** 2).max(axis=1)
        m = u.sum(axis=2) / per_packet
        spread = (reach / diagonal if diagonal > 0 else 0.0) + \
            (1 - np.sqrt(m[0] ** 2 + m[1] ** 2 + m[2] ** 2))
    spread = np.sort(spread[np.isfinite(spread)])
    k = len(spread)
    if not k:
        return 0.0
    # the median (np.median's own checks cost 20 µs here)
    return float(spread[k // 2] if k % 2 else (spread[k // 2 - 1] + spread[k // 2]) / 2)


def sort_order(origins: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """A permutation of the rays that groups them by direction (a 4×4×4 grid over the unit
    vector's components), then by the Morton code of the origin (10 bits per axis over the
    origins' box). Non-finite rays (which miss) go anywhere. In float32: a key needs no more."""
    o = np.asarray(origins, np.float32)
    d = np.asarray(directions, np.float32)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        lo, hi = o.min(axis=0), o.max(axis=0)
        if not (np.isfinite(lo).all() and np.isfinite(hi).all()):  # NaN/inf rays: ignored
            finite = np.isfinite(o).all(axis=1)
            lo = o[finite].min(axis=0) if finite.any() else np.zeros(3, np.float32)
            hi = o[finite].max(axis=0) if finite.any() else np.ones(3, np.float32)
        scale = np.float32(1023.0) / np.maximum(hi - lo, np.float32(1e-30))
        q = np.nan_to_num((o - lo) * scale, copy=False)
        q = np.clip(q, 0, 1023, out=q).astype(np.intp)
        u = np.nan_to_num(d / np.sqrt(np.einsum("ij,ij->i", d, d))[:, None], copy=False)
        cell = np.clip((u + np.float32(1.0)) * np.float32(2.0), 0, 3, out=u).astype(np.uint64)
    key = (cell[:, 0] * np.uint64(16) + cell[:, 1] * np.uint64(4) + cell[:, 2]) << np.uint64(30)
    key |= (_SPREAD10[q[:, 0]] << np.uint64(2)) | (_SPREAD10[q[:, 1]] << np.uint64(1)) | \
        _SPREAD10[q[:, 2]]
    return np.argsort(key)


def scene_box(bounds: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """(lo, hi) of the bounded objects' world bounding spheres (pack.WorldBounds.rows: radius
    + |centre|, centre, radius; radius −1 for an unbounded object), or None without any."""
    b = bounds[bounds[:, 4] >= 0]
    if not len(b):
        return None
    centre, radius = b[:, 1:4], b[:, 4:5]
    return (centre - radius).min(axis=0), (centre + radius).max(axis=0)


def _sample(rays: np.ndarray) -> np.ndarray:
    """Up to CLUSTER_SAMPLE of the (n, 3) rows (one in 16 of a small batch, at least 64),
    evenly spaced, as a (3, m) float64 array (each component a contiguous row: numpy's
    reductions across rows of 3-vectors are slow)."""
    n = len(rays)
    m = min(n, max(64, min(CLUSTER_SAMPLE, n // 16)))
    idx = (np.arange(m) * (n - 1)) // max(m - 1, 1)
    return np.ascontiguousarray(np.asarray(rays[idx], np.float64).T)


def clustered_inside(origins: np.ndarray, box: tuple[np.ndarray, np.ndarray]) -> bool:
    """Whether the origins (a sample, _sample) lie inside ``box`` and within a region of it
    whose diagonal is at most CLUSTERED of the box's: a sensor or a lidar among the objects,
    a point inside a closed mesh. Non-finite origins are left out."""
    return _clustered(_sample(origins), box)


def _clustered(o: np.ndarray, box: tuple[np.ndarray, np.ndarray]) -> bool:
    """clustered_inside on sampled (3, m) origins."""
    o = o[:, np.isfinite(o).all(axis=0)]
    if not o.shape[1]:
        return False
    lo, hi = o.min(axis=1), o.max(axis=1)
    box_lo, box_hi = box
    reach = float(np.sqrt(np.sum((hi - lo) ** 2)))
    extent = float(np.sqrt(np.sum((box_hi - box_lo) ** 2)))
    return bool(np.all(lo >= box_lo) and np.all(hi <= box_hi) and reach <= CLUSTERED * extent)


def scattered(batch: RayBatch, box: tuple[np.ndarray, np.ndarray] | None = None) -> bool:
    """Whether ``batch`` is large and scattered enough to leave packets (queries._Launch
    also asks for a BVH big enough, MIN_NODES / MIN_MESH_NODES, or few objects): its
    packets' rays scatter (packet_spread), unless their origins cluster inside the scene's
    ``box`` (in the batch's frame; clustered_inside), where the rays of a packet walk much
    the same nodes near their common start, or few of them meet the box (box_reach)."""
    if batch.n < MIN_RAYS:
        return False
    origins = rows(batch.origins, batch.n)
    directions = rows(batch.directions, batch.n)
    # the cheapest tests first (one sample for both): a batch of misses is judged in ~0.1 ms,
    # where it traces in ~1
    if box is not None:
        o = _sample(origins)
        if _reach(o, _sample(directions), box) < FEW_REACH or _clustered(o, box):
            return False
    return packet_spread(origins, directions) > INCOHERENT


def box_reach(origins: np.ndarray, directions: np.ndarray,
              box: tuple[np.ndarray, np.ndarray]) -> float:
    """The fraction of the rays (a sample, _sample) whose half-lines meet
    ``box``, windows aside (an overestimate: toward single rays, the old choice). A packet
    whose rays all miss the box ends at one 16-lane test (the kernels' early exit), where
    single rays each pay their set-up; non-finite rays and zero directions count as
    missing."""
    return _reach(_sample(origins), _sample(directions), box)


def _reach(o: np.ndarray, d: np.ndarray, box: tuple[np.ndarray, np.ndarray]) -> float:
    """box_reach on sampled (3, m) origins and directions."""
    lo, hi = box
    near, far = np.zeros(o.shape[1]), np.full(o.shape[1], np.inf)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for k in range(3):  # slab by slab; NaN (0 · inf, a ray in a face's plane) is skipped
            inv = 1.0 / d[k]
            a, b = (lo[k] - o[k]) * inv, (hi[k] - o[k]) * inv
            near = np.fmax(near, np.fmin(a, b))
            far = np.fmin(far, np.fmax(a, b))
        meets = (near <= far) & np.isfinite(o).all(axis=0) & np.isfinite(d).all(axis=0) & \
            (d != 0).any(axis=0)
    return float(meets.mean()) if len(meets) else 1.0


def permuted(batch: RayBatch, order: np.ndarray) -> RayBatch:
    """``batch`` with its rays in ``order`` (broadcast origins, directions and windows stay
    broadcast)."""
    def vectors(src: Source) -> Source:
        if src.stride == 0:
            return src
        return Source(np.ascontiguousarray(rows(src, batch.n)[order]), 1, 0)

    def window(src: Source) -> Source:
        return src if src.stride == 0 else Source(np.ascontiguousarray(src.rows[order]), 1, 0)

    return RayBatch(batch.shape, batch.n, vectors(batch.origins), vectors(batch.directions),
                    window(batch.tmin), window(batch.tmax), batch.shift)
