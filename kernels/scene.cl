/* scene.cl: every object of a scene intersected in one launch (a BVH comes later).
 *
 * Four epilogs share each primitive's one crossing routine: closest hit, any hit (early
 * exit), count of crossings, and the list of crossings. A crossing counts when
 * t_min < t < t_max (open window, NaN never counts).
 *
 * Buffers (n rays, m objects; reals are float or double by PYRT_REAL_DOUBLE):
 *   ray_o, ray_d      reals; ray i's origin is the 3 reals at 3·(i·o_stride + o_offset), its
 *                     direction likewise (stride 0 broadcasts one vector to every ray; an
 *                     (N, 6) ray array is read with stride 2 and offsets 0 and 1)
 *   t_min, t_max      reals at i·tmin_stride, i·tmax_stride (stride 0: one scalar)
 *   obj_i             (m, 4) int: type, flags, first face, face count
 *   obj_r             (m, PYRT_OBJ_REALS): object_from_world (12), then the shape's parameters
 *   verts, faces      mesh vertices (V, 3) reals, faces (F, 3) int (global vertex indices)
 * A ray with a NaN or Inf component or a zero direction misses everything.
 */
#include "sphere.cl"
#include "plane.cl"
#include "box.cl"
#include "cylinder.cl"
#include "cone.cl"
#include "disc.cl"
#include "triangle.cl"

#define PYRT_SPHERE 0
#define PYRT_PLANE 1
#define PYRT_BOX 2
#define PYRT_CYLINDER 3
#define PYRT_CONE 4
#define PYRT_DISC 5
#define PYRT_MESH 6

#define PYRT_FLAG_TRANSFORM 1
#define PYRT_FLAG_OPEN 2

#define PYRT_OBJ_REALS 28
#define PYRT_XFORM_REALS 12

#define PYRT_SCENE_ARGS                                                                     \
    __global const real *ray_o, const uint o_stride, const uint o_offset,                   \
    __global const real *ray_d, const uint d_stride, const uint d_offset,                   \
    __global const real *t_min_buf, const uint tmin_stride,                                  \
    __global const real *t_max_buf, const uint tmax_stride,                                  \
    __global const int *obj_i, __global const real *obj_r, const int n_obj,                  \
    __global const real *verts, __global const int *faces, const ulong n_rays

inline pyrt_ray pyrt_load_ray(size_t i, __global const real *ray_o, uint o_stride,
                              uint o_offset, __global const real *ray_d, uint d_stride,
                              uint d_offset, __global const real *t_min_buf, uint tmin_stride,
                              __global const real *t_max_buf, uint tmax_stride)
{
    return pyrt_ray_make(vload3(i * o_stride + o_offset, ray_o),
                         vload3(i * d_stride + d_offset, ray_d), t_min_buf[i * tmin_stride],
                         t_max_buf[i * tmax_stride]);
}

#define PYRT_LOAD_RAY(i)                                                                   \
    pyrt_load_ray((i), ray_o, o_stride, o_offset, ray_d, d_stride, d_offset, t_min_buf,     \
                  tmin_stride, t_max_buf, tmax_stride)

/* The ray in the object's own space (t is unchanged by an affine map). */
inline void pyrt_object_ray(int flags, __global const real *rec, pyrt_ray r, real3 *o, real3 *d)
{
    if (flags & PYRT_FLAG_TRANSFORM) {
        *o = pyrt_xform_point(rec, r.o);
        *d = pyrt_xform_dir(rec, r.d);
    } else {
        *o = r.o;
        *d = r.d;
    }
}

inline void pyrt_analytic_crossings(int type, int flags, real3 o, real3 d,
                                    __global const real *prm, pyrt_crossings *c)
{
    bool open = (flags & PYRT_FLAG_OPEN) != 0;
    switch (type) {
    case PYRT_SPHERE: sphere_crossings(o, d, prm, c); break;
    case PYRT_PLANE: plane_crossings(o, d, prm, c); break;
    case PYRT_BOX: box_crossings(o, d, prm, c); break;
    case PYRT_CYLINDER: cylinder_crossings(o, d, prm, open, c); break;
    case PYRT_CONE: cone_crossings(o, d, prm, open, c); break;
    case PYRT_DISC: disc_crossings(o, d, prm, c); break;
    default: break;
    }
}

inline real3 pyrt_analytic_normal(int type, real3 p, int part, __global const real *prm)
{
    switch (type) {
    case PYRT_SPHERE: return sphere_normal(p, part, prm);
    case PYRT_PLANE: return plane_normal(p, part, prm);
    case PYRT_BOX: return box_normal(p, part, prm);
    case PYRT_CYLINDER: return cylinder_normal(p, part, prm);
    case PYRT_CONE: return cone_normal(p, part, prm);
    default: return disc_normal(p, part, prm);
    }
}

inline real2 pyrt_analytic_uv(int type, real3 p, int part, __global const real *prm)
{
    switch (type) {
    case PYRT_SPHERE: return sphere_uv(p, part, prm);
    case PYRT_PLANE: return plane_uv(p, part, prm);
    case PYRT_BOX: return box_uv(p, part, prm);
    case PYRT_CYLINDER: return cylinder_uv(p, part, prm);
    case PYRT_CONE: return cone_uv(p, part, prm);
    default: return disc_uv(p, part, prm);
    }
}

inline void pyrt_face(__global const real *verts, __global const int *faces, int f, real3 *a,
                      real3 *b, real3 *c)
{
    int3 idx = vload3(f, faces);
    *a = vload3(idx.x, verts);
    *b = vload3(idx.y, verts);
    *c = vload3(idx.z, verts);
}

/* World-space unit normal (and uv) of object k's part at parameter t along the ray. */
inline real3 pyrt_surface(pyrt_ray r, int k, int part, real t, real2 bary,
                          __global const int *obj_i, __global const real *obj_r,
                          __global const real *verts, __global const int *faces, real2 *uv)
{
    int4 info = vload4(k, obj_i);
    __global const real *rec = obj_r + (size_t)k * PYRT_OBJ_REALS;
    real3 n;
    if (info.x == PYRT_MESH) {
        real3 a, b, c;
        pyrt_face(verts, faces, part, &a, &b, &c);
        n = triangle_normal(a, b, c);
        *uv = bary;
    } else {
        real3 o, d;
        pyrt_object_ray(info.y, rec, r, &o, &d);
        real3 p = o + t * d;
        __global const real *prm = rec + PYRT_XFORM_REALS;
        n = pyrt_analytic_normal(info.x, p, part, prm);
        *uv = pyrt_analytic_uv(info.x, p, part, prm);
    }
    if (info.y & PYRT_FLAG_TRANSFORM)
        n = pyrt_xform_normal_to_world(rec, n);
    return normalize(n);
}

/* ---- closest hit ------------------------------------------------------------------------ */
/* Outputs: t (n) real, INFINITY on a miss; geom (n) int, −1; prim (n) int, −1; uv (n, 2) real;
 * normal (n, 3) real, world space, unit, outward (not flipped toward the ray); 0 on a miss. */
__kernel void scene_closest_hit(PYRT_SCENE_ARGS, __global real *t_out, __global int *geom_out,
                                __global int *prim_out, __global real *uv_out,
                                __global real *normal_out)
{
    size_t i = get_global_id(0);
    if (i >= n_rays)
        return;
    pyrt_ray r = PYRT_LOAD_RAY(i);
    real best_t = INFINITY;
    int best_k = -1, best_part = -1;
    real2 best_bary = (real2)(R(0.0), R(0.0));
    if (pyrt_ray_valid(r)) {
        real limit = r.t_max;
        for (int k = 0; k < n_obj; k++) {
            int4 info = vload4(k, obj_i);
            __global const real *rec = obj_r + (size_t)k * PYRT_OBJ_REALS;
            real3 o, d;
            pyrt_object_ray(info.y, rec, r, &o, &d);
            if (info.x == PYRT_MESH) {
                for (int f = info.z; f < info.z + info.w; f++) {
                    real3 a, b, c;
                    real t, u, v;
                    pyrt_face(verts, faces, f, &a, &b, &c);
                    if (triangle_intersect(o, d, a, b, c, &t, &u, &v) &&
                        pyrt_t_in_window(t, r.t_min, limit)) {
                        limit = t;
                        best_k = k;
                        best_part = f;
                        best_bary = (real2)(u, v);
                    }
                }
            } else {
                pyrt_crossings c;
                pyrt_crossings_clear(&c);
                pyrt_analytic_crossings(info.x, info.y, o, d, rec + PYRT_XFORM_REALS, &c);
                for (int j = 0; j < c.n; j++) {
                    if (pyrt_t_in_window(c.t[j], r.t_min, limit)) {
                        limit = c.t[j];
                        best_k = k;
                        best_part = c.part[j];
                    }
                }
            }
        }
        if (best_k >= 0)
            best_t = limit;
    }
    real2 uv = (real2)(R(0.0), R(0.0));
    real3 n = (real3)(R(0.0), R(0.0), R(0.0));
    int prim = best_part;
    if (best_k >= 0) {
        n = pyrt_surface(r, best_k, best_part, best_t, best_bary, obj_i, obj_r, verts, faces, &uv);
        if (vload4(best_k, obj_i).x == PYRT_MESH)
            prim = best_part - vload4(best_k, obj_i).z;
    }
    t_out[i] = best_t;
    geom_out[i] = best_k;
    prim_out[i] = prim;
    vstore2(uv, i, uv_out);
    vstore3(n, i, normal_out);
}

/* ---- any hit -------------------------------------------------------------------------- */
/* Output: occluded (n) uchar, 1 when any crossing lies in the window (the loop stops there). */
__kernel void scene_any_hit(PYRT_SCENE_ARGS, __global uchar *occluded_out)
{
    size_t i = get_global_id(0);
    if (i >= n_rays)
        return;
    pyrt_ray r = PYRT_LOAD_RAY(i);
    uchar hit = 0;
    if (pyrt_ray_valid(r)) {
        for (int k = 0; k < n_obj && !hit; k++) {
            int4 info = vload4(k, obj_i);
            __global const real *rec = obj_r + (size_t)k * PYRT_OBJ_REALS;
            real3 o, d;
            pyrt_object_ray(info.y, rec, r, &o, &d);
            if (info.x == PYRT_MESH) {
                for (int f = info.z; f < info.z + info.w && !hit; f++) {
                    real3 a, b, c;
                    real t, u, v;
                    pyrt_face(verts, faces, f, &a, &b, &c);
                    hit = triangle_intersect(o, d, a, b, c, &t, &u, &v) &&
                          pyrt_t_in_window(t, r.t_min, r.t_max);
                }
            } else {
                pyrt_crossings c;
                pyrt_crossings_clear(&c);
                pyrt_analytic_crossings(info.x, info.y, o, d, rec + PYRT_XFORM_REALS, &c);
                for (int j = 0; j < c.n && !hit; j++)
                    hit = pyrt_t_in_window(c.t[j], r.t_min, r.t_max);
            }
        }
    }
    occluded_out[i] = hit;
}

/* ---- all crossings: count, then list ---------------------------------------------------- */
/* With write = false only the count is produced; with write = true the crossings go to the
 * CSR slots starting at offsets[i] (from a scan of the counts), sorted by t. */
inline int pyrt_all_crossings(pyrt_ray r, __global const int *obj_i, __global const real *obj_r,
                              int n_obj, __global const real *verts, __global const int *faces,
                              bool write, long first, __global real *t_out,
                              __global int *geom_out, __global int *prim_out,
                              __global real *normal_out)
{
    int count = 0;
    if (!pyrt_ray_valid(r))
        return 0;
    for (int k = 0; k < n_obj; k++) {
        int4 info = vload4(k, obj_i);
        __global const real *rec = obj_r + (size_t)k * PYRT_OBJ_REALS;
        real3 o, d;
        pyrt_object_ray(info.y, rec, r, &o, &d);
        if (info.x == PYRT_MESH) {
            for (int f = info.z; f < info.z + info.w; f++) {
                real3 a, b, c;
                real t, u, v;
                pyrt_face(verts, faces, f, &a, &b, &c);
                if (triangle_intersect(o, d, a, b, c, &t, &u, &v) &&
                    pyrt_t_in_window(t, r.t_min, r.t_max)) {
                    if (write) {
                        long s = first + count;
                        real2 uv;
                        real3 n = pyrt_surface(r, k, f, t, (real2)(u, v), obj_i, obj_r, verts,
                                               faces, &uv);
                        t_out[s] = t;
                        geom_out[s] = k;
                        prim_out[s] = f - info.z;
                        vstore3(n, s, normal_out);
                    }
                    count++;
                }
            }
        } else {
            pyrt_crossings c;
            pyrt_crossings_clear(&c);
            pyrt_analytic_crossings(info.x, info.y, o, d, rec + PYRT_XFORM_REALS, &c);
            for (int j = 0; j < c.n; j++) {
                if (pyrt_t_in_window(c.t[j], r.t_min, r.t_max)) {
                    if (write) {
                        long s = first + count;
                        real2 uv;
                        real3 n = pyrt_surface(r, k, c.part[j], c.t[j], (real2)(R(0.0), R(0.0)),
                                               obj_i, obj_r, verts, faces, &uv);
                        t_out[s] = c.t[j];
                        geom_out[s] = k;
                        prim_out[s] = c.part[j];
                        vstore3(n, s, normal_out);
                    }
                    count++;
                }
            }
        }
    }
    if (write) {
        /* insertion sort of this ray's slots by (t, geometry, part): deterministic order */
        for (long a = first + 1; a < first + count; a++) {
            real t = t_out[a];
            int g = geom_out[a], p = prim_out[a];
            real3 n = vload3(a, normal_out);
            long b = a - 1;
            while (b >= first && (t_out[b] > t || (t_out[b] == t && (geom_out[b] > g ||
                                                   (geom_out[b] == g && prim_out[b] > p))))) {
                t_out[b + 1] = t_out[b];
                geom_out[b + 1] = geom_out[b];
                prim_out[b + 1] = prim_out[b];
                vstore3(vload3(b, normal_out), b + 1, normal_out);
                b--;
            }
            t_out[b + 1] = t;
            geom_out[b + 1] = g;
            prim_out[b + 1] = p;
            vstore3(n, b + 1, normal_out);
        }
    }
    return count;
}

/* Output: count (n) int, the crossings in the window. */
__kernel void scene_count(PYRT_SCENE_ARGS, __global int *count_out)
{
    size_t i = get_global_id(0);
    if (i >= n_rays)
        return;
    count_out[i] = pyrt_all_crossings(PYRT_LOAD_RAY(i), obj_i, obj_r, n_obj, verts, faces, false,
                                      0, 0, 0, 0, 0);
}

/* Outputs at offsets[i] .. offsets[i] + count − 1: t, geometry id, part, world normal. */
__kernel void scene_list(PYRT_SCENE_ARGS, __global const long *offsets, __global real *t_out,
                         __global int *geom_out, __global int *prim_out,
                         __global real *normal_out)
{
    size_t i = get_global_id(0);
    if (i >= n_rays)
        return;
    pyrt_all_crossings(PYRT_LOAD_RAY(i), obj_i, obj_r, n_obj, verts, faces, true, offsets[i],
                       t_out, geom_out, prim_out, normal_out);
}
