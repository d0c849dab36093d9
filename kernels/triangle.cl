/* triangle.cl: POV-Ray `triangle { A, B, C }` and the faces of meshes (`mesh2`).
 *
 * Math: the watertight test of Woop, Benthin and Wald (JCGT 2013). The ray is permuted so
 * that its largest direction component is z, and sheared so that it runs along +z from the
 * origin; the triangle's vertices, taken relative to the ray origin, are sheared the same
 * way, and the 2-D edge functions U, V, W of the sheared vertices decide the hit. A shared
 * edge is computed from the same two vertices in both triangles, so its edge function has
 * exactly opposite signs there: rays through shared edges and vertices of a closed mesh never
 * slip through. In the float32 build an edge function that rounds to 0 is taken again in
 * double where the device has fp64 (the paper's fallback). ERRATA 5.2.7: t = ((A − O)·n)/(n·D)
 * in the notes' terms; here t = (U·Az + V·Bz + W·Cz) / (U + V + W).
 * Orientation (used everywhere): the geometric normal is (B − A) × (C − A), the ordinary cross
 * product, as trimesh's face normals. POV-Ray's is the opposite; its shading flips it toward
 * the ray anyway.
 * uv: barycentric (u, v) with P = (1 − u − v)·A + u·B + v·C. Part: the face index.
 */
#include "common/hit.h"

/* The axis of d's largest component (kz) and the two others, ordered to keep the winding. */
PYRT_FN void triangle_axes(vec3 d, idxv *kx, idxv *ky, idxv *kz)
{
    realv ax = pyrt_fabs(d.x), ay = pyrt_fabs(d.y), az = pyrt_fabs(d.z);
    idxv z = ax >= ay && ax >= az ? (idxv)0 : (ay >= az ? (idxv)1 : (idxv)2);
    idxv x = z == 2 ? (idxv)0 : z + 1;
    idxv y = x == 2 ? (idxv)0 : x + 1;
    maskv swap = v3_comp(d, z) < R(0.0);
    *kz = z;
    *kx = swap ? y : x;
    *ky = swap ? x : y;
}

/* The ray's part of the test, the same for every triangle: the permutation and the shear.
 * When every lane has the same permutation (a coherent packet, almost always), `uniform` is
 * set, (ux, uy, uz) hold it and o_p the lanes' origins permuted: the faces' vertices are then
 * read in that order directly, with no per-lane selection of components (36 operations a face
 * fewer; the arithmetic is the same, so are the results). */
typedef struct {
    idxv kx, ky, kz;
    realv sx, sy, sz;
    int uniform, ux, uy, uz;
    vec3 o_p;
    int same_o; /* uniform, and every lane has the same origin (a camera's packet) */
    real o0x, o0y, o0z; /* then that origin, permuted */
} pyrt_shear;

PYRT_FN pyrt_shear triangle_shear(vec3 o, vec3 d)
{
    pyrt_shear s;
    triangle_axes(d, &s.kx, &s.ky, &s.kz);
    s.sz = R(1.0) / v3_comp(d, s.kz);
    s.sx = v3_comp(d, s.kx) * s.sz;
    s.sy = v3_comp(d, s.ky) * s.sz;
    /* lane 0's permutation, and whether every lane has it (compares with lane 0, not six
     * reductions over the lanes) */
    s.ux = (int)pyrt_lane0(s.kx);
    s.uy = (int)pyrt_lane0(s.ky);
    s.uz = (int)pyrt_lane0(s.kz);
    s.uniform = !pyrt_any(s.kx != s.ux || s.ky != s.uy || s.kz != s.uz);
    s.o_p = v3(v3_comp(o, s.kx), v3_comp(o, s.ky), v3_comp(o, s.kz));
    s.o0x = pyrt_lane0(s.o_p.x), s.o0y = pyrt_lane0(s.o_p.y), s.o0z = pyrt_lane0(s.o_p.z);
    s.same_o = s.uniform && v3_uniform_lanes(o);
    return s;
}

/* Lanes inside the triangle: no edge function below 0, or none above (the six comparisons of
 * the paper as one: min ≥ 0 or max ≤ 0 is max(min, −max) ≥ 0; each comparison of 16 lanes
 * costs a pack to bytes on AVX2). */
#define PYRT_EDGES_INSIDE(u, v, w)                                                          \
    (pyrt_max(pyrt_min(pyrt_min(u, v), w), -pyrt_max(pyrt_max(u, v), w)) >= R(0.0))

/* Whether a triangle's edge whose edge function is 0 (the ray meets the edge's line) owns the
 * crossing there: its direction (dx, dy) from the sheared vertex before it to the one after
 * (B → C for U, C → A for V, A → B for W) lies in the half-open half-plane dy > 0 or (dy = 0,
 * dx < 0), the directions reversed in a triangle of the other orientation (det < 0). Of two
 * faces that share an edge and one orientation (a closed mesh's faces on one side of a
 * crossing), the sheared vertices are the same numbers in both and they run the edge in
 * opposite directions, so exactly one of them owns it; around a shared vertex exactly one
 * face owns both its edges there (the top-left rule of rasterisers, here in the ray's
 * sheared frame). Faces of opposite orientations (a silhouette edge, which the ray only
 * touches) run it in one direction once normalised: both own it or neither, an even count. */
PYRT_FN maskv triangle_edge_owned(realv e, realv dx, realv dy, maskv positive)
{
    dx = positive ? dx : -dx;
    dy = positive ? dy : -dy;
    return e != R(0.0) || dy > R(0.0) || (dy == R(0.0) && dx < R(0.0));
}

/* The edge functions and t from the sheared vertices (relative to the origin, permuted).
 * half_open: a ray through a shared edge or vertex crosses one face there, not all of them
 * (counts and lists of crossings, triangle_edge_owned); else every face whose closed triangle
 * it meets reports it (closest and any hit: a tie that the tie rules settle). */
PYRT_FN realv triangle_solve(pyrt_shear sh, realv ax, realv ay, realv az, realv bx, realv by,
                             realv bz, realv cx, realv cy, realv cz, realv *u_out,
                             realv *v_out, bool *some, bool half_open)
{
    realv sz = sh.sz;
    /* Rounding is monotonic and FP_CONTRACT is off (real.h), so each edge function rounded
     * in real has the exact one's sign or is 0, and a shared edge's value in the other
     * triangle is its exact negative. */
    realv u = cx * by - cy * bx;
    realv v = ax * cy - ay * cx;
    realv w = bx * ay - by * ax;
    maskv inside = PYRT_EDGES_INSIDE(u, v, w);
    *some = pyrt_any(inside);
    if (!*some) /* most faces of a leaf, for a packet: no division then */
        return (realv)NAN;
#if PYRT_WIDE_IS_WIDER
    /* the paper's double-precision fallback where an edge function of a lane that may be
     * inside is 0: the products are exact in double, so it stays 0 only where it truly is
     * (taken always, it cost 11 % of a 1.3M-triangle mesh's closest hits). A lane outside
     * already has an edge function of each strict sign, which rounding never flips. Only
     * those lanes take the new values: a ray's answer must not depend on the rays beside it
     * in its packet (the one-lane build's u differed by an ulp where a neighbour's ray
     * passed through a vertex). */
    maskv redo = inside && (u == R(0.0) || v == R(0.0) || w == R(0.0));
    if (pyrt_any(redo)) {
        realv u2 = pyrt_narrow(pyrt_widen(cx) * pyrt_widen(by) - pyrt_widen(cy) * pyrt_widen(bx));
        realv v2 = pyrt_narrow(pyrt_widen(ax) * pyrt_widen(cy) - pyrt_widen(ay) * pyrt_widen(cx));
        realv w2 = pyrt_narrow(pyrt_widen(bx) * pyrt_widen(ay) - pyrt_widen(by) * pyrt_widen(ax));
        u = redo ? u2 : u;
        v = redo ? v2 : v;
        w = redo ? w2 : w;
        inside = PYRT_EDGES_INSIDE(u, v, w);
    }
#endif
    realv det = u + v + w;
    if (half_open) {
        maskv on_edge = inside && (u == R(0.0) || v == R(0.0) || w == R(0.0));
        if (pyrt_any(on_edge)) {
            maskv positive = det > R(0.0);
            maskv owned = triangle_edge_owned(u, cx - bx, cy - by, positive) &&
                          triangle_edge_owned(v, ax - cx, ay - cy, positive) &&
                          triangle_edge_owned(w, bx - ax, by - ay, positive);
            inside = inside && owned;
        }
    }
    realv inv_det = R(1.0) / det; /* inf or NaN only where the test fails anyway */
    realv t = (u * (sz * az) + v * (sz * bz) + w * (sz * cz)) * inv_det;
    *u_out = v * inv_det;
    *v_out = w * inv_det;
    return inside && det != R(0.0) && pyrt_isfinite(t) ? t : (realv)NAN;
}

/* One ray (origin o, shear sh of its direction) against the triangle of the 9 reals at tri
 * (a, b, c): t (NaN when it does not cross, whatever the window), and the barycentric u, v;
 * *some: false when no lane crosses (t all NaN, u and v not set). */
PYRT_FN realv triangle_intersect_at(vec3 o, pyrt_shear sh, __global const real *tri,
                                    realv *u_out, realv *v_out, bool *some, bool half_open)
{
    realv sx = sh.sx, sy = sh.sy;
    if (sh.same_o) { /* the vertices relative to the origin once, not per lane: the same
                      * values */
        int kx = sh.ux, ky = sh.uy, kz = sh.uz;
        realv az = (realv)(tri[kz] - sh.o0z), bz = (realv)(tri[3 + kz] - sh.o0z),
              cz = (realv)(tri[6 + kz] - sh.o0z);
        realv ax = (realv)(tri[kx] - sh.o0x) - sx * az, ay = (realv)(tri[ky] - sh.o0y) - sy * az;
        realv bx = (realv)(tri[3 + kx] - sh.o0x) - sx * bz,
              by = (realv)(tri[3 + ky] - sh.o0y) - sy * bz;
        realv cx = (realv)(tri[6 + kx] - sh.o0x) - sx * cz,
              cy = (realv)(tri[6 + ky] - sh.o0y) - sy * cz;
        return triangle_solve(sh, ax, ay, az, bx, by, bz, cx, cy, cz, u_out, v_out, some,
                              half_open);
    }
    if (sh.uniform) {
        int kx = sh.ux, ky = sh.uy, kz = sh.uz;
        realv az = (realv)tri[kz] - sh.o_p.z, bz = (realv)tri[3 + kz] - sh.o_p.z,
              cz = (realv)tri[6 + kz] - sh.o_p.z;
        realv ax = ((realv)tri[kx] - sh.o_p.x) - sx * az,
              ay = ((realv)tri[ky] - sh.o_p.y) - sy * az;
        realv bx = ((realv)tri[3 + kx] - sh.o_p.x) - sx * bz,
              by = ((realv)tri[3 + ky] - sh.o_p.y) - sy * bz;
        realv cx = ((realv)tri[6 + kx] - sh.o_p.x) - sx * cz,
              cy = ((realv)tri[6 + ky] - sh.o_p.y) - sy * cz;
        return triangle_solve(sh, ax, ay, az, bx, by, bz, cx, cy, cz, u_out, v_out, some,
                              half_open);
    }
    idxv kx = sh.kx, ky = sh.ky, kz = sh.kz;
    vec3 pa = v3_sub(v3_uniform(tri), o), pb = v3_sub(v3_uniform(tri + 3), o),
         pc = v3_sub(v3_uniform(tri + 6), o);
    realv az = v3_comp(pa, kz), bz = v3_comp(pb, kz), cz = v3_comp(pc, kz);
    realv ax = v3_comp(pa, kx) - sx * az, ay = v3_comp(pa, ky) - sy * az;
    realv bx = v3_comp(pb, kx) - sx * bz, by = v3_comp(pb, ky) - sy * bz;
    realv cx = v3_comp(pc, kx) - sx * cz, cy = v3_comp(pc, ky) - sy * cz;
    return triangle_solve(sh, ax, ay, az, bx, by, bz, cx, cy, cz, u_out, v_out, some,
                          half_open);
}

/* The geometric normal (B − A) × (C − A) of the face whose 9 reals are at v, in every lane
 * (scalar arithmetic: the vertices are the same for all lanes). */
PYRT_FN vec3 triangle_face_normal(__global const real *v)
{
    real e1x = v[3] - v[0], e1y = v[4] - v[1], e1z = v[5] - v[2];
    real e2x = v[6] - v[0], e2y = v[7] - v[1], e2z = v[8] - v[2];
    return v3((realv)(e1y * e2z - e1z * e2y), (realv)(e1z * e2x - e1x * e2z),
              (realv)(e1x * e2y - e1y * e2x));
}

/* ---- meshes: a BVH per mesh (pyrt/bvh.py builds it; pack.py places it) ------------------
 * Node k: the 8 reals bvh[8k .. 8k+7] (pack.node_records): its box, lo xyz and hi xyz (widened
 * on the host by a few ulps so that rounding never loses a triangle), then (a, b), two ints in
 * the bits of the last two reals: an inner node has children a and b = a + 1 (b > 0); a leaf
 * holds the −b triangles a, a + 1, … of tri_r. A node's box and children share a cache line
 * (two for doubles), so the walk waits for memory once per level, when it reads the children's
 * boxes; their own children come with them. Indices are global (all meshes share the buffers).
 * The traversal is uniform over the work-item's lanes (a packet): a node is visited when any
 * active lane's ray meets its box within that lane's current window, nearer child first; for
 * a packet whose lanes share their origin, when the interval test over the lanes' directions
 * (pyrt_box_hit_interval) says one may: never fewer nodes, 1 % more on a camera's rays. */
#define PYRT_BVH_STACK 128
#define PYRT_NODE_REALS 8

PYRT_FN __global const real *pyrt_node(__global const real *bvh, int k)
{
    return bvh + PYRT_NODE_REALS * (size_t)k;
}

/* Child j (0: a, 1: b) of the node whose record starts at n: an int in a real's bits (an
 * int64 per double). */
PYRT_FN int pyrt_node_child(__global const real *n, int j)
{
#if PYRT_REAL_DOUBLE
    return (int)as_long(n[6 + j]);
#else
    return as_int(n[6 + j]);
#endif
}

/* 1/d with zero components mapped to the largest finite value of their sign: a slab distance
 * is then never 0·inf = NaN for a ray parallel to a box face (0 on the face, ±inf or huge off
 * it). Not a smaller "big" one: with 1e30, an axis-parallel ray of length 1e-30 (t ~ 1e30 at
 * the box) ended its parallel slabs before reaching the box and missed every mesh face. */
PYRT_FN vec3 pyrt_slab_inverse(vec3 d)
{
    const real big = REAL_MAX;
    realv x = d.x != R(0.0) ? R(1.0) / d.x : pyrt_copysign((realv)big, d.x);
    realv y = d.y != R(0.0) ? R(1.0) / d.y : pyrt_copysign((realv)big, d.y);
    realv z = d.z != R(0.0) ? R(1.0) / d.z : pyrt_copysign((realv)big, d.z);
    return v3(x, y, z);
}

/* Lanes whose slab interval [near, far] meets [t_lo, t_hi]; *entry = near. The far distance
 * is widened by 1 + 4·eps (Ize 2013: the slab distances' rounding). */
PYRT_FN maskv pyrt_slabs_meet(realv near, realv far, realv t_lo, realv t_hi, realv *entry)
{
    far = far * (R(1.0) + R(4.0) * REAL_EPS);
    *entry = near;
    return pyrt_max(near, t_lo) <= pyrt_min(far, t_hi);
}

/* Lanes whose ray o + t·d meets box b with t_lo ≤ t ≤ t_hi; *entry = the entry t. */
PYRT_FN maskv pyrt_box_hit(__global const real *b, vec3 o, vec3 inv, realv t_lo, realv t_hi,
                          realv *entry)
{
    realv ax = (b[0] - o.x) * inv.x, bx = (b[3] - o.x) * inv.x;
    realv ay = (b[1] - o.y) * inv.y, by = (b[4] - o.y) * inv.y;
    realv az = (b[2] - o.z) * inv.z, bz = (b[5] - o.z) * inv.z;
    realv near = pyrt_max(pyrt_max(pyrt_min(ax, bx), pyrt_min(ay, by)), pyrt_min(az, bz));
    realv far = pyrt_min(pyrt_min(pyrt_max(ax, bx), pyrt_max(ay, by)), pyrt_max(az, bz));
    return pyrt_slabs_meet(near, far, t_lo, t_hi, entry);
}

/* The index in a box record (0: lo, 3: hi) of the slab every lane enters first along an axis
 * whose inverse direction components all have one sign, else −1. */
PYRT_FN int pyrt_near_slab(realv inv)
{
    return !pyrt_any(inv < R(0.0)) ? 0 : (!pyrt_any(!(inv < R(0.0))) ? 3 : -1);
}

/* pyrt_box_hit for a packet whose lanes all enter slabs nx, ny, nz first (pyrt_near_slab):
 * the same near and far distances without each axis' min and max. */
PYRT_FN maskv pyrt_box_hit_ordered(__global const real *b, vec3 o, vec3 inv, realv t_lo,
                                   realv t_hi, realv *entry, int nx, int ny, int nz)
{
    realv ax = (b[nx] - o.x) * inv.x, bx = (b[3 - nx] - o.x) * inv.x;
    realv ay = (b[1 + ny] - o.y) * inv.y, by = (b[4 - ny] - o.y) * inv.y;
    realv az = (b[2 + nz] - o.z) * inv.z, bz = (b[5 - nz] - o.z) * inv.z;
    return pyrt_slabs_meet(pyrt_max(pyrt_max(ax, ay), az), pyrt_min(pyrt_min(bx, by), bz), t_lo,
                           t_hi, entry);
}

/* A shared-origin packet's inverse directions as one interval per axis (active lanes only),
 * and the smallest t_lo: what pyrt_box_hit_interval tests a box with. */
typedef struct {
    real x0, x1, y0, y1, z0, z1, t_lo;
} pyrt_inv_span;

PYRT_FN pyrt_inv_span pyrt_span_of(vec3 inv, maskv active, realv t_lo)
{
    realv inf = (realv)INFINITY;
    pyrt_inv_span s;
    s.x0 = pyrt_reduce_min_real(active ? inv.x : inf);
    s.x1 = pyrt_reduce_max_real(active ? inv.x : -inf);
    s.y0 = pyrt_reduce_min_real(active ? inv.y : inf);
    s.y1 = pyrt_reduce_max_real(active ? inv.y : -inf);
    s.z0 = pyrt_reduce_min_real(active ? inv.z : inf);
    s.z1 = pyrt_reduce_max_real(active ? inv.z : -inf);
    s.t_lo = pyrt_reduce_min_real(active ? t_lo : inf);
    return s;
}

/* min and max of two scalars as plain compares: fmin's NaN rules cost a compare and a blend
 * each, and the spans hold no NaN (inactive lanes are left out of them) */
#define PYRT_MIN1(a, b) ((a) < (b) ? (a) : (b))
#define PYRT_MAX1(a, b) ((a) > (b) ? (a) : (b))

/* Whether some lane of a shared-origin packet (origin ox, oy, oz; inverse directions within
 * span s, every lane entering slabs nx, ny, nz first) may meet box b within [s.t_lo, t_hi], in
 * scalar arithmetic; *entry: a lower bound of those lanes' entries. Conservative, and no
 * looser than it must be: a product (plane − o)·inv is monotonic in inv and so is its
 * rounding, so the smallest (largest) of the lanes' rounded slab distances is the rounded
 * distance at an end of the span; every lane that pyrt_box_hit_ordered passes, this passes.
 * Per node it costs about a third of the 16-lane test and visits 1 % more nodes. */
PYRT_FN bool pyrt_box_hit_interval(__global const real *b, real ox, real oy, real oz,
                                   const pyrt_inv_span *s, real t_hi, real *entry, int nx,
                                   int ny, int nz)
{
    real px = b[nx] - ox, qx = b[3 - nx] - ox;
    real py = b[1 + ny] - oy, qy = b[4 - ny] - oy;
    real pz = b[2 + nz] - oz, qz = b[5 - nz] - oz;
    real near = PYRT_MAX1(PYRT_MAX1(PYRT_MIN1(px * s->x0, px * s->x1),
                                    PYRT_MIN1(py * s->y0, py * s->y1)),
                          PYRT_MIN1(pz * s->z0, pz * s->z1));
    real far = PYRT_MIN1(PYRT_MIN1(PYRT_MAX1(qx * s->x0, qx * s->x1),
                                   PYRT_MAX1(qy * s->y0, qy * s->y1)),
                         PYRT_MAX1(qz * s->z0, qz * s->z1));
    far = far * (R(1.0) + R(4.0) * REAL_EPS);
    *entry = near;
    return PYRT_MAX1(near, s->t_lo) <= PYRT_MIN1(far, t_hi);
}

/* Start loading the faces of the node at n if it is a leaf (its 9·count reals in tri_r):
 * called when some lane meets its box, so that the wait for them overlaps the rest of the
 * walk up to the leaf's visit (+9 % on icospheres of 1.3M and 82k faces). */
#define PYRT_REALS_PER_LINE (64 / (int)sizeof(real))
PYRT_FN void pyrt_prefetch_faces(__global const real *tri_r, __global const real *n)
{
    int first = pyrt_node_child(n, 0), count = -pyrt_node_child(n, 1);
    if (count > 0) {
        __global const real *t = tri_r + (size_t)first * 9;
        for (int i = 0; i < 9 * count; i += PYRT_REALS_PER_LINE)
            PYRT_PREFETCH(t + i);
    }
}

/* The walk's next node: the top of the stack, skipping nodes that every lane's window now
 * ends before (a closest-hit search shrinks T_HI after they were pushed): their entry bound
 * is past it, and a child's entry is never nearer than its parent's (its box lies inside),
 * so the walk would have found none of their children worth a visit. */
#define PYRT_BVH_POP(ACTIVE, T_HI)                                                          \
    {                                                                                       \
        pyrt_cur = -1;                                                                      \
        while (pyrt_sp > 0) {                                                               \
            real pyrt_near = pyrt_stack_near[--pyrt_sp];                                    \
            if (pyrt_shared ? pyrt_near <= pyrt_hi                                          \
                            : pyrt_any((ACTIVE) && (realv)pyrt_near <= (T_HI))) {           \
                pyrt_cur = pyrt_stack[pyrt_sp];                                             \
                break;                                                                      \
            }                                                                               \
        }                                                                                   \
    }

/* Visit the leaves of the BVH rooted at `root` that some lane of `active` may reach with t in
 * [T_LO, T_HI] (T_HI is re-read at every box, so a closest-hit search shrinks it): the block
 * (the variadic rest, so that it may hold commas) runs with `pyrt_f0`, `pyrt_f1` the leaf's
 * triangle range; STOP (evaluated after each leaf) ends the walk early. FACES: 1 when the
 * leaves hold faces of tri_r (prefetched), 0 for other items (a compile-time constant: a
 * run-time test cost most of the prefetch's gain). */
#define PYRT_BVH_WALK(O, INV, ROOT, ACTIVE, T_LO, T_HI, STOP, FACES, ...)                   \
    {                                                                                       \
        int pyrt_stack[PYRT_BVH_STACK];                                                     \
        real pyrt_stack_near[PYRT_BVH_STACK]; /* a lower bound of each one's entry */      \
        int pyrt_sp = 0;                                                                    \
        realv pyrt_entry;                                                                   \
        /* the root's box first: the set-up below is for packets that meet it */            \
        int pyrt_cur = pyrt_any((ACTIVE) && pyrt_box_hit(pyrt_node(bvh, (ROOT)), (O), (INV), \
                                                         (T_LO), (T_HI), &pyrt_entry))      \
                           ? (ROOT) : -1;                                                   \
        int pyrt_nx = -1, pyrt_ny = -1, pyrt_nz = -1;                                       \
        bool pyrt_ordered = false, pyrt_shared = false;                                     \
        real pyrt_ox = R(0.0), pyrt_oy = R(0.0), pyrt_oz = R(0.0);                          \
        pyrt_inv_span pyrt_span = {0};                                                      \
        real pyrt_hi = R(0.0); /* the largest active window end: T_HI changes in leaves */  \
        if (pyrt_cur >= 0) {                                                                \
            pyrt_nx = pyrt_near_slab((INV).x);                                              \
            pyrt_ny = pyrt_near_slab((INV).y);                                              \
            pyrt_nz = pyrt_near_slab((INV).z);                                              \
            pyrt_ox = pyrt_lane0((O).x), pyrt_oy = pyrt_lane0((O).y);                       \
            pyrt_oz = pyrt_lane0((O).z);                                                    \
            /* one lane: its own ordered test is scalar already, and cheaper than the      \
             * span's two ends (single-ray walks +10 %) */                                  \
            pyrt_ordered = pyrt_nx >= 0 && pyrt_ny >= 0 && pyrt_nz >= 0;                    \
            pyrt_shared = PYRT_LANES > 1 && pyrt_ordered && v3_uniform_lanes((O));          \
            if (pyrt_shared) {                                                              \
                pyrt_span = pyrt_span_of((INV), (ACTIVE), (T_LO));                          \
                pyrt_hi = pyrt_reduce_max_real((ACTIVE) ? (T_HI) : (realv)(-INFINITY));     \
            }                                                                               \
        }                                                                                   \
        while (pyrt_cur >= 0) {                                                             \
            __global const real *pyrt_n = pyrt_node(bvh, pyrt_cur);                         \
            int pyrt_a = pyrt_node_child(pyrt_n, 0), pyrt_b = pyrt_node_child(pyrt_n, 1);   \
            if (pyrt_b <= 0) {                                                              \
                int pyrt_f0 = pyrt_a, pyrt_f1 = pyrt_a - pyrt_b;                            \
                __VA_ARGS__                                                                 \
                if (STOP)                                                                   \
                    break;                                                                  \
                if (pyrt_shared)                                                            \
                    pyrt_hi = pyrt_reduce_max_real((ACTIVE) ? (T_HI) : (realv)(-INFINITY)); \
                PYRT_BVH_POP(ACTIVE, T_HI);                                                 \
                continue;                                                                   \
            }                                                                               \
            bool pyrt_ga, pyrt_gb;                                                          \
            real pyrt_na = R(0.0), pyrt_nb = R(0.0);                                        \
            if (pyrt_shared) { /* a camera's packet: one origin, scalar interval tests */   \
                pyrt_ga = pyrt_box_hit_interval(pyrt_node(bvh, pyrt_a), pyrt_ox, pyrt_oy,   \
                                                pyrt_oz, &pyrt_span, pyrt_hi, &pyrt_na,     \
                                                pyrt_nx, pyrt_ny, pyrt_nz);                 \
                pyrt_gb = pyrt_box_hit_interval(pyrt_node(bvh, pyrt_b), pyrt_ox, pyrt_oy,   \
                                                pyrt_oz, &pyrt_span, pyrt_hi, &pyrt_nb,     \
                                                pyrt_nx, pyrt_ny, pyrt_nz);                 \
            } else {                                                                        \
                realv pyrt_ea, pyrt_eb;                                                     \
                maskv pyrt_ha, pyrt_hb;                                                     \
                if (pyrt_ordered) {                                                         \
                    pyrt_ha = (ACTIVE) && pyrt_box_hit_ordered(pyrt_node(bvh, pyrt_a), (O), \
                                                               (INV), (T_LO), (T_HI),       \
                                                               &pyrt_ea, pyrt_nx, pyrt_ny,  \
                                                               pyrt_nz);                    \
                    pyrt_hb = (ACTIVE) && pyrt_box_hit_ordered(pyrt_node(bvh, pyrt_b), (O), \
                                                               (INV), (T_LO), (T_HI),       \
                                                               &pyrt_eb, pyrt_nx, pyrt_ny,  \
                                                               pyrt_nz);                    \
                } else {                                                                    \
                    pyrt_ha = (ACTIVE) && pyrt_box_hit(pyrt_node(bvh, pyrt_a), (O), (INV),  \
                                                       (T_LO), (T_HI), &pyrt_ea);           \
                    pyrt_hb = (ACTIVE) && pyrt_box_hit(pyrt_node(bvh, pyrt_b), (O), (INV),  \
                                                       (T_LO), (T_HI), &pyrt_eb);           \
                }                                                                           \
                pyrt_ga = pyrt_any(pyrt_ha);                                                \
                pyrt_gb = pyrt_any(pyrt_hb);                                                \
                if (pyrt_ga && pyrt_gb) {                                                   \
                    pyrt_na = pyrt_reduce_min_real(pyrt_ha ? pyrt_ea : (realv)INFINITY);    \
                    pyrt_nb = pyrt_reduce_min_real(pyrt_hb ? pyrt_eb : (realv)INFINITY);    \
                }                                                                           \
            }                                                                               \
            if (FACES) { /* a constant; the far child first: it waits longest */            \
                if (pyrt_gb)                                                                \
                    pyrt_prefetch_faces(tri_r, pyrt_node(bvh, pyrt_b));                     \
                if (pyrt_ga)                                                                \
                    pyrt_prefetch_faces(tri_r, pyrt_node(bvh, pyrt_a));                     \
            }                                                                               \
            if (pyrt_ga && pyrt_gb) {                                                       \
                int pyrt_far = pyrt_na <= pyrt_nb ? pyrt_b : pyrt_a;                        \
                pyrt_cur = pyrt_na <= pyrt_nb ? pyrt_a : pyrt_b;                            \
                if (pyrt_sp < PYRT_BVH_STACK) {                                             \
                    pyrt_stack_near[pyrt_sp] = PYRT_MAX1(pyrt_na, pyrt_nb); /* the far's */ \
                    pyrt_stack[pyrt_sp++] = pyrt_far;                                       \
                }                                                                           \
            } else if (pyrt_ga) {                                                           \
                pyrt_cur = pyrt_a;                                                          \
            } else if (pyrt_gb) {                                                           \
                pyrt_cur = pyrt_b;                                                          \
            } else {                                                                        \
                PYRT_BVH_POP(ACTIVE, T_HI);                                                 \
            }                                                                               \
        }                                                                                   \
    }
