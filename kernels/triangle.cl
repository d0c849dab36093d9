/* triangle.cl: POV-Ray `triangle { A, B, C }` and the faces of meshes (`mesh2`).
 *
 * Math: the watertight test of Woop, Benthin and Wald (JCGT 2013). The ray is permuted so
 * that its largest direction component is z, and sheared so that it runs along +z from the
 * origin; the triangle's vertices, taken relative to the ray origin, are sheared the same
 * way, and the 2-D edge functions U, V, W of the sheared vertices decide the hit. A shared
 * edge is computed from the same two vertices in both triangles, so its edge function has
 * exactly opposite signs there: rays through shared edges and vertices of a closed mesh never
 * slip through. In the float32 build the edge functions are taken in double where the device
 * has fp64 (the paper's fallback, always). ERRATA 5.2.7: t = ((A − O)·n)/(n·D) in the notes'
 * terms; here t = (U·Az + V·Bz + W·Cz) / (U + V + W).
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

/* One ray against one triangle: t (NaN when it does not cross, whatever the window), and the
 * barycentric u, v. */
PYRT_FN realv triangle_intersect(vec3 o, vec3 d, vec3 a, vec3 b, vec3 c, realv *u_out,
                                 realv *v_out)
{
    idxv kx, ky, kz;
    triangle_axes(d, &kx, &ky, &kz);
    realv dz = v3_comp(d, kz);
    realv sx = v3_comp(d, kx) / dz, sy = v3_comp(d, ky) / dz, sz = R(1.0) / dz;
    vec3 pa = v3_sub(a, o), pb = v3_sub(b, o), pc = v3_sub(c, o);
    realv az = v3_comp(pa, kz), bz = v3_comp(pb, kz), cz = v3_comp(pc, kz);
    realv ax = v3_comp(pa, kx) - sx * az, ay = v3_comp(pa, ky) - sy * az;
    realv bx = v3_comp(pb, kx) - sx * bz, by = v3_comp(pb, ky) - sy * bz;
    realv cx = v3_comp(pc, kx) - sx * cz, cy = v3_comp(pc, ky) - sy * cz;
#if PYRT_WIDE_IS_WIDER
    /* the paper's double-precision fallback, taken always: the products are exact in double,
     * so an edge function is 0 only when it truly is, and its sign is right */
    realv u = pyrt_narrow(pyrt_widen(cx) * pyrt_widen(by) - pyrt_widen(cy) * pyrt_widen(bx));
    realv v = pyrt_narrow(pyrt_widen(ax) * pyrt_widen(cy) - pyrt_widen(ay) * pyrt_widen(cx));
    realv w = pyrt_narrow(pyrt_widen(bx) * pyrt_widen(ay) - pyrt_widen(by) * pyrt_widen(ax));
#else
    realv u = cx * by - cy * bx;
    realv v = ax * cy - ay * cx;
    realv w = bx * ay - by * ax;
#endif
    maskv outside = (u < R(0.0) || v < R(0.0) || w < R(0.0)) &&
                    (u > R(0.0) || v > R(0.0) || w > R(0.0));
    realv det = u + v + w;
    realv t = (u * (sz * az) + v * (sz * bz) + w * (sz * cz)) / det;
    *u_out = v / det;
    *v_out = w / det;
    return !outside && det != R(0.0) && pyrt_isfinite(t) ? t : (realv)NAN;
}

PYRT_FN vec3 triangle_normal(vec3 a, vec3 b, vec3 c)
{
    return v3_cross(v3_sub(b, a), v3_sub(c, a));
}
