/* shade.cl: POV-Ray 3.7's classic lighting for the hits of one generation of rays
 * (povray-semantics §4; pyrt/render.py has the formulas and the tolerances).
 *
 * Two passes around the shadow query, both over the hit rays idx[0..m):
 *   shade_shadow_rays  one ray per (hit, light) from P towards the light, unit direction,
 *                      t window (1e-3, dist − 1e-3); an empty window (tmax = 0) where the
 *                      light is behind the surface (N·L < 1e-10) or casts no shadows
 *   shade_hits         ambient + emission + every light not occluded (diffuse with
 *                      brilliance, phong, specular) and the shading normal, written at ray
 *                      i = idx[k] of the full-size outputs (misses keep what the host put
 *                      there); the mirror ray and its weight at k (weight 0 where none is
 *                      traced: no reflection, or below adc_bailout)
 * Shadow rays are stored light-major (ray l·m + k), so that lanes stay coherent.
 * Geometry (P, L, the mirror ray) is computed in `real`; colours in float, as POV-Ray does.
 * Colours and weights are float32 whatever the precision of the rays.
 *
 * Records: a material is M_STRIDE floats per geometry id; a light is 3 real (position) and
 * L_STRIDE floats (colour, fade_distance, fade_power, shadowless).
 */
#include "common/real.h"

#define M_PIGMENT 0
#define M_AMBIENT 3
#define M_EMISSION 6
#define M_REFLECTION 9
#define M_DIFFUSE 12
#define M_BRILLIANCE 13
#define M_PHONG 14
#define M_PHONG_SIZE 15
#define M_SPECULAR 16
#define M_INV_ROUGHNESS 17
#define M_MAX_REFLECTION 18
#define M_STRIDE 19

#define L_COLOUR 0
#define L_FADE_DISTANCE 3
#define L_FADE_POWER 4
#define L_SHADOWLESS 5
#define L_STRIDE 6

#define SHADOW_TOLERANCE R(1e-3)
#define DARK_NL R(1e-10)

typedef struct {
    real px, py, pz; /* hit point */
    real nx, ny, nz; /* unit normal facing the ray */
    real dx, dy, dz; /* ray direction, unit */
} surface_point;

PYRT_FN surface_point surface_at(__global const real *rays, __global const real *t,
                                 __global const real *normal, int i)
{
    surface_point s;
    __global const real *r = rays + 6 * (size_t)i;
    real len = sqrt(r[3] * r[3] + r[4] * r[4] + r[5] * r[5]);
    s.dx = r[3] / len;
    s.dy = r[4] / len;
    s.dz = r[5] / len;
    real ti = t[i];
    s.px = r[0] + ti * r[3];
    s.py = r[1] + ti * r[4];
    s.pz = r[2] + ti * r[5];
    __global const real *n = normal + 3 * (size_t)i;
    real sign = (n[0] * s.dx + n[1] * s.dy + n[2] * s.dz > R(0.0)) ? R(-1.0) : R(1.0);
    s.nx = sign * n[0];
    s.ny = sign * n[1];
    s.nz = sign * n[2];
    return s;
}

/* The unit direction from the hit point to a light, and the distance. */
PYRT_FN real to_light(const surface_point *s, __global const real *pos, real *lx, real *ly,
                      real *lz)
{
    real x = pos[0] - s->px, y = pos[1] - s->py, z = pos[2] - s->pz;
    real dist = sqrt(x * x + y * y + z * z);
    *lx = x / dist;
    *ly = y / dist;
    *lz = z / dist;
    return dist;
}

__kernel void shade_shadow_rays(__global const real *rays, __global const int *idx,
                                __global const real *t, __global const real *normal,
                                const ulong m, __global const real *light_pos,
                                __global const colour_t *light_par, const int n_lights,
                                __global real *shadow_rays, __global real *shadow_tmax)
{
    size_t k = get_global_id(0);
    if (k >= m)
        return;
    surface_point s = surface_at(rays, t, normal, idx[k]);
    for (int l = 0; l < n_lights; ++l) {
        real lx, ly, lz;
        real dist = to_light(&s, light_pos + 3 * l, &lx, &ly, &lz);
        real nl = s.nx * lx + s.ny * ly + s.nz * lz;
        size_t o = (size_t)l * m + k; /* light-major: lanes of one light stay coherent */
        __global real *sr = shadow_rays + 6 * o;
        sr[0] = s.px;
        sr[1] = s.py;
        sr[2] = s.pz;
        sr[3] = lx;
        sr[4] = ly;
        sr[5] = lz;
        int casts = light_par[L_STRIDE * l + L_SHADOWLESS] == 0.0f;
        shadow_tmax[o] = (casts && nl >= DARK_NL) ? dist - SHADOW_TOLERANCE : R(0.0);
    }
}

__kernel void shade_hits(__global const real *rays, __global const int *idx,
                         __global const real *t, __global const real *normal,
                         __global const int *geom, const ulong m,
                         __global const colour_t *materials, __global const real *light_pos,
                         __global const colour_t *light_par, const int n_lights,
                         __global const uchar *occluded, __global const colour_t *ambient_light,
                         __global const colour_t *weight_in, const int may_reflect,
                         const colour_t adc_bailout, __global colour_t *colour,
                         __global colour_t *shading_normal, __global real *mirror_rays,
                         __global colour_t *mirror_weight)
{
    size_t k = get_global_id(0);
    if (k >= m)
        return;
    int i = idx[k];
    surface_point s = surface_at(rays, t, normal, i);
    __global const colour_t *mt = materials + M_STRIDE * geom[i];
    colour_t cr = mt[M_PIGMENT], cg = mt[M_PIGMENT + 1], cb = mt[M_PIGMENT + 2];
    colour_t r = cr * (mt[M_AMBIENT] * ambient_light[0]) + cr * mt[M_EMISSION];
    colour_t g = cg * (mt[M_AMBIENT + 1] * ambient_light[1]) + cg * mt[M_EMISSION + 1];
    colour_t b = cb * (mt[M_AMBIENT + 2] * ambient_light[2]) + cb * mt[M_EMISSION + 2];
    /* the mirror direction R = D − 2(D·N)N: phong's lobe and the reflected ray */
    real dn = s.dx * s.nx + s.dy * s.ny + s.dz * s.nz;
    real rx = s.dx - R(2.0) * dn * s.nx, ry = s.dy - R(2.0) * dn * s.ny,
         rz = s.dz - R(2.0) * dn * s.nz;
    for (int l = 0; l < n_lights; ++l) {
        real lx, ly, lz;
        real dist = to_light(&s, light_pos + 3 * l, &lx, &ly, &lz);
        colour_t nl = (colour_t)(s.nx * lx + s.ny * ly + s.nz * lz);
        if (nl < (colour_t)DARK_NL || occluded[(size_t)l * m + k])
            continue;
        __global const colour_t *lp = light_par + L_STRIDE * l;
        colour_t fade = 1.0f;
        if (lp[L_FADE_POWER] > 0.0f && fabs(lp[L_FADE_DISTANCE]) > 1e-10f)
            fade = 2.0f / (1.0f + pow((colour_t)dist / lp[L_FADE_DISTANCE], lp[L_FADE_POWER]));
        colour_t lr = lp[L_COLOUR] * fade, lg = lp[L_COLOUR + 1] * fade,
              lb = lp[L_COLOUR + 2] * fade;
        colour_t brilliance = mt[M_BRILLIANCE];
        colour_t diffuse = mt[M_DIFFUSE] * (brilliance == 1.0f ? nl : pow(nl, brilliance));
        r += diffuse * cr * lr;
        g += diffuse * cg * lg;
        b += diffuse * cb * lb;
        if (lp[L_SHADOWLESS] != 0.0f)
            continue; /* fill lights give no highlights */
        colour_t highlight = 0.0f;
        colour_t cos_r = (colour_t)(rx * lx + ry * ly + rz * lz);
        if (mt[M_PHONG] > 0.0f && cos_r > 0.0f)
            highlight += mt[M_PHONG] * pow(cos_r, mt[M_PHONG_SIZE]);
        colour_t hx = (colour_t)(lx - s.dx) * 0.5f, hy = (colour_t)(ly - s.dy) * 0.5f,
              hz = (colour_t)(lz - s.dz) * 0.5f;
        colour_t h_len = sqrt(hx * hx + hy * hy + hz * hz);
        colour_t cos_h = (hx * (colour_t)s.nx + hy * (colour_t)s.ny + hz * (colour_t)s.nz) / h_len;
        if (mt[M_SPECULAR] > 0.0f && cos_h > 0.0f)
            highlight += mt[M_SPECULAR] * pow(cos_h, mt[M_INV_ROUGHNESS]);
        r += highlight * lr;
        g += highlight * lg;
        b += highlight * lb;
    }
    colour[3 * (size_t)i] = r;
    colour[3 * (size_t)i + 1] = g;
    colour[3 * (size_t)i + 2] = b;
    shading_normal[3 * (size_t)i] = (colour_t)s.nx;
    shading_normal[3 * (size_t)i + 1] = (colour_t)s.ny;
    shading_normal[3 * (size_t)i + 2] = (colour_t)s.nz;
    real rlen = sqrt(rx * rx + ry * ry + rz * rz);
    __global real *mr = mirror_rays + 6 * k;
    mr[0] = s.px;
    mr[1] = s.py;
    mr[2] = s.pz;
    mr[3] = rx / rlen;
    mr[4] = ry / rlen;
    mr[5] = rz / rlen;
    colour_t w = weight_in[i] * mt[M_MAX_REFLECTION];
    mirror_weight[k] = (may_reflect && mt[M_MAX_REFLECTION] > 0.0f && w >= adc_bailout) ? w
                                                                                        : 0.0f;
}
