/* streaming.cl: the benchmarks' bandwidth ceiling for closest-hit queries.
 *
 * Reads the bytes scene_closest_hit reads for (N, 3) origins and directions and writes the
 * bytes it writes (t, geometry id, primitive id, hit, uv, normal, front), with the same lanes,
 * block loads and stores (common/lanes.h), but no geometry in between: what a closest-hit kernel
 * would reach if it cost nothing to compute.
 */
#include "common/lanes.h"

__kernel void stream_hits(__global const real *ray_o, __global const real *ray_d,
                          __global real *t_out, __global int *geom_out, __global int *prim_out,
                          __global uchar *hit_out, __global real *uv_out,
                          __global real *normal_out, __global uchar *front_out,
                          const ulong n_rays)
{
    size_t w = get_global_id(0);
#if PYRT_BLOCKS
    if ((w + 1) * PYRT_LANES <= n_rays) {
        size_t i0 = w * PYRT_LANES;
        vec3 o = pyrt_load3_block(ray_o + 3 * i0), d = pyrt_load3_block(ray_d + 3 * i0);
        pyrt_store_block(o.x, t_out + i0);
        pyrt_store_int_block((idxv)0, geom_out + i0);
        pyrt_store_int_block((idxv)0, prim_out + i0);
        pyrt_store_uchar_block((idxv)1, hit_out + i0);
        pyrt_store2_block(o.y, o.z, uv_out + 2 * i0);
        pyrt_store3_block(d, normal_out + 3 * i0);
        pyrt_store_uchar_block((idxv)0, front_out + i0);
        return;
    }
#endif
    for (int l = 0; l < PYRT_LANES; l++) {
        size_t i = w * PYRT_LANES + l;
        if (i < n_rays) {
            t_out[i] = ray_o[3 * i];
            geom_out[i] = 0;
            prim_out[i] = 0;
            hit_out[i] = 1;
            front_out[i] = 0;
            uv_out[2 * i] = ray_o[3 * i + 1];
            uv_out[2 * i + 1] = ray_o[3 * i + 2];
            normal_out[3 * i] = ray_d[3 * i];
            normal_out[3 * i + 1] = ray_d[3 * i + 1];
            normal_out[3 * i + 2] = ray_d[3 * i + 2];
        }
    }
}

/* The same for cast_rays(surface=False): origins and directions in, t and the two ids out. */
__kernel void stream_ids(__global const real *ray_o, __global const real *ray_d,
                         __global real *t_out, __global int *geom_out, __global int *prim_out,
                         __global uchar *hit_out, const ulong n_rays)
{
    size_t w = get_global_id(0);
#if PYRT_BLOCKS
    if ((w + 1) * PYRT_LANES <= n_rays) {
        size_t i0 = w * PYRT_LANES;
        vec3 o = pyrt_load3_block(ray_o + 3 * i0), d = pyrt_load3_block(ray_d + 3 * i0);
        pyrt_store_block(o.x + d.x, t_out + i0);
        pyrt_store_int_block((idxv)0, geom_out + i0);
        pyrt_store_int_block((idxv)0, prim_out + i0);
        pyrt_store_uchar_block((idxv)1, hit_out + i0);
        return;
    }
#endif
    for (int l = 0; l < PYRT_LANES; l++) {
        size_t i = w * PYRT_LANES + l;
        if (i < n_rays) {
            t_out[i] = ray_o[3 * i] + ray_d[3 * i];
            geom_out[i] = 0;
            prim_out[i] = 0;
            hit_out[i] = 1;
        }
    }
}
