/* distance.cl: the point of a scene's meshes nearest each query point (Scene.compute_closest_points,
 * compute_distance, compute_signed_distance; pyrt/distance.py). One point a work-item (built
 * with PYRT_LANES=1): a point query's walk depends on the point alone, so lanes would only
 * walk the union of their paths.
 *
 * Frames: each mesh's faces and BVH are stored in its object frame (pack.py); a point is taken
 * there by the object_from_world rows the ray kernels use (`ofw`), and each face's vertices are
 * taken back to the world by its inverse (`wfo`) before the distance is measured, so the answer
 * is the world distance under any affine transform. A node is skipped when `sigma` (the
 * smallest singular value of wfo's linear part) times its box's object-space distance is no
 * nearer than the best face so far: |A·x| ≥ σ_min·|x| makes that a lower bound of the world
 * distance to anything in the box. Where wfo is a similarity (σ_min = σ_max: identity,
 * rotations, uniform scales), faces are measured in the mesh's frame and the squared distance
 * scaled by σ², which spares three affine maps a face. Meshes are taken in turn, each skipped
 * when its world bounding sphere lies no nearer.
 */
#include "triangle.cl"

/* Squared distance from p to the box b (lo xyz, hi xyz); 0 inside. pyrt_max, not fmax, which
 * PoCL calls out of line (the same value here: a NaN point gives 0 both ways). */
PYRT_FN real distance_box2(__global const real *b, real px, real py, real pz)
{
    real dx = pyrt_max(pyrt_max(b[0] - px, px - b[3]), R(0.0));
    real dy = pyrt_max(pyrt_max(b[1] - py, py - b[4]), R(0.0));
    real dz = pyrt_max(pyrt_max(b[2] - pz, pz - b[5]), R(0.0));
    return dx * dx + dy * dy + dz * dz;
}

typedef struct {
    real x, y, z;
} distance_v3;

PYRT_FN distance_v3 dv3(real x, real y, real z)
{
    distance_v3 v = {x, y, z};
    return v;
}
PYRT_FN distance_v3 dv3_sub(distance_v3 a, distance_v3 b) { return dv3(a.x - b.x, a.y - b.y, a.z - b.z); }
PYRT_FN real dv3_dot(distance_v3 a, distance_v3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

/* The 3x4 affine map m (row-major, `wide` records) applied to p. */
PYRT_FN distance_v3 distance_affine(__global const wide *m, real px, real py, real pz)
{
    return dv3((real)(m[0] * px + m[1] * py + m[2] * pz + m[3]),
               (real)(m[4] * px + m[5] * py + m[6] * pz + m[7]),
               (real)(m[8] * px + m[9] * py + m[10] * pz + m[11]));
}

/* The barycentric (u, v) of the point of triangle abc nearest p, P = (1 − u − v)·a + u·b + v·c:
 * Ericson's Voronoi-region walk (Real-Time Collision Detection, §5.1.5), vertices first, then
 * edges, then the face. */
PYRT_FN void triangle_closest_uv(distance_v3 p, distance_v3 a, distance_v3 b, distance_v3 c,
                                 real *u, real *v)
{
    distance_v3 ab = dv3_sub(b, a), ac = dv3_sub(c, a), ap = dv3_sub(p, a);
    real d1 = dv3_dot(ab, ap), d2 = dv3_dot(ac, ap);
    if (d1 <= R(0.0) && d2 <= R(0.0)) { *u = R(0.0); *v = R(0.0); return; }          /* a */
    distance_v3 bp = dv3_sub(p, b);
    real d3 = dv3_dot(ab, bp), d4 = dv3_dot(ac, bp);
    if (d3 >= R(0.0) && d4 <= d3) { *u = R(1.0); *v = R(0.0); return; }             /* b */
    real vc = d1 * d4 - d3 * d2;
    if (vc <= R(0.0) && d1 >= R(0.0) && d3 <= R(0.0)) {                               /* ab */
        *u = d1 / (d1 - d3);
        *v = R(0.0);
        return;
    }
    distance_v3 cp = dv3_sub(p, c);
    real d5 = dv3_dot(ab, cp), d6 = dv3_dot(ac, cp);
    if (d6 >= R(0.0) && d5 <= d6) { *u = R(0.0); *v = R(1.0); return; }             /* c */
    real vb = d5 * d2 - d1 * d6;
    if (vb <= R(0.0) && d2 >= R(0.0) && d6 <= R(0.0)) {                               /* ac */
        *u = R(0.0);
        *v = d2 / (d2 - d6);
        return;
    }
    real va = d3 * d6 - d5 * d4;
    if (va <= R(0.0) && (d4 - d3) >= R(0.0) && (d5 - d6) >= R(0.0)) {                 /* bc */
        real w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        *u = R(1.0) - w;
        *v = w;
        return;
    }
    real denom = va + vb + vc;                                                         /* face */
    if (!(denom > R(0.0))) { /* a degenerate face not caught above: its nearest vertex */
        *u = R(0.0);
        *v = R(0.0);
        return;
    }
    *u = vb / denom;
    *v = vc / denom;
}

/* meshes: per mesh, its object id and BVH root; frames: per mesh 28 wide values, ofw (12),
 * wfo (12), world bounding sphere centre (3) and radius (< 0: none); sigma per mesh: σ_min
 * and whether wfo is a similarity (≠ 0).
 * Outputs per point: the nearest point (world, relative to the scene's shift, like `points`),
 * its squared distance, the object id, face index and barycentric uv (−1, inf where the
 * scene holds no mesh). */
__kernel void mesh_closest_points(__global const real *points, const int n,
                                  __global const int *meshes, __global const wide *frames,
                                  __global const real *sigma, const int n_mesh,
                                  __global const real *tri_r, __global const real *bvh,
                                  __global const int *tri_face, __global real *out_point,
                                  __global real *out_d2, __global int *out_geom,
                                  __global int *out_prim, __global real *out_uv)
{
    int i = get_global_id(0);
    if (i >= n)
        return;
    real qx = points[3 * i], qy = points[3 * i + 1], qz = points[3 * i + 2];
    distance_v3 q = dv3(qx, qy, qz);
    real best = INFINITY, bu = R(0.0), bv = R(0.0);
    distance_v3 bp = dv3(NAN, NAN, NAN);
    int bk = -1, bf = -1;
    for (int m = 0; m < n_mesh; m++) {
        __global const wide *fr = frames + 28 * (size_t)m;
        real radius = (real)fr[27];
        if (radius >= R(0.0)) {
            real cx = qx - (real)fr[24], cy = qy - (real)fr[25], cz = qz - (real)fr[26];
            real gap = pyrt_sqrt(cx * cx + cy * cy + cz * cz) - radius;
            if (gap > R(0.0) && gap * gap >= best)
                continue;
        }
        real s2 = sigma[2 * m] * sigma[2 * m];
        int similar = sigma[2 * m + 1] != R(0.0);
        distance_v3 pl = distance_affine(fr, qx, qy, qz); /* the point in the mesh's frame */
        int stack[PYRT_BVH_STACK];
        real stack_lb[PYRT_BVH_STACK];
        int sp = 0, cur = meshes[2 * m + 1];
        real cur_lb = s2 * distance_box2(pyrt_node(bvh, cur), pl.x, pl.y, pl.z);
        while (cur >= 0) {
            if (cur_lb < best) {
                __global const real *nd = pyrt_node(bvh, cur);
                int a = pyrt_node_child(nd, 0), b = pyrt_node_child(nd, 1);
                if (b <= 0) { /* a leaf: faces a .. a − b − 1 */
                    for (int f = a; f < a - b; f++) {
                        __global const real *t = tri_r + 9 * (size_t)f;
                        distance_v3 va, vb, vc, p = q;
                        if (similar) { /* measured in the mesh's frame, scaled by s2 */
                            va = dv3(t[0], t[1], t[2]);
                            vb = dv3(t[3], t[4], t[5]);
                            vc = dv3(t[6], t[7], t[8]);
                            p = pl;
                        } else {
                            va = distance_affine(fr + 12, t[0], t[1], t[2]);
                            vb = distance_affine(fr + 12, t[3], t[4], t[5]);
                            vc = distance_affine(fr + 12, t[6], t[7], t[8]);
                        }
                        real u, v;
                        triangle_closest_uv(p, va, vb, vc, &u, &v);
                        real w = R(1.0) - u - v;
                        distance_v3 x = dv3(w * va.x + u * vb.x + v * vc.x,
                                            w * va.y + u * vb.y + v * vc.y,
                                            w * va.z + u * vb.z + v * vc.z);
                        distance_v3 e = dv3_sub(x, p);
                        real d2 = (similar ? s2 : R(1.0)) * dv3_dot(e, e);
                        if (d2 < best) {
                            best = d2;
                            bp = similar ? distance_affine(fr + 12, x.x, x.y, x.z) : x;
                            bu = u;
                            bv = v;
                            bk = meshes[2 * m];
                            bf = tri_face[f];
                        }
                    }
                } else { /* the nearer child next, the other kept with its bound */
                    real la = s2 * distance_box2(pyrt_node(bvh, a), pl.x, pl.y, pl.z);
                    real lb = s2 * distance_box2(pyrt_node(bvh, b), pl.x, pl.y, pl.z);
                    int near = la <= lb ? a : b, far = la <= lb ? b : a;
                    real near_lb = pyrt_min(la, lb), far_lb = pyrt_max(la, lb);
                    /* at most one entry a level: pack refuses trees deeper than the stack */
                    if (far_lb < best && sp < PYRT_BVH_STACK) {
                        stack[sp] = far;
                        stack_lb[sp++] = far_lb;
                    }
                    cur = near;
                    cur_lb = near_lb;
                    continue;
                }
            }
            cur = -1;
            while (sp > 0) {
                sp--;
                if (stack_lb[sp] < best) {
                    cur = stack[sp];
                    cur_lb = stack_lb[sp];
                    break;
                }
            }
        }
    }
    out_point[3 * i] = bp.x;
    out_point[3 * i + 1] = bp.y;
    out_point[3 * i + 2] = bp.z;
    out_d2[i] = best;
    out_geom[i] = bk;
    out_prim[i] = bf;
    out_uv[2 * i] = bu;
    out_uv[2 * i + 1] = bv;
}
