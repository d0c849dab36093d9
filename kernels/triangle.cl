/* triangle.cl: POV-Ray `triangle { A, B, C }` and the faces of meshes (`mesh2`).
 *
 * Math: the watertight test of Woop, Benthin and Wald (JCGT 2013). The ray is permuted so
 * that its largest direction component is z, and sheared so that it runs along +z from the
 * origin; the triangle's vertices, taken relative to the ray origin, are sheared the same
 * way, and the 2-D edge functions U, V, W of the sheared vertices decide the hit. A shared
 * edge is computed from the same two vertices in both triangles, so its edge function has
 * exactly opposite signs there: rays through shared edges and vertices of a closed mesh never
 * slip through. An edge function that rounds to exactly 0 is recomputed in double where the
 * device has fp64 (the paper's fallback). ERRATA 5.2.7: t = ((A − O)·n)/(n·D) in the notes'
 * terms; here t = (U·Az + V·Bz + W·Cz) / (U + V + W).
 * Orientation (used everywhere): the geometric normal is (B − A) × (C − A), the ordinary cross
 * product, as trimesh's face normals. POV-Ray's is the opposite; its shading flips it toward
 * the ray anyway.
 * uv: barycentric (u, v) with P = (1 − u − v)·A + u·B + v·C. Part: the face index.
 */
#include "common/hit.h"

inline void triangle_axes(real3 d, int *kx, int *ky, int *kz)
{
    real3 ad = fabs(d);
    *kz = ad.x >= ad.y && ad.x >= ad.z ? 0 : (ad.y >= ad.z ? 1 : 2);
    *kx = (*kz + 1) % 3;
    *ky = (*kx + 1) % 3;
    if (pyrt_comp(d, *kz) < R(0.0)) {  /* keep the winding */
        int tmp = *kx;
        *kx = *ky;
        *ky = tmp;
    }
}

/* One ray against one triangle: true with t, u, v when it crosses (whatever the window). */
inline bool triangle_intersect(real3 o, real3 d, real3 a, real3 b, real3 c, real *t_out,
                               real *u_out, real *v_out)
{
    int kx, ky, kz;
    triangle_axes(d, &kx, &ky, &kz);
    real dz = pyrt_comp(d, kz);
    real sx = pyrt_comp(d, kx) / dz, sy = pyrt_comp(d, ky) / dz, sz = R(1.0) / dz;
    real3 pa = a - o, pb = b - o, pc = c - o;
    real az = pyrt_comp(pa, kz), bz = pyrt_comp(pb, kz), cz = pyrt_comp(pc, kz);
    real ax = pyrt_comp(pa, kx) - sx * az, ay = pyrt_comp(pa, ky) - sy * az;
    real bx = pyrt_comp(pb, kx) - sx * bz, by = pyrt_comp(pb, ky) - sy * bz;
    real cx = pyrt_comp(pc, kx) - sx * cz, cy = pyrt_comp(pc, ky) - sy * cz;
    real u = cx * by - cy * bx;
    real v = ax * cy - ay * cx;
    real w = bx * ay - by * ax;
#if PYRT_HAS_FP64 && !PYRT_REAL_DOUBLE
    if (u == R(0.0) || v == R(0.0) || w == R(0.0)) {
        u = (real)((wide)cx * (wide)by - (wide)cy * (wide)bx);
        v = (real)((wide)ax * (wide)cy - (wide)ay * (wide)cx);
        w = (real)((wide)bx * (wide)ay - (wide)by * (wide)ax);
    }
#endif
    if ((u < R(0.0) || v < R(0.0) || w < R(0.0)) && (u > R(0.0) || v > R(0.0) || w > R(0.0)))
        return false;
    real det = u + v + w;
    if (det == R(0.0))
        return false;
    real t = (u * (sz * az) + v * (sz * bz) + w * (sz * cz)) / det;
    *t_out = t;
    *u_out = v / det;
    *v_out = w / det;
    return isfinite(t);
}

inline real3 triangle_normal(real3 a, real3 b, real3 c) { return cross(b - a, c - a); }
