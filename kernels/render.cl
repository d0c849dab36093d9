/* render.cl: a whole image block traced in one launch: camera rays, closest hits, shadow rays,
 * POV-Ray 3.7's classic shading and mirror reflections (povray-semantics §2 and §4;
 * pyrt/renderer.py has the formulas and the tolerances).
 *
 * Each work-item carries PYRT_LANES pixels (4x4 tiles of the image when tile_w > 0, see
 * scene.cl) through every generation of its rays, so nothing goes back to the host between
 * the closest hit, the shadow queries and the reflected rays:
 *   camera ray      made in `wide` (POV-Ray's pixel centres, camera.cl has the formulas),
 *                   closest hit with t > 1e-4 (MIN_ISECT_DEPTH)
 *   per light       a shadow ray from P towards the light, unit direction, t in
 *                   (1e-3, dist − 1e-3), through the any-hit walk over the objects that cast
 *                   shadows; none where N·L < 1e-10 or the light is shadowless
 *   shading         ambient·ambient_light + emission, then every light not occluded: diffuse
 *                   with brilliance, phong on the mirror direction, specular on the half vector
 *   reflection      colour += throughput·(what the mirror ray sees), throughput ·= the object's
 *                   reflection colour, while the level < max_trace_level and the weight
 *                   (product of the max reflection components) ≥ adc_bailout
 * N is the geometric normal flipped to face the ray; a ray that misses adds the background.
 * Colours are computed in `real` (float32 in float32 builds, as POV-Ray's colours).
 *
 * Records: a material is M_STRIDE floats per geometry id; a light is 3 real (position) and
 * L_STRIDE floats (colour, fade_distance, fade_power, shadowless); `shading` holds
 * ambient_light (3), background (3) and adc_bailout (1).
 */
#define PYRT_NO_SCENE_KERNELS
#include "scene.cl"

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

#define S_AMBIENT_LIGHT 0
#define S_BACKGROUND 3
#define S_ADC_BAILOUT 6

#define MIN_ISECT_DEPTH R(1e-4)
#define SHADOW_TOLERANCE R(1e-3)
#define DARK_NL R(1e-10)

typedef struct {
    realv r, g, b;
} rgbv;

PYRT_FN rgbv rgb(realv r, realv g, realv b)
{
    rgbv c;
    c.r = r;
    c.g = g;
    c.b = b;
    return c;
}

/* sum + a·b in the lanes of `where` */
PYRT_FN rgbv rgb_add_product(rgbv sum, maskv where, rgbv a, rgbv b)
{
    realv zero = (realv)R(0.0);
    return rgb(sum.r + (where ? a.r * b.r : zero), sum.g + (where ? a.g * b.g : zero),
               sum.b + (where ? a.b * b.b : zero));
}

/* Field `field` of each lane's material (lanes on one object: one load). */
PYRT_FN realv material_field(__global const colour_t *materials, idxv offset, int uniform,
                             int field)
{
    if (uniform >= 0)
        return (realv)(real)materials[uniform + field];
#if PYRT_LANES == 1
    return (real)materials[offset + field];
#else
    realv v;
    PYRT_FOR_LANES(l) v[l] = (real)materials[offset[l] + field];
    return v;
#endif
}

PYRT_FN rgbv material_rgb(__global const colour_t *materials, idxv offset, int uniform, int field)
{
    return rgb(material_field(materials, offset, uniform, field),
               material_field(materials, offset, uniform, field + 1),
               material_field(materials, offset, uniform, field + 2));
}

/* How many lanes of m are true. */
PYRT_FN int lanes_set(maskv m)
{
#if PYRT_LANES == 1
    return m != 0;
#else
    int n = 0;
    PYRT_FOR_LANES(l) n += m[l] != 0;
    return n;
#endif
}

/* x^y for the lanes of `where` (x > 0 there); others get 0. As 2^(y·log2 x): relative error
 * about |ln x^y|·eps, a few ulps wherever x^y is visible, at half the cost of pow (measured
 * +5 % on the showcase render). */
PYRT_FN realv power_where(maskv where, realv x, realv y)
{
    if (!pyrt_any(where))
        return (realv)R(0.0);
    return where ? exp2(y * log2(where ? x : (realv)R(1.0))) : (realv)R(0.0);
}

/* The object that rays leaving every lane's hit point on the lit side (shadow rays: N·L > 0
 * with N facing the incoming ray) or along the mirror direction cannot meet again, or −1: the
 * lanes' one object k (lanes that missed carry a hit lane's k), when it is planar (a ray from
 * a plane's point never returns to it), or convex and closed with every hit lane on its outer
 * side (`back`: the incoming ray met it from inside). Leaving it out of those rays' walks
 * changes no result: its only crossing along them is the start point, below the windows'
 * t_min. */
PYRT_FN int pyrt_cannot_meet_again(idxv k, maskv back, __global const int *obj_i)
{
    int k_max = (int)pyrt_reduce_max(k);
    if ((int)pyrt_reduce_min(k) != k_max)
        return -1;
    int type = obj_i[4 * k_max], flags = obj_i[4 * k_max + 1];
    if (type == PYRT_PLANE || type == PYRT_DISC)
        return k_max;
    bool convex = type == PYRT_SPHERE || type == PYRT_BOX ||
                  ((type == PYRT_CYLINDER || type == PYRT_CONE) && (flags & PYRT_FLAG_OPEN) == 0);
    return convex && !pyrt_any(back) ? k_max : -1;
}

/* Each lane's pixel: its index in the block (pyrt_lane_ray: 4x4 tiles when tile_w > 0, whose
 * blocks are whole rows with tile_w = width) and its column and row in the image, with the
 * integer divisions done once per work-item (one per lane was the largest cost of an empty
 * scene). */
PYRT_FN void lane_pixels(size_t w, uint tile_w, ulong first_pixel, uint width, idxv *index,
                         idxv *col, idxv *row)
{
    size_t i0 = pyrt_lane_ray(w, 0, tile_w);
    ulong p = first_pixel + i0;
    idxv c = (idxv)(p % width), r = (idxv)(p / width);
#if PYRT_LANES == 1
    *index = (idxv)i0;
#else
    idxv lane, offset;
    PYRT_FOR_LANES(l) {
        lane[l] = l;
        offset[l] = (PYRT_MASK_T)pyrt_lane_offset(l, tile_w);
    }
    *index = (idxv)i0 + offset;
    if (tile_w != 0) {
        c += lane % 4;
        r += lane / 4;
    } else { /* consecutive pixels, wrapping into the next rows */
        c += lane;
        for (maskv wrap = c >= (idxv)width; pyrt_any(wrap); wrap = c >= (idxv)width) {
            c = wrap ? c - (idxv)width : c;
            r = wrap ? r + 1 : r;
        }
    }
#endif
    *col = c;
    *row = r;
}

#if PYRT_LANES == 1
#define PYRT_INDEX_TO_WIDE(v) ((widev)(v))
#else
#define PYRT_INDEX_TO_WIDE(v) __builtin_convertvector((v), widev)
#endif

/* w turned by `angle` about axis a (any length): POV-Ray's axis rotation (camera.cl). */
PYRT_FN wvec3 camera_turn(wvec3 a, widev angle, wvec3 w)
{
    a = w3_scale(a, (wide)1.0 / pyrt_sqrt_w(w3_dot(a, a)));
    widev c = cos(angle), s = sin(angle);
    wvec3 t = w3_madd(w3_scale(w, c), ((wide)1.0 - c) * w3_dot(a, w), a);
    return w3_madd(t, s, w3_cross(a, w));
}

/* POV-Ray's primary ray through each lane's pixel centre, in `wide`, unit direction;
 * projection 0 perspective, 1 orthographic, 2 spherical (kernels/camera.cl). */
PYRT_FN void camera_ray(idxv col, idxv row, __global const wide *frame, int projection,
                        uint width, uint height, wvec3 *ow, wvec3 *dw)
{
    widev x0 = (PYRT_INDEX_TO_WIDE(col) + (wide)0.5) / (wide)width - (wide)0.5;
    widev y0 = (wide)0.5 - (PYRT_INDEX_TO_WIDE(row) + (wide)0.5) / (wide)height;
    wvec3 loc = w3_rec(frame), dir = w3_rec(frame + 3);
    wvec3 right = w3_rec(frame + 6), up = w3_rec(frame + 9);
    wvec3 side = w3_madd(w3_scale(right, x0), y0, up);
    *ow = loc;
    *dw = dir;
    if (projection == 2)
        *dw = camera_turn(up, x0 * frame[12], camera_turn(right, -y0 * frame[13], dir));
    else if (projection == 1)
        *ow = w3(loc.x + side.x, loc.y + side.y, loc.z + side.z);
    else
        *dw = w3(dir.x + side.x, dir.y + side.y, dir.z + side.z);
    *dw = w3_scale(*dw, (wide)1.0 / pyrt_sqrt_w(w3_dot(*dw, *dw)));
}

/* Outputs, `count` pixels from first_pixel (n_rays = count): beauty (n, 3), alpha (n),
 * distance (n, inf on background), normal (n, 3, the shading normal, 0 on background) in real;
 * geom and prim (n) int, −1 on background (distance, normal, geom and prim may be null: not
 * written); ray_counts (work-items, 2) int: the shadow rays
 * with a non-empty window and the reflected rays each work-item traced. */
__kernel void render_block(__global const int *obj_i, __global const wide *obj_r,
                           const int n_obj, __global const real *tri_r,
                           __global const real *bvh, __global const int *tri_face,
                           __global const int *top, const uint tile_w, const ulong n_rays,
                           __global const wide *frame, const int projection,
                           const uint width, const uint height, const ulong first_pixel,
                           __global const colour_t *materials, __global const uchar *casts,
                           const int shadows, __global const real *light_pos,
                           __global const colour_t *light_par, const int n_lights,
                           __global const colour_t *shading, const int max_trace_level,
                           __global real *beauty, __global real *alpha,
                           __global real *distance, __global real *normal_out,
                           __global int *geom_out, __global int *prim_out,
                           __global int *ray_counts)
{
    size_t w = get_global_id(0);
    idxv index, col, row;
    lane_pixels(w, tile_w, first_pixel, width, &index, &col, &row);
    maskv active = index < (idxv)n_rays; /* padding lanes trace nothing */
    wvec3 ow, dw;
    camera_ray(col, row, frame, projection, width, height, &ow, &dw);
    pyrt_ray r;
    r.o = v3_of(ow);
    r.d = v3_of(dw);
    bool camera = true;
    int self = -1; /* the object the next rays leave from, when they cannot meet it again */
    rgbv sum = rgb((realv)R(0.0), (realv)R(0.0), (realv)R(0.0));
    rgbv through = rgb((realv)R(1.0), (realv)R(1.0), (realv)R(1.0));
    realv weight = (realv)R(1.0);
    int n_shadow = 0, n_reflected = 0;
    rgbv background = rgb((realv)(real)shading[S_BACKGROUND],
                          (realv)(real)shading[S_BACKGROUND + 1],
                          (realv)(real)shading[S_BACKGROUND + 2]);
    for (int level = 1;; level++) {
        /* lanes no longer traced get a zero direction: they miss everything */
        r.d = v3_select(active, r.d, v3_zero());
        r.t_min = (realv)MIN_ISECT_DEPTH;
        r.t_max = (realv)INFINITY;
        if (!camera)
            ow = w3_of(r.o), dw = w3_of(r.d);
        pyrt_best best;
        pyrt_find_closest(&best, r, ow, dw, !camera, obj_i, obj_r, n_obj, tri_r, bvh, tri_face,
                          top, self);
        maskv hit = active && best.k >= 0;
        maskv missed = active && !hit;
        sum = rgb_add_product(sum, missed, through, background);
        bool any_hit = pyrt_any(hit);
        idxv k_safe = hit ? best.k : (idxv)pyrt_reduce_max(hit ? best.k : (idxv)0);
        vec3 n = v3_zero(), d = v3_normalize(r.d), p = v3_madd(r.o, best.t, r.d);
        self = -1;
        if (any_hit) {
            vec2 uv;
            n = pyrt_surface(ow, dw, best.p, k_safe, hit ? best.type : (idxv)(-1), best.part,
                             best.tl, best.bary, obj_i + 1, obj_r, &uv);
            maskv back = v3_dot(n, d) > R(0.0);
            self = pyrt_cannot_meet_again(k_safe, hit && back, obj_i);
            n = v3_select(back, v3_neg(n), n); /* facing the ray */
        }
        if (camera) {
            realv t_hit = hit ? best.t : (realv)INFINITY;
            idxv geom = hit ? best.k : (idxv)(-1);
            idxv prim = hit ? best.part : (idxv)(-1);
            vec3 ns = v3_select(hit, n, v3_zero());
            realv a = hit ? (realv)R(1.0) : (realv)R(0.0);
            PYRT_STORE_LANES(w, { alpha[i] = PYRT_AT(a); },
                             { pyrt_store_rows(a, alpha + i0, pyrt_row); })
            /* the AOVs are optional (null where not asked for) */
            if (distance != 0) {
                PYRT_STORE_LANES(w, { distance[i] = PYRT_AT(t_hit); },
                                 { pyrt_store_rows(t_hit, distance + i0, pyrt_row); })
            }
            if (geom_out != 0) {
                PYRT_STORE_LANES(w, { geom_out[i] = (int)PYRT_AT(geom); },
                                 { pyrt_store_int_rows(geom, geom_out + i0, pyrt_row); })
            }
            if (prim_out != 0) {
                PYRT_STORE_LANES(w, { prim_out[i] = (int)PYRT_AT(prim); },
                                 { pyrt_store_int_rows(prim, prim_out + i0, pyrt_row); })
            }
            if (normal_out != 0) {
                PYRT_STORE_LANES(w, {
                    normal_out[3 * i] = PYRT_AT(ns.x);
                    normal_out[3 * i + 1] = PYRT_AT(ns.y);
                    normal_out[3 * i + 2] = PYRT_AT(ns.z);
                }, { pyrt_store3_rows(ns, normal_out + 3 * i0, pyrt_row); })
            }
        }
        if (!any_hit)
            break;
        /* the material of each lane's object */
        int k_min = (int)pyrt_reduce_min(k_safe), k_max = (int)pyrt_reduce_max(k_safe);
        int uniform = k_min == k_max ? k_max * M_STRIDE : -1;
        idxv mo = k_safe * M_STRIDE;
        rgbv c = material_rgb(materials, mo, uniform, M_PIGMENT);
        rgbv amb = material_rgb(materials, mo, uniform, M_AMBIENT);
        rgbv emi = material_rgb(materials, mo, uniform, M_EMISSION);
        rgbv col = rgb(c.r * (amb.r * (real)shading[S_AMBIENT_LIGHT]) + c.r * emi.r,
                       c.g * (amb.g * (real)shading[S_AMBIENT_LIGHT + 1]) + c.g * emi.g,
                       c.b * (amb.b * (real)shading[S_AMBIENT_LIGHT + 2]) + c.b * emi.b);
        realv diffuse_k = material_field(materials, mo, uniform, M_DIFFUSE);
        realv brilliance = material_field(materials, mo, uniform, M_BRILLIANCE);
        realv phong = material_field(materials, mo, uniform, M_PHONG);
        realv phong_size = material_field(materials, mo, uniform, M_PHONG_SIZE);
        realv specular = material_field(materials, mo, uniform, M_SPECULAR);
        realv inv_rough = material_field(materials, mo, uniform, M_INV_ROUGHNESS);
        /* the mirror direction R = D − 2(D·N)N: phong's lobe and the reflected ray */
        realv dn = v3_dot(d, n);
        vec3 mirror = v3_madd(d, R(-2.0) * dn, n);
        for (int li = 0; li < n_lights; ++li) {
            vec3 to = v3_sub(v3_uniform(light_pos + 3 * li), p);
            realv dist = v3_length(to);
            vec3 lv = v3_scale(to, R(1.0) / dist);
            realv nl = v3_dot(n, lv);
            maskv lit = hit && nl >= DARK_NL;
            __global const colour_t *lp = light_par + L_STRIDE * li;
            bool shadowless = lp[L_SHADOWLESS] != 0.0f;
            if (!pyrt_any(lit))
                continue;
            if (shadows && !shadowless) {
                pyrt_ray sr;
                sr.o = p;
                sr.d = lv;
                sr.t_min = (realv)SHADOW_TOLERANCE;
                sr.t_max = lit ? dist - SHADOW_TOLERANCE : (realv)R(0.0);
                maskv traced = lit && sr.t_max > SHADOW_TOLERANCE;
                n_shadow += lanes_set(traced);
                idxv blocked = pyrt_tally(sr, obj_i, obj_r, n_obj, tri_r, bvh, top, true, casts,
                                          self);
                lit = lit && blocked == 0;
                if (!pyrt_any(lit))
                    continue;
            }
            realv fadev = (realv)R(1.0);
            if (lp[L_FADE_POWER] > 0.0f && fabs(lp[L_FADE_DISTANCE]) > 1e-10f)
                fadev = R(2.0) / (R(1.0) + pow(dist / (real)lp[L_FADE_DISTANCE],
                                               (realv)(real)lp[L_FADE_POWER]));
            rgbv lc = rgb((real)lp[L_COLOUR] * fadev, (real)lp[L_COLOUR + 1] * fadev,
                          (real)lp[L_COLOUR + 2] * fadev);
            maskv bright = brilliance != R(1.0);
            realv diffuse = diffuse_k * (bright ? power_where(lit && bright, nl, brilliance) : nl);
            diffuse = lit ? diffuse : (realv)R(0.0);
            col.r += diffuse * c.r * lc.r;
            col.g += diffuse * c.g * lc.g;
            col.b += diffuse * c.b * lc.b;
            if (shadowless)
                continue; /* fill lights give no highlights */
            realv cos_r = v3_dot(mirror, lv);
            realv highlight = phong * power_where(lit && phong > R(0.0) && cos_r > R(0.0), cos_r,
                                                  phong_size);
            vec3 halfway = v3_scale(v3_sub(lv, d), R(0.5));
            realv cos_h = v3_dot(halfway, n) / v3_length(halfway);
            highlight += specular * power_where(lit && specular > R(0.0) && cos_h > R(0.0),
                                                cos_h, inv_rough);
            col.r += highlight * lc.r;
            col.g += highlight * lc.g;
            col.b += highlight * lc.b;
        }
        sum = rgb_add_product(sum, hit, through, col);
        if (level >= max_trace_level)
            break;
        realv max_refl = material_field(materials, mo, uniform, M_MAX_REFLECTION);
        realv w_next = weight * max_refl;
        active = hit && max_refl > R(0.0) && w_next >= (real)shading[S_ADC_BAILOUT];
        if (!pyrt_any(active))
            break;
        n_reflected += lanes_set(active);
        rgbv refl = material_rgb(materials, mo, uniform, M_REFLECTION);
        through = rgb(through.r * refl.r, through.g * refl.g, through.b * refl.b);
        weight = w_next;
        r.o = p;
        r.d = v3_normalize(mirror);
        camera = false;
    }
    PYRT_STORE_LANES(w, {
        beauty[3 * i] = PYRT_AT(sum.r);
        beauty[3 * i + 1] = PYRT_AT(sum.g);
        beauty[3 * i + 2] = PYRT_AT(sum.b);
    }, {
        pyrt_store3_rows(v3(sum.r, sum.g, sum.b), beauty + 3 * i0, pyrt_row);
    })
    ray_counts[2 * w] = n_shadow;
    ray_counts[2 * w + 1] = n_reflected;
}
