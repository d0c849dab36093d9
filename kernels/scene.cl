/* scene.cl: every object of a scene intersected in one launch (meshes through their BVHs,
 * large scenes through a top-level BVH over the objects).
 *
 * Four epilogs share each primitive's one crossing routine: closest hit, any hit, count of
 * crossings, and the list of crossings. A crossing counts when t_min < t < t_max (open
 * window; NaN never counts).
 *
 * Each work-item carries PYRT_LANES rays (real.h): work-item w has rays w·LANES + l. The loop
 * over objects is the same for all lanes, so branching on an object's type or flags costs one
 * scalar branch, and each primitive's arithmetic runs on whole SIMD registers.
 *
 * Buffers (n rays, m objects, F triangles; reals are float or double by PYRT_REAL_DOUBLE):
 *   ray_o, ray_d      reals; ray i's origin is the 3 reals at 3·(i·o_stride + o_offset), its
 *                     direction likewise (stride 0 broadcasts one vector to every ray; an
 *                     (N, 6) ray array is read with stride 2 and offsets 0 and 1)
 *   t_min, t_max      reals at i·tmin_stride, i·tmax_stride (stride 0: one scalar)
 *   ray_shift         3 wides subtracted from every origin (0 but for far scenes, pack.py)
 *   obj_i             (m, 4) int: type, flags, first triangle, triangle count
 *   obj_r             (m, PYRT_OBJ_REALS): object_from_world (12, identity when none), the
 *                     reference point (3, object space), then the shape's parameters, and
 *                     at PYRT_BOUND a world-space sphere holding the object (pack.py)
 *   tri_r             (F, 9) reals: the vertices a, b, c of every mesh face, in its mesh's space,
 *                     each mesh's faces in its BVH's order
 *   bvh               every mesh's BVH nodes (triangle.cl); obj_i[4k + 2] is mesh k's first face
 *                     and obj_i[4k + 3] its root node
 *   tri_face          (F) int: face f's index within its mesh (the primitive id)
 *   top               int: the top-level BVH root (−1: none, objects are looped over in
 *                     order), the count and ids of the unbounded objects, then the object ids
 *                     the top-level leaves point at (pack.py)
 * Object k is geometry id k. A ray with a NaN or Inf component or a zero direction misses
 * everything.
 */
#include "sphere.cl"
#include "plane.cl"
#include "box.cl"
#include "cylinder.cl"
#include "cone.cl"
#include "disc.cl"
#include "triangle.cl"
#include "torus.cl"
#include "infinite.cl"
#include "common/lanes.h"

#define PYRT_SPHERE 0
#define PYRT_PLANE 1
#define PYRT_BOX 2
#define PYRT_CYLINDER 3
#define PYRT_CONE 4
#define PYRT_DISC 5
#define PYRT_MESH 6
#define PYRT_TORUS 7
#define PYRT_INF_CYLINDER 8
#define PYRT_INF_CONE 9

#define PYRT_FLAG_TRANSFORM 1

/* PYRT_TYPES (a build option, queries.py): bit 1 << type for each type the scene holds. The
 * code of the other types is left out of the program, so the compiler lays out registers for
 * the routines that run (a torus alone ran 25-40 % slower inside the every-type kernel, and
 * how much slower moved with unrelated changes elsewhere in it). Default: every type. */
#ifndef PYRT_TYPES
#define PYRT_TYPES 0x3FF
#endif
#define PYRT_HAS(T) (((PYRT_TYPES) >> (T)) & 1)

/* Types whose ray is moved next to the object's reference point (pyrt_local): all but the
 * planar ones met from the ray's own origin and the unbounded ones (a scalar or a mask). */
#define PYRT_RECENTRED(T)                                                                   \
    ((T) != PYRT_PLANE && (T) != PYRT_MESH && (T) != PYRT_INF_CYLINDER && (T) != PYRT_INF_CONE)

#define PYRT_OBJ_REALS 28
#ifndef PYRT_WITH_SURFACE
#define PYRT_WITH_SURFACE 1
#endif
#define PYRT_PRM 15 /* parameters start after the transform and the reference point */
#define PYRT_BOUND 24 /* world bounding sphere: centre (3), radius (< 0: unbounded); the
                       * slot before it holds radius + |centre| */

#define PYRT_SCENE_ARGS                                                                     \
    __global const real *ray_o, const uint o_stride, const uint o_offset,                   \
    __global const real *ray_d, const uint d_stride, const uint d_offset,                   \
    __global const real *t_min_buf, const uint tmin_stride,                                  \
    __global const real *t_max_buf, const uint tmax_stride,                                  \
    __global const int *obj_i, __global const wide *obj_r, const int n_obj,                  \
    __global const real *tri_r, __global const real *bvh,                                   \
    __global const int *tri_face, __global const int *top, const uint tile_w,               \
    const ulong n_rays, __global const wide *ray_shift

/* Ray index of lane l of work-item w, clamped to the last ray so that padding lanes read valid
 * memory (their results are never stored). */
#define PYRT_RAY_INDEX(w, l)                                                                \
    (pyrt_lane_ray((w), (l), tile_w) < n_rays ? pyrt_lane_ray((w), (l), tile_w) : n_rays - 1)

/* The ray of lane l of work-item w: w·LANES + l, or with tile_w > 0 (an image-shaped batch,
 * rows of tile_w rays, a multiple of PYRT_TILE_ROWS rows; 8 or 16 lanes) the 4-column tile w
 * in row-major tile order: a packet of neighbouring pixels has a smaller footprint than a row
 * of them, so a BVH walk shared by its lanes visits fewer nodes. */
PYRT_FN size_t pyrt_lane_ray(size_t w, uint l, uint tile_w)
{
#if PYRT_BLOCKS
    if (tile_w != 0) {
        size_t tiles = tile_w / 4;
        size_t tr = w / tiles, tc = w % tiles;
        return (tr * PYRT_TILE_ROWS + l / 4) * tile_w + tc * 4 + (l % 4);
    }
#endif
    return w * PYRT_LANES + l;
}

/* Whether all of work-item w's lanes hold rays (their loads and stores can be vectors). */
PYRT_FN bool pyrt_whole_work_item(size_t w, uint tile_w, ulong n_rays)
{
    return pyrt_lane_ray(w, PYRT_LANES - 1, tile_w) < n_rays;
}

/* pyrt_lane_ray(w, l, tile_w) − pyrt_lane_ray(w, 0, tile_w) */
PYRT_FN size_t pyrt_lane_offset(uint l, uint tile_w)
{
#if PYRT_BLOCKS
    if (tile_w != 0)
        return (size_t)(l / 4) * tile_w + (l % 4);
#endif
    return l;
}

#define PYRT_LOAD_RAYS(w)                                                                   \
    pyrt_load_rays((w), n_rays, tile_w, ray_o, o_stride, o_offset, ray_d, d_stride, d_offset, \
                   t_min_buf, tmin_stride, t_max_buf, tmax_stride, ray_shift)

/* One 3-vector per lane from a packed (N, 3) array read with a row stride (0: the same row
 * for every ray) and a row offset. */
PYRT_FN vec3 pyrt_load_rows(size_t w, ulong n_rays, uint tile_w, __global const real *a,
                            uint stride, uint offset)
{
    if (stride == 0)
        return v3_uniform(a + 3 * offset);
#if PYRT_BLOCKS
    if (stride == 1 && pyrt_whole_work_item(w, tile_w, n_rays))
        return pyrt_load3_rows(a + 3 * (pyrt_lane_ray(w, 0, tile_w) + offset), tile_w);
#endif
    realv x, y, z;
#if PYRT_LANES == 1
    size_t i = PYRT_RAY_INDEX(w, 0), j = 3 * (i * stride + offset);
    x = a[j];
    y = a[j + 1];
    z = a[j + 2];
#else
    PYRT_FOR_LANES(l) {
        size_t i = PYRT_RAY_INDEX(w, l), j = 3 * (i * stride + offset);
        x[l] = a[j];
        y[l] = a[j + 1];
        z[l] = a[j + 2];
    }
#endif
    return v3(x, y, z);
}

/* One real per lane, read with a stride (0: a scalar for every ray). */
PYRT_FN realv pyrt_load_reals(size_t w, ulong n_rays, uint tile_w, __global const real *a,
                              uint stride)
{
    if (stride == 0)
        return (realv)a[0];
#if PYRT_BLOCKS
    if (stride == 1 && pyrt_whole_work_item(w, tile_w, n_rays))
        return pyrt_load_rows_1(a + pyrt_lane_ray(w, 0, tile_w), tile_w);
#endif
#if PYRT_LANES == 1
    return a[PYRT_RAY_INDEX(w, 0) * stride];
#else
    realv x;
    PYRT_FOR_LANES(l) x[l] = a[PYRT_RAY_INDEX(w, l) * stride];
    return x;
#endif
}

PYRT_FN pyrt_ray pyrt_load_rays(size_t w, ulong n_rays, uint tile_w, __global const real *ray_o,
                                uint o_stride, uint o_offset, __global const real *ray_d,
                                uint d_stride, uint d_offset, __global const real *t_min_buf,
                                uint tmin_stride, __global const real *t_max_buf,
                                uint tmax_stride, __global const wide *ray_shift)
{
    pyrt_ray r;
    r.o = pyrt_load_rows(w, n_rays, tile_w, ray_o, o_stride, o_offset);
    /* a scene far from the origin is stored relative to ray_shift (pyrt/pack.py, world_shift):
     * origins given in the query's precision are moved here, in wide, and rounded once, the
     * numbers the host's float64 gives (it moves the others itself and passes 0 here) */
    wide sx = ray_shift[0], sy = ray_shift[1], sz = ray_shift[2];
    if (sx != (wide)0 || sy != (wide)0 || sz != (wide)0)
        r.o = v3_of(w3_sub(w3_of(r.o), w3((widev)sx, (widev)sy, (widev)sz)));
    r.d = pyrt_load_rows(w, n_rays, tile_w, ray_d, d_stride, d_offset);
    r.t_min = pyrt_load_reals(w, n_rays, tile_w, t_min_buf, tmin_stride);
    r.t_max = pyrt_load_reals(w, n_rays, tile_w, t_max_buf, tmax_stride);
    return r;
}

/* Store lane values of one work-item: STORE runs for each lane l whose ray i exists. A
 * work-item whose lanes all exist uses BLOCK instead (with PYRT_BLOCKS, see lanes.h). */
#if PYRT_LANES == 1
#define PYRT_STORE_LANES(w, STORE, BLOCK)                                                   \
    {                                                                                       \
        size_t i = (w);                                                                     \
        if (i < n_rays) {                                                                   \
            STORE                                                                           \
        }                                                                                   \
    }
#define PYRT_AT(v) (v)
#else
#if PYRT_BLOCKS
/* BLOCK runs with i0, the first lane's ray, and pyrt_row: 0 (consecutive rays) or tile_w
 * (a tile), for the *_rows stores of common/lanes.h */
#define PYRT_TRY_BLOCK(w, BLOCK)                                                            \
    if (pyrt_whole_work_item((w), tile_w, n_rays)) {                                        \
        size_t i0 = pyrt_lane_ray((w), 0, tile_w);                                          \
        size_t pyrt_row = tile_w;                                                           \
        BLOCK                                                                               \
    } else
#else
#define PYRT_TRY_BLOCK(w, BLOCK)
#endif
#define PYRT_STORE_LANES(w, STORE, BLOCK)                                                   \
    PYRT_TRY_BLOCK(w, BLOCK)                                                                \
    {                                                                                       \
        size_t pyrt_i0 = pyrt_lane_ray((w), 0, tile_w); /* one division, not one a lane */  \
        PYRT_FOR_LANES(l) {                                                                 \
            size_t i = pyrt_i0 + pyrt_lane_offset(l, tile_w);                               \
            if (i < n_rays) {                                                               \
                STORE                                                                       \
            }                                                                               \
        }                                                                                   \
    }
#define PYRT_AT(v) ((v)[l])
#endif

PYRT_FN __global const wide *pyrt_record(__global const wide *obj_r, int k)
{
    return obj_r + (size_t)k * PYRT_OBJ_REALS;
}

/* False when no active lane's ray can meet object k's bounding sphere with t_min < t < t_limit:
 * the object is skipped for the whole work-item (a one-level bounding volume; coherent rays,
 * such as a camera's or shadow rays, skip most objects). Conservative: the sphere is widened
 * by more than the rounding of c − o and of the products below, so a skip never drops a
 * crossing and results are the same as without it. `o_len` = |o| and `d_len` = |d| come from
 * pyrt_bound_ray, once per ray; no library call here (PoCL would spill around it). */
typedef struct {
    realv o_len, d_len, dd;
    bool on; /* false: nothing is culled */
} pyrt_bound_ray;

PYRT_FN pyrt_bound_ray pyrt_bound_prep_on(pyrt_ray r)
{
    pyrt_bound_ray b;
    b.dd = v3_dot(r.d, r.d);
    b.d_len = pyrt_sqrt(b.dd);
    b.o_len = v3_length(r.o);
    b.on = true;
    return b;
}

PYRT_FN pyrt_bound_ray pyrt_bound_prep(pyrt_ray r, int n_obj)
{
    pyrt_bound_ray b;
    b.o_len = b.d_len = b.dd = (realv)R(0.0);
    b.on = false;
    /* a lone object is never culled in the loop: an analytic one has no bounding sphere
     * (pack.py), and a mesh's was tested by pyrt_misses_everything already in the scene
     * kernels (the renderer's, which do not call it, cull nothing there, as before) */
    return n_obj == 1 ? b : pyrt_bound_prep_on(r);
}

PYRT_FN bool pyrt_may_hit_bound(__global const wide *rec, pyrt_ray r, pyrt_bound_ray b,
                                realv t_limit, maskv active)
{
    real rho = (real)rec[PYRT_BOUND + 3];
    if (rho < R(0.0) || !b.on)
        return true;
    vec3 oc = v3_sub(v3_rec(rec + PYRT_BOUND), r.o);
    /* rec[PYRT_BOUND − 1] is rho + |c|; |c − o| ≤ |c| + |o| bounds the margin without a
     * square root per object */
    realv rp = rho + R(32.0) * REAL_EPS * ((real)rec[PYRT_BOUND - 1] + b.o_len);
    vec3 cr = v3_cross(oc, r.d);
    realv tca = v3_dot(oc, r.d);
    maskv may = active && v3_dot(cr, cr) <= rp * rp * b.dd && tca + rp * b.d_len > r.t_min * b.dd &&
                tca - rp * b.d_len < t_limit * b.dd;
    return pyrt_any(may);
}

/* The crossings of object k (of any analytic type) along the lanes' rays. */
PYRT_FN void pyrt_analytic_crossings(int type, pyrt_local_ray lr, __global const wide *prm,
                                     int flags, pyrt_crossings *c)
{
    pyrt_crossings_clear(c);
    switch (type) {
#define PYRT_CASE(T, CALL)                                                                   \
    case T:                                                                                 \
        if (PYRT_HAS(T))                                                                    \
            CALL;                                                                           \
        break;
    PYRT_CASE(PYRT_SPHERE, sphere_crossings(lr, prm, flags, c))
    PYRT_CASE(PYRT_PLANE, plane_crossings(lr, prm, flags, c))
    PYRT_CASE(PYRT_BOX, box_crossings(lr, prm, flags, c))
    PYRT_CASE(PYRT_CYLINDER, cylinder_crossings(lr, prm, flags, c))
    PYRT_CASE(PYRT_CONE, cone_crossings(lr, prm, flags, c))
    PYRT_CASE(PYRT_DISC, disc_crossings(lr, prm, flags, c))
    PYRT_CASE(PYRT_TORUS, torus_crossings(lr, prm, flags, c))
    PYRT_CASE(PYRT_INF_CYLINDER, infinite_cylinder_crossings(lr, prm, c))
    PYRT_CASE(PYRT_INF_CONE, infinite_cone_crossings(lr, prm, c))
#undef PYRT_CASE
    default: break;
    }
}

/* How many crossing slots a type fills (the others stay NaN, see hit.h). */
PYRT_FN int pyrt_slots(int type)
{
    return type == PYRT_PLANE || type == PYRT_DISC ? 1
           : (type == PYRT_CYLINDER || type == PYRT_CONE || type == PYRT_TORUS ? 4 : 2);
}

/* Object k's ray, in its frame: what every epilog starts from. real_ray: (ow, dw) hold a ray
 * of `real`s (nothing to lose by starting from it in real). */
PYRT_FN pyrt_local_ray pyrt_object_ray(wvec3 ow, wvec3 dw, __global const wide *rec, int type,
                                       int flags, bool real_ray)
{
    /* planes are met in world space (plane.cl) */
    bool recentre = PYRT_RECENTRED(type);
    bool xf = (flags & PYRT_FLAG_TRANSFORM) != 0 && type != PYRT_PLANE;
    /* a mesh in world space: the ray as it came (the BVH walk reads lr.o, lr.d only) */
    if (real_ray && !xf && type == PYRT_MESH)
        return pyrt_local_as_is(ow, dw);
#if PYRT_REAL_DOUBLE
    if (type == PYRT_INF_CONE) /* its double-double polish (infinite.cl) */
        return pyrt_local_split(ow, dw, pyrt_frame_uniform(rec), xf);
#else
    /* the shapes whose crossings read only the rounded local ray (lr.o, lr.d) */
    if (real_ray && !xf && (type == PYRT_SPHERE || type == PYRT_BOX || type == PYRT_CYLINDER ||
                            type == PYRT_CONE || type == PYRT_TORUS))
        return pyrt_local_real(ow, dw, pyrt_frame_uniform(rec));
#endif
    return pyrt_local(ow, dw, pyrt_frame_uniform(rec), xf, PYRT_MASK(recentre));
}

/* World-space unit normal and uv of each lane's crossing at the local point pp: object k
 * (type `type`) at local t `tl` on `part`; for mesh faces bary is their (u, v) and pp their
 * geometric normal (pyrt_offer_face), `part` unused. Lanes may hold different objects: their
 * records are gathered, and only the types present in some lane are evaluated. */
PYRT_FN vec3 pyrt_surface(wvec3 ow, wvec3 dw, vec3 pp, idxv k, idxv type, idxv part, realv tl,
                          vec2 bary, __global const int *obj_flags, __global const wide *obj_r,
                          vec2 *uv)
{
    /* all lanes on one object (always so with one lane): plain loads instead of gathers */
    int k_max = (int)pyrt_reduce_max(k), k_min = (int)pyrt_reduce_min(k);
    int uniform = k_min == k_max ? k_max * PYRT_OBJ_REALS : -1;
    idxv offset = k * PYRT_OBJ_REALS;
    pyrt_frame f;
    bool xf = true;
    if (uniform >= 0) {
        f = pyrt_frame_uniform(obj_r + uniform);
        xf = (obj_flags[4 * k_max] & PYRT_FLAG_TRANSFORM) != 0;
    } else {
        f = pyrt_frame_gather(obj_r, offset);
    }
    maskv recentre = PYRT_RECENTRED(type);
    /* the hit point in the local frame of the loop (planes: world space, see plane.cl) */
    vec3 p = pp;
    maskv plane = type == PYRT_PLANE;
    if (xf && pyrt_any(plane))
        p = v3_select(plane, pyrt_point_to_object(f, pp), p);
    pyrt_lrec prm;
    prm.base = obj_r + PYRT_PRM;
    prm.offset = offset;
    prm.uniform = uniform;
    vec3 n = v3_zero();
    vec2 st = v2((realv)R(0.0), (realv)R(0.0));
#define PYRT_SURFACE_OF(TYPE, name)                                                        \
    {                                                                                      \
        maskv here = type == PYRT_##TYPE;                                                  \
        if (PYRT_HAS(PYRT_##TYPE) && pyrt_any(here)) {                                     \
            n = v3_select(here, name##_normal(p, part, prm), n);                           \
            vec2 s = name##_uv(p, part, prm);                                              \
            st = v2(here ? s.u : st.u, here ? s.v : st.v);                                 \
        }                                                                                  \
    }
    PYRT_SURFACE_OF(SPHERE, sphere)
    PYRT_SURFACE_OF(PLANE, plane)
    PYRT_SURFACE_OF(BOX, box)
    PYRT_SURFACE_OF(CYLINDER, cylinder)
    PYRT_SURFACE_OF(CONE, cone)
    PYRT_SURFACE_OF(DISC, disc)
    PYRT_SURFACE_OF(TORUS, torus)
    PYRT_SURFACE_OF(INF_CYLINDER, infinite_cylinder)
    PYRT_SURFACE_OF(INF_CONE, infinite_cone)
#undef PYRT_SURFACE_OF
    /* thin tubes (r < (R + r)/10) take the normal refined in wide (torus.cl): a float32 hit
     * point's error δ turns into δ/r there; fat ones are within 2e-6 rad without it */
    maskv torus = type == PYRT_TORUS;
    if (PYRT_HAS(PYRT_TORUS) && pyrt_any(torus)) {
        maskv thin = torus && lrec_at(prm, 1) < R(0.1) * (lrec_at(prm, 0) + lrec_at(prm, 1));
        if (pyrt_any(thin)) {
            pyrt_local_ray lr = pyrt_local(ow, dw, f, xf, recentre);
            n = v3_select(thin, torus_normal_refined(lr, tl, prm), n);
        }
    }
    maskv unbounded = type == PYRT_INF_CYLINDER || type == PYRT_INF_CONE;
    if ((PYRT_HAS(PYRT_INF_CYLINDER) || PYRT_HAS(PYRT_INF_CONE)) && pyrt_any(unbounded)) {
        pyrt_local_ray lr = pyrt_local(ow, dw, f, xf, recentre);
        n = v3_select(unbounded, infinite_normal_refined(lr, tl, prm, type == PYRT_INF_CONE), n);
    }
    maskv mesh = type == PYRT_MESH;
    if (PYRT_HAS(PYRT_MESH) && pyrt_any(mesh)) {
        n = v3_select(mesh, pp, n); /* the face normal, from pyrt_offer_face */
        st = v2(mesh ? bary.u : st.u, mesh ? bary.v : st.v);
    }
    *uv = st;
    /* all lanes on one untransformed object: its normal is already in world space */
    return v3_normalize(xf ? pyrt_xform_normal_to_world(f, n) : n);
}

/* ---- closest hit ------------------------------------------------------------------------ */
typedef struct {
    realv t;    /* world t; starts at t_max */
    realv tl;   /* the same crossing's local t, for the surface */
    idxv k;     /* object (= geometry id), −1 */
    idxv type;
    idxv part;  /* part; for a mesh face its index in the mesh (the primitive id) */
    vec2 bary;
    vec3 p;     /* the hit point in the object's local frame; for a mesh face, its geometric
                 * normal (B − A) × (C − A) instead (the surface stage needs no more) */
} pyrt_best;

/* Keep the crossing where it is nearer. Objects are visited in id order and only a strictly
 * nearer crossing replaces the best, so ties go to the lower geometry id. */
PYRT_FN void pyrt_take(pyrt_best *b, maskv better, realv t, realv tl, int k, int type,
                       idxv part, vec2 bary, pyrt_local_ray lr)
{
    b->t = better ? t : b->t;
    b->k = better ? (idxv)k : b->k;
    b->type = better ? (idxv)type : b->type;
    b->part = better ? part : b->part;
#if PYRT_WITH_SURFACE /* what only the surface stage needs */
    b->p = v3_select(better, v3_madd(lr.o, tl, lr.d), b->p);
    b->tl = better ? tl : b->tl;
    b->bary = v2(better ? bary.u : b->bary.u, better ? bary.v : b->bary.v);
#endif
}

PYRT_FN void pyrt_offer(pyrt_best *b, realv t, realv tl, int k, int type, idxv part,
                        vec2 bary, realv t_min, pyrt_local_ray lr)
{
    /* objects may be visited out of id order (a top-level BVH): an exact tie goes to the
     * lower geometry id, as in a loop over the objects in order */
    pyrt_take(b, t > t_min && (t < b->t || (t == b->t && (idxv)k < b->k)), t, tl, k, type,
              part, bary, lr);
}

/* A mesh face f (global index) of object k: nearer wins, and on an exact tie with another face
 * of the same mesh (a ray through a shared edge or vertex) the lower face index wins, as in a
 * loop over the faces in order, whatever order the BVH visits them in. The best keeps the
 * face's index in its mesh (tri_face[f]), read once here rather than gathered per lane. */
PYRT_FN void pyrt_offer_face(pyrt_best *b, realv t, int k, int f, vec2 bary, realv t_min,
                             __global const int *tri_face, __global const real *tri_r)
{
    maskv in_window = t > t_min && t <= b->t; /* NaN (no crossing) fails both */
    if (!pyrt_any(in_window))
        return;
    maskv better = in_window && t < b->t;
    int face = tri_face[f];
    /* the tie rules only where some lane ties (rays through shared edges and vertices) */
    maskv tie = in_window && t == b->t;
    if (pyrt_any(tie))
        better = better ||
                 (tie && ((idxv)k < b->k || (b->k == (idxv)k && (idxv)face < b->part)));
    if (!pyrt_any(better))
        return;
    b->t = better ? t : b->t;
    b->k = better ? (idxv)k : b->k;
    b->type = better ? (idxv)PYRT_MESH : b->type;
    b->part = better ? (idxv)face : b->part;
#if PYRT_WITH_SURFACE
    /* the face's normal from its vertices, the same in every lane: computed here, once per
     * face taken, rather than gathered for each lane in the surface stage */
    b->p = v3_select(better, triangle_face_normal(tri_r + (size_t)f * 9), b->p);
    b->tl = better ? t : b->tl;
    b->bary = v2(better ? bary.u : b->bary.u, better ? bary.v : b->bary.v);
#endif
}

/* Every face f (global index) of mesh object K in a BVH leaf that some lane of ACTIVE may
 * reach with t in [T_LO, T_HI] (PYRT_BVH_WALK; STOP ends the walk): the block (the variadic
 * rest) runs with the lanes' crossing `pyrt_t` of the local ray LR with face f (NaN: none)
 * and its barycentric `pyrt_u`, `pyrt_v`. HALF_OPEN: triangle_solve's (a constant). */
#define PYRT_MESH_FACES(LR, K, ACTIVE, T_LO, T_HI, STOP, HALF_OPEN, ...)                   \
    {                                                                                       \
        vec3 pyrt_inv = pyrt_slab_inverse((LR).d);                                          \
        pyrt_shear pyrt_sh = triangle_shear((LR).o, (LR).d); /* once per ray, not a face */ \
        PYRT_BVH_WALK((LR).o, pyrt_inv, obj_i[4 * (K) + 3], (ACTIVE), (T_LO), (T_HI), (STOP), \
                      1, {                                                                  \
            for (int f = pyrt_f0; f < pyrt_f1; f++) {                                       \
                realv pyrt_u, pyrt_v;                                                       \
                bool pyrt_some;                                                             \
                realv pyrt_t = triangle_intersect_at((LR).o, pyrt_sh, tri_r + (size_t)f * 9,  \
                                                     &pyrt_u, &pyrt_v, &pyrt_some,          \
                                                     (HALF_OPEN));                          \
                if (!pyrt_some) /* no lane crosses the face: nothing to offer */            \
                    continue;                                                               \
                __VA_ARGS__                                                                 \
            }                                                                               \
        })                                                                                  \
    }

/* Torus k's crossings offered to the closest-hit search nearest first, each root polished only
 * where it may still come before the lane's best (torus_polish moves a root by at most
 * torus_polish_reach): the same hit as offering all four polished roots, for the cost of
 * about one polish instead of four. */
PYRT_FN void pyrt_closest_torus(pyrt_best *best, int k, pyrt_ray r, pyrt_local_ray lr,
                                __global const wide *prm, maskv valid)
{
    torus_frame tf;
    realv x[4];
    if (!torus_sorted_roots(lr, prm, &tf, x))
        return;
    vec2 none = v2((realv)R(0.0), (realv)R(0.0));
    maskv open = valid && tf.reach;
    for (int i = 0; i < 4; i++) {
        maskv wanted = torus_root_in_reach(&tf, lr, x[i], r.t_min, best->t, &open);
        if (!pyrt_any(open))
            return;
        if (!pyrt_any(wanted))
            continue;
        realv tl = wanted ? torus_polished_t(&tf, x[i]) : (realv)NAN;
        pyrt_offer(best, pyrt_world_t(lr, tl), tl, k, PYRT_TORUS, (idxv)0, none, r.t_min, lr);
    }
}

/* Object k's crossings offered to the closest-hit search. */
PYRT_FN void pyrt_closest_object(pyrt_best *best, int k, pyrt_ray r, wvec3 ow, wvec3 dw,
                                 bool real_ray, maskv valid, pyrt_bound_ray bound,
                                 __global const int *obj_i, __global const wide *obj_r,
                                 __global const real *tri_r, __global const real *bvh,
                                 __global const int *tri_face)
{
    int type = obj_i[4 * k], flags = obj_i[4 * k + 1];
    __global const wide *rec = pyrt_record(obj_r, k);
    if (!pyrt_may_hit_bound(rec, r, bound, best->t, valid))
        return;
    pyrt_local_ray lr = pyrt_object_ray(ow, dw, rec, type, flags, real_ray);
    if (PYRT_HAS(PYRT_MESH) && type == PYRT_MESH) {
        PYRT_MESH_FACES(lr, k, valid, r.t_min, best->t, false, false, {
            pyrt_offer_face(best, pyrt_t, k, f, v2(pyrt_u, pyrt_v), r.t_min, tri_face, tri_r);
        })
        return;
    }
    if (PYRT_HAS(PYRT_TORUS) && type == PYRT_TORUS) {
        pyrt_closest_torus(best, k, r, lr, rec + PYRT_PRM, valid);
        return;
    }
    vec2 none = v2((realv)R(0.0), (realv)R(0.0));
    pyrt_crossings c;
    pyrt_analytic_crossings(type, lr, rec + PYRT_PRM, flags, &c);
    int slots = pyrt_slots(type);
    pyrt_offer(best, pyrt_world_t(lr, c.t0), c.t0, k, type, c.p0, none, r.t_min, lr);
    if (slots > 1)
        pyrt_offer(best, pyrt_world_t(lr, c.t1), c.t1, k, type, c.p1, none, r.t_min, lr);
    if (slots > 2) {
        pyrt_offer(best, pyrt_world_t(lr, c.t2), c.t2, k, type, c.p2, none, r.t_min, lr);
        pyrt_offer(best, pyrt_world_t(lr, c.t3), c.t3, k, type, c.p3, none, r.t_min, lr);
    }
}

/* Every object k that work-item lanes `ACTIVE` of ray R may meet before T_HI runs BODY: all
 * objects in id order, or with a top-level BVH (top[0] ≥ 0, pack.py) the unbounded ones
 * (top[2 .. 2 + top[1])) and then the leaves of a walk over the objects' world boxes, whose
 * object ids sit in `top` too. STOP ends the visit early. */
#define PYRT_FOR_OBJECTS(K, R_, ACTIVE, T_HI, STOP, ...)                                   \
    if (top[0] < 0) {                                                                       \
        for (int K = 0; K < n_obj; K++) {                                                   \
            if (STOP)                                                                       \
                break;                                                                      \
            __VA_ARGS__                                                                     \
        }                                                                                   \
    } else {                                                                                \
        for (int pyrt_j = 0; pyrt_j < top[1]; pyrt_j++) {                                   \
            int K = top[2 + pyrt_j];                                                        \
            __VA_ARGS__                                                                     \
        }                                                                                   \
        vec3 pyrt_top_inv = pyrt_slab_inverse((R_).d);                                      \
        PYRT_BVH_WALK((R_).o, pyrt_top_inv, top[0], (ACTIVE), (R_).t_min, (T_HI), (STOP),     \
                      0, {                                                                  \
            for (int pyrt_j = pyrt_f0; pyrt_j < pyrt_f1; pyrt_j++) {                        \
                int K = top[pyrt_j];                                                        \
                __VA_ARGS__                                                                 \
            }                                                                               \
        })                                                                                  \
    }

/* The closest crossing of each lane's ray r (ow, dw: the same ray in `wide`, more exact than r
 * unless real_ray): what pyrt_closest stores and the renderer (render.cl) shades. skip: an
 * object left out (the renderer's rays leaving a convex surface, pyrt_cannot_meet_again), or
 * −1. An out-parameter, not a returned struct: a returned copy kept the whole record in
 * memory, every update a store, and the every-output closest hit ran 35 % slower. */
PYRT_FN void pyrt_find_closest(pyrt_best *best, pyrt_ray r, wvec3 ow, wvec3 dw, bool real_ray,
                               __global const int *obj_i, __global const wide *obj_r,
                               const int n_obj, __global const real *tri_r,
                               __global const real *bvh, __global const int *tri_face,
                               __global const int *top, int skip)
{
    best->t = r.t_max;
    best->tl = (realv)R(0.0);
    best->k = best->type = best->part = (idxv)(-1);
    best->bary = v2((realv)R(0.0), (realv)R(0.0));
    best->p = v3_zero();
    maskv valid = pyrt_ray_valid(r);
    pyrt_bound_ray bound = pyrt_bound_prep(r, n_obj);
    PYRT_FOR_OBJECTS(k, r, valid, best->t, false, {
        if (k != skip)
            pyrt_closest_object(best, k, r, ow, dw, real_ray, valid, bound, obj_i, obj_r, tri_r,
                                bvh, tri_face);
    })
}

/* ---- the early exit -----------------------------------------------------------------------
 * Whether no lane of a work-item's valid rays r can meet anything within (t_min, t_max): the
 * scene's only object, a mesh of LONE_MESH_EXIT_FACES faces or more (pack.py), whose world
 * bounding sphere (pyrt_may_hit_bound) or, where untransformed, root box the rays miss; or a
 * top-level BVH's root box, when no unbounded object lies outside it. The answers are then
 * misses, stored straight away instead of after the walk's set-up (the widened ray, the object
 * loop, the slab inverse and the shear, the best-hit record: ~300 instructions a single ray,
 * ~760 a packet, where the whole walk is one box test). Of the benchmark's 1024x1024 camera
 * rays at the icospheres, 70 % of the packets miss the sphere and 25 % the box; of its random
 * rays 73 % miss the box. These are the tests the walk itself starts with, on the same values
 * (the loop's bounding test with the window's end as its limit, PYRT_BVH_WALK's root box with
 * T_HI = t_max): they decide as the walk would, and skip nothing it would visit. */
PYRT_FN bool pyrt_misses_everything(pyrt_ray r, const int n_obj, __global const int *obj_i,
                                    __global const wide *obj_r, __global const real *bvh,
                                    __global const int *top)
{
    int root = -1;
    if (top[0] >= 0) { /* a top-level BVH, and no unbounded objects outside it */
        if (top[1] != 0)
            return false;
        root = top[0];
    } else if (PYRT_HAS(PYRT_MESH) && n_obj == 1 && obj_i[0] == PYRT_MESH &&
               obj_r[PYRT_BOUND + 3] >= 0) { /* a mesh big enough to gain (pack.py) */
        if (!pyrt_may_hit_bound(obj_r, r, pyrt_bound_prep_on(r), r.t_max, pyrt_ray_valid(r)))
            return true;
        if ((obj_i[1] & PYRT_FLAG_TRANSFORM) == 0)
            root = obj_i[3];
    }
    if (root < 0)
        return false;
    realv entry;
    vec3 inv = pyrt_slab_inverse(r.d);
    return !pyrt_any(pyrt_box_hit(pyrt_node(bvh, root), r.o, inv, r.t_min, r.t_max, &entry));
}

/* scene_closest_hit's per-ray outputs of work-item w: t, geometry and primitive ids, hit. */
PYRT_FN void pyrt_store_ids(size_t w, const uint tile_w, const ulong n_rays, realv t_hit,
                            idxv geom, idxv prim, idxv hit01, __global real *t_out,
                            __global int *geom_out, __global int *prim_out,
                            __global uchar *hit_out)
{
    PYRT_STORE_LANES(w, {
        t_out[i] = PYRT_AT(t_hit);
        geom_out[i] = (int)PYRT_AT(geom);
        prim_out[i] = (int)PYRT_AT(prim);
        hit_out[i] = (uchar)PYRT_AT(hit01);
    }, {
        pyrt_store_rows(t_hit, t_out + i0, pyrt_row);
        pyrt_store_int_rows(geom, geom_out + i0, pyrt_row);
        pyrt_store_int_rows(prim, prim_out + i0, pyrt_row);
        pyrt_store_uchar_rows(hit01, hit_out + i0, pyrt_row);
    })
}

/* ... and its surface outputs: uv, normal, front. */
PYRT_FN void pyrt_store_surface(size_t w, const uint tile_w, const ulong n_rays, realv u, realv v,
                                vec3 n, idxv front, __global real *uv_out,
                                __global real *normal_out, __global uchar *front_out)
{
    PYRT_STORE_LANES(w, {
        uv_out[2 * i] = PYRT_AT(u);
        uv_out[2 * i + 1] = PYRT_AT(v);
        normal_out[3 * i] = PYRT_AT(n.x);
        normal_out[3 * i + 1] = PYRT_AT(n.y);
        normal_out[3 * i + 2] = PYRT_AT(n.z);
        front_out[i] = (uchar)PYRT_AT(front);
    }, {
        pyrt_store2_rows(u, v, uv_out + 2 * i0, pyrt_row);
        pyrt_store3_rows(n, normal_out + 3 * i0, pyrt_row);
        pyrt_store_uchar_rows(front, front_out + i0, pyrt_row);
    })
}

/* The closest hit of work-item w's lanes and its outputs (scene_closest_hit). */
/* Outputs: t (n) real, INFINITY on a miss; geom (n) int, −1; prim (n) int, −1; hit (n) uchar;
 * uv (n, 2) real;
 * normal (n, 3) real, world space, unit, outward (not flipped toward the ray), 0 on a miss;
 * front (n) uchar, 1 where dot(d, normal) < 0. Built with -D PYRT_WITH_SURFACE=0 (cast_rays(
 * surface=False)) only t, geom and prim are written (the others may be 1-element dummies). */
PYRT_FN void pyrt_closest(size_t w, pyrt_ray r, wvec3 ow, wvec3 dw, bool real_ray,
                          __global const int *obj_i,
                          __global const wide *obj_r, const int n_obj,
                          __global const real *tri_r, __global const real *bvh,
                          __global const int *tri_face,
                          __global const int *top, const uint tile_w, const ulong n_rays,
                          __global real *t_out,
                          __global int *geom_out, __global int *prim_out,
                          __global uchar *hit_out, __global real *uv_out,
                          __global real *normal_out, __global uchar *front_out)
{
    pyrt_best best;
    pyrt_find_closest(&best, r, ow, dw, real_ray, obj_i, obj_r, n_obj, tri_r, bvh, tri_face,
                      top, -1);
    maskv hit = best.k >= 0 && pyrt_ray_valid(r);
    /* lanes that missed take a lane that hit's object, so that the surface stage sees one
     * object whenever all hits are on one */
    idxv k_safe = hit ? best.k : (idxv)pyrt_reduce_max(hit ? best.k : (idxv)0);
    idxv prim = best.part; /* a mesh face's index in its mesh (pyrt_offer_face) */
    realv t_hit = hit ? best.t : (realv)INFINITY;
    idxv geom = hit ? best.k : (idxv)(-1);
    prim = hit ? prim : (idxv)(-1);
    idxv hit01 = hit ? (idxv)1 : (idxv)0;
    pyrt_store_ids(w, tile_w, n_rays, t_hit, geom, prim, hit01, t_out, geom_out, prim_out,
                   hit_out);
#if PYRT_WITH_SURFACE
    vec2 uv;
    vec3 n = pyrt_surface(ow, dw, best.p, k_safe, hit ? best.type : (idxv)(-1), best.part, best.tl,
                          best.bary, obj_i + 1, obj_r, &uv);
    realv zero = (realv)R(0.0);
    realv u = hit ? uv.u : zero, v = hit ? uv.v : zero;
    n = v3_select(hit, n, v3_zero());
    idxv front = v3_dot(r.d, n) < R(0.0) ? (idxv)1 : (idxv)0;
    pyrt_store_surface(w, tile_w, n_rays, u, v, n, front, uv_out, normal_out, front_out);
#endif
}

/* pyrt_closest's outputs for lanes that all missed: what it stores for them. */
PYRT_FN void pyrt_store_misses(size_t w, const uint tile_w, const ulong n_rays,
                               __global real *t_out, __global int *geom_out,
                               __global int *prim_out, __global uchar *hit_out,
                               __global real *uv_out, __global real *normal_out,
                               __global uchar *front_out)
{
    idxv none = (idxv)(-1), no = (idxv)0;
    pyrt_store_ids(w, tile_w, n_rays, (realv)INFINITY, none, none, no, t_out, geom_out, prim_out,
                   hit_out);
#if PYRT_WITH_SURFACE
    realv zero = (realv)R(0.0);
    pyrt_store_surface(w, tile_w, n_rays, zero, zero, v3_zero(), no, uv_out, normal_out,
                       front_out);
#endif
}

#ifndef PYRT_NO_SCENE_KERNELS /* render.cl includes this file for its routines only */
__kernel void scene_closest_hit(PYRT_SCENE_ARGS, __global real *t_out, __global int *geom_out,
                                __global int *prim_out, __global uchar *hit_out,
                                __global real *uv_out, __global real *normal_out,
                                __global uchar *front_out)
{
    size_t w = get_global_id(0);
    pyrt_ray r = PYRT_LOAD_RAYS(w);
    if (pyrt_misses_everything(r, n_obj, obj_i, obj_r, bvh, top)) {
        pyrt_store_misses(w, tile_w, n_rays, t_out, geom_out, prim_out, hit_out, uv_out,
                          normal_out, front_out);
        return;
    }
    pyrt_closest(w, r, w3_of(r.o), w3_of(r.d), true, obj_i, obj_r, n_obj, tri_r, bvh, tri_face,
                 top, tile_w, n_rays, t_out, geom_out, prim_out, hit_out, uv_out, normal_out,
                 front_out);
}
#endif

/* ---- any hit and count ------------------------------------------------------------------ */
PYRT_FN idxv pyrt_in_window(realv t, realv t_min, realv t_max)
{
    return pyrt_t_in_window(t, t_min, t_max) ? (idxv)1 : (idxv)0;
}

/* 1 in the lanes of `active` where torus k has a crossing in the window, else 0 (any hit):
 * the sorted roots polished in turn, only where they may fall in a window still open, so a
 * shadow ray usually polishes one root instead of four (as pyrt_closest_torus). */
PYRT_FN idxv pyrt_torus_any(pyrt_ray r, pyrt_local_ray lr, __global const wide *prm,
                            maskv active)
{
    torus_frame tf;
    realv x[4];
    idxv found = (idxv)0;
    if (!torus_sorted_roots(lr, prm, &tf, x))
        return found;
    maskv open = active && tf.reach;
    for (int i = 0; i < 4; i++) {
        maskv wanted = torus_root_in_reach(&tf, lr, x[i], r.t_min, r.t_max, &open);
        if (!pyrt_any(open))
            break;
        if (!pyrt_any(wanted))
            continue;
        realv t = pyrt_world_t(lr, torus_polished_t(&tf, x[i]));
        maskv hit = wanted && pyrt_t_in_window(t, r.t_min, r.t_max);
        found = hit ? (idxv)1 : found;
        open = open && !hit;
    }
    return found;
}

/* The crossings of object k in each lane's window (with `stop`, lanes of `active` only). */
PYRT_FN idxv pyrt_tally_object(int k, pyrt_ray r, wvec3 ow, wvec3 dw, maskv active,
                               pyrt_bound_ray bound, __global const int *obj_i,
                               __global const wide *obj_r, __global const real *tri_r,
                               __global const real *bvh, bool stop)
{
    int type = obj_i[4 * k], flags = obj_i[4 * k + 1];
    __global const wide *rec = pyrt_record(obj_r, k);
    idxv count = (idxv)0;
    if (!pyrt_may_hit_bound(rec, r, bound, r.t_max, active))
        return count;
    pyrt_local_ray lr = pyrt_object_ray(ow, dw, rec, type, flags, true);
    if (PYRT_HAS(PYRT_MESH) && type == PYRT_MESH) {
        /* a count: each crossing of the surface once (an any hit: every face, the surest) */
        PYRT_MESH_FACES(lr, k, active, r.t_min, r.t_max, stop && !pyrt_any(active && count == 0),
                        !stop, { count += pyrt_in_window(pyrt_t, r.t_min, r.t_max); })
        return count;
    }
    if (PYRT_HAS(PYRT_TORUS) && type == PYRT_TORUS && stop)
        return pyrt_torus_any(r, lr, rec + PYRT_PRM, active);
    pyrt_crossings c;
    pyrt_analytic_crossings(type, lr, rec + PYRT_PRM, flags, &c);
    return pyrt_in_window(pyrt_world_t(lr, c.t0), r.t_min, r.t_max) +
           pyrt_in_window(pyrt_world_t(lr, c.t1), r.t_min, r.t_max) +
           pyrt_in_window(pyrt_world_t(lr, c.t2), r.t_min, r.t_max) +
           pyrt_in_window(pyrt_world_t(lr, c.t3), r.t_min, r.t_max);
}

/* The crossings of every object in each lane's window, counted; with stop, the loop ends
 * once every lane has one (any hit). casts: null, or one flag per object, 0 where its crossings
 * do not count (the renderer's no_shadow objects for shadow rays); skip: an object left out,
 * or −1 (as pyrt_find_closest). */
PYRT_FN idxv pyrt_tally(pyrt_ray r, __global const int *obj_i, __global const wide *obj_r,
                        int n_obj, __global const real *tri_r, __global const real *bvh,
                        __global const int *top, bool stop, __global const uchar *casts,
                        int skip)
{
    wvec3 ow = w3_of(r.o), dw = w3_of(r.d);
    idxv count = (idxv)0;
    /* an empty window counts nothing: such lanes drop out of the early exit (the renderer's
     * shadow rays for lights behind the surface) */
    maskv valid = pyrt_ray_valid(r) && r.t_max > r.t_min;
    pyrt_bound_ray bound = pyrt_bound_prep(r, n_obj);
    PYRT_FOR_OBJECTS(k, r, stop ? valid && count == 0 : valid, r.t_max,
                     stop && !pyrt_any(valid && count == 0), {
        if (k != skip && (casts == 0 || casts[k]))
            count += pyrt_tally_object(k, r, ow, dw, stop ? valid && count == 0 : valid, bound,
                                       obj_i, obj_r, tri_r, bvh, stop);
    })
    return valid ? count : (idxv)0;
}

#ifndef PYRT_NO_SCENE_KERNELS
/* Output: occluded (n) uchar, 1 when any crossing lies in the window. */
__kernel void scene_any_hit(PYRT_SCENE_ARGS, __global uchar *occluded_out)
{
    size_t w = get_global_id(0);
    pyrt_ray r = PYRT_LOAD_RAYS(w);
    idxv count = pyrt_misses_everything(r, n_obj, obj_i, obj_r, bvh, top)
                     ? (idxv)0 : pyrt_tally(r, obj_i, obj_r, n_obj, tri_r, bvh, top, true, 0, -1);
    PYRT_STORE_LANES(w, { occluded_out[i] = PYRT_AT(count) > 0 ? 1 : 0; },
                     { pyrt_store_uchar_rows(count > 0 ? (idxv)1 : (idxv)0, occluded_out + i0,
                                             pyrt_row); })
}

/* Output: count (n) int, the crossings in the window. */
__kernel void scene_count(PYRT_SCENE_ARGS, __global int *count_out)
{
    size_t w = get_global_id(0);
    pyrt_ray r = PYRT_LOAD_RAYS(w);
    idxv count = pyrt_misses_everything(r, n_obj, obj_i, obj_r, bvh, top)
                     ? (idxv)0 : pyrt_tally(r, obj_i, obj_r, n_obj, tri_r, bvh, top, false, 0, -1);
    PYRT_STORE_LANES(w, { count_out[i] = (int)PYRT_AT(count); },
                     { pyrt_store_int_rows(count, count_out + i0, pyrt_row); })
}
#endif

/* ---- the list of crossings (built with PYRT_LANES = 1) ---------------------------------- */
/* Ray i's crossings go to the CSR slots from offsets[i] (a scan of scene_count), sorted by
 * (t, geometry id, part): a deterministic order. */
#if PYRT_LANES == 1 && !defined(PYRT_NO_SCENE_KERNELS)
PYRT_FN void pyrt_list_put(long s, real t, int gid, int part, vec3 n, __global real *t_out,
                           __global int *geom_out, __global int *prim_out,
                           __global real *normal_out)
{
    t_out[s] = t;
    geom_out[s] = gid;
    prim_out[s] = part;
    normal_out[3 * s] = n.x;
    normal_out[3 * s + 1] = n.y;
    normal_out[3 * s + 2] = n.z;
}

__kernel void scene_list(PYRT_SCENE_ARGS, __global const long *offsets, __global real *t_out,
                         __global int *geom_out, __global int *prim_out,
                         __global real *normal_out)
{
    size_t i = get_global_id(0);
    if (i >= n_rays)
        return;
    pyrt_ray r = PYRT_LOAD_RAYS(i);
    if (!pyrt_ray_valid(r))
        return;
    wvec3 ow = w3_of(r.o), dw = w3_of(r.d);
    long first = offsets[i], count = 0;
    vec2 uv, none = v2(R(0.0), R(0.0));
    for (int k = 0; k < n_obj; k++) {
        int type = obj_i[4 * k], flags = obj_i[4 * k + 1];
        __global const wide *rec = pyrt_record(obj_r, k);
        pyrt_local_ray lr = pyrt_object_ray(ow, dw, rec, type, flags, true);
        if (PYRT_HAS(PYRT_MESH) && type == PYRT_MESH) {
            PYRT_MESH_FACES(lr, k, true, r.t_min, r.t_max, false, true, {
                if (pyrt_t_in_window(pyrt_t, r.t_min, r.t_max)) {
                    vec3 n = pyrt_surface(ow, dw, triangle_face_normal(tri_r + (size_t)f * 9),
                                          k, PYRT_MESH, f, pyrt_t,
                                          v2(pyrt_u, pyrt_v), obj_i + 1, obj_r, &uv);
                    pyrt_list_put(first + count++, pyrt_t, k, tri_face[f], n, t_out, geom_out,
                                  prim_out, normal_out);
                }
            })
            continue;
        }
        pyrt_crossings c;
        pyrt_analytic_crossings(type, lr, rec + PYRT_PRM, flags, &c);
        for (int j = 0; j < PYRT_MAX_CROSSINGS; j++) {
            real tl = pyrt_slot_t(&c, j);
            int part = (int)pyrt_slot_part(&c, j);
            real t = pyrt_world_t(lr, tl);
            if (pyrt_t_in_window(t, r.t_min, r.t_max)) {
                vec3 n = pyrt_surface(ow, dw, v3_madd(lr.o, tl, lr.d), k, type, part, tl, none,
                                      obj_i + 1, obj_r, &uv);
                pyrt_list_put(first + count++, t, k, part, n, t_out, geom_out, prim_out,
                              normal_out);
            }
        }
    }
    /* insertion sort of this ray's slots by (t, geometry, part) */
    for (long a = first + 1; a < first + count; a++) {
        real t = t_out[a];
        int g = geom_out[a], p = prim_out[a];
        vec3 n = v3(normal_out[3 * a], normal_out[3 * a + 1], normal_out[3 * a + 2]);
        long b = a - 1;
        while (b >= first && (t_out[b] > t || (t_out[b] == t && (geom_out[b] > g ||
                                               (geom_out[b] == g && prim_out[b] > p))))) {
            vec3 nb = v3(normal_out[3 * b], normal_out[3 * b + 1], normal_out[3 * b + 2]);
            pyrt_list_put(b + 1, t_out[b], geom_out[b], prim_out[b], nb, t_out, geom_out,
                          prim_out, normal_out);
            b--;
        }
        pyrt_list_put(b + 1, t, g, p, n, t_out, geom_out, prim_out, normal_out);
    }
}
#endif
