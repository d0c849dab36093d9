/* common/lanes.h: moving a work-item's PYRT_LANES rays between buffers and registers.
 *
 * Packed (N, 3) arrays hold x0 y0 z0 x1 ...: a work-item's 16 rays are 48 consecutive reals,
 * read as three vector loads and taken apart by shuffles (and put back together the same
 * way), which is several times cheaper than 48 scalar loads. Partial work-items at the end
 * of a batch, strided inputs and other lane counts take the lane-by-lane path.
 */
#ifndef PYRT_LANES_H
#define PYRT_LANES_H

#include "common/math.h"

#if PYRT_LANES == 8 || PYRT_LANES == 16
#define PYRT_BLOCKS 1
/* the same vectors, but only as aligned as their elements (buffers hold packed rows) */
typedef PYRT_REAL_T realvu
    __attribute__((ext_vector_type(PYRT_LANES), aligned(sizeof(PYRT_REAL_T))));
typedef int intvu __attribute__((ext_vector_type(PYRT_LANES), aligned(4)));
typedef int intv __attribute__((ext_vector_type(PYRT_LANES)));
typedef uchar ucharvu __attribute__((ext_vector_type(PYRT_LANES), aligned(1)));
typedef uchar ucharv __attribute__((ext_vector_type(PYRT_LANES)));
typedef PYRT_REAL_T realv2l __attribute__((ext_vector_type(2 * PYRT_LANES)));

/* Shuffle indices (generated): SEQ2L concatenates two vectors, DUPL repeats one; DEINT3_c
 * picks component c out of x y z rows; INT3_j is the j-th third of rows made from x, y, z;
 * INT2_j the j-th half of rows made from u, v. */
#if PYRT_LANES == 16
#define PYRT_SEQ2L 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31
#define PYRT_DUPL 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15
#define PYRT_DEINT3_X 0, 3, 6, 9, 12, 15, 18, 21, 24, 27, 30, 33, 36, 39, 42, 45
#define PYRT_DEINT3_Y 1, 4, 7, 10, 13, 16, 19, 22, 25, 28, 31, 34, 37, 40, 43, 46
#define PYRT_DEINT3_Z 2, 5, 8, 11, 14, 17, 20, 23, 26, 29, 32, 35, 38, 41, 44, 47
#define PYRT_INT3_0 0, 16, 32, 1, 17, 33, 2, 18, 34, 3, 19, 35, 4, 20, 36, 5
#define PYRT_INT3_1 21, 37, 6, 22, 38, 7, 23, 39, 8, 24, 40, 9, 25, 41, 10, 26
#define PYRT_INT3_2 42, 11, 27, 43, 12, 28, 44, 13, 29, 45, 14, 30, 46, 15, 31, 47
#define PYRT_INT2_0 0, 16, 1, 17, 2, 18, 3, 19, 4, 20, 5, 21, 6, 22, 7, 23
#define PYRT_INT2_1 8, 24, 9, 25, 10, 26, 11, 27, 12, 28, 13, 29, 14, 30, 15, 31
#endif
#if PYRT_LANES == 8
#define PYRT_SEQ2L 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15
#define PYRT_DUPL 0, 1, 2, 3, 4, 5, 6, 7, 0, 1, 2, 3, 4, 5, 6, 7
#define PYRT_DEINT3_X 0, 3, 6, 9, 12, 15, 18, 21
#define PYRT_DEINT3_Y 1, 4, 7, 10, 13, 16, 19, 22
#define PYRT_DEINT3_Z 2, 5, 8, 11, 14, 17, 20, 23
#define PYRT_INT3_0 0, 8, 16, 1, 9, 17, 2, 10
#define PYRT_INT3_1 18, 3, 11, 19, 4, 12, 20, 5
#define PYRT_INT3_2 13, 21, 6, 14, 22, 7, 15, 23
#define PYRT_INT2_0 0, 8, 1, 9, 2, 10, 3, 11
#define PYRT_INT2_1 4, 12, 5, 13, 6, 14, 7, 15
#endif
PYRT_FN vec3 pyrt_load3_block(__global const real *p)
{
    realv a = *(__global const realvu *)p;
    realv b = *(__global const realvu *)(p + PYRT_LANES);
    realv c = *(__global const realvu *)(p + 2 * PYRT_LANES);
    realv2l ab = __builtin_shufflevector(a, b, PYRT_SEQ2L);
    realv2l cc = __builtin_shufflevector(c, c, PYRT_DUPL);
    return v3(__builtin_shufflevector(ab, cc, PYRT_DEINT3_X),
              __builtin_shufflevector(ab, cc, PYRT_DEINT3_Y),
              __builtin_shufflevector(ab, cc, PYRT_DEINT3_Z));
}

PYRT_FN void pyrt_store3_block(vec3 v, __global real *p)
{
    realv2l xy = __builtin_shufflevector(v.x, v.y, PYRT_SEQ2L);
    realv2l zz = __builtin_shufflevector(v.z, v.z, PYRT_DUPL);
    *(__global realvu *)p = __builtin_shufflevector(xy, zz, PYRT_INT3_0);
    *(__global realvu *)(p + PYRT_LANES) = __builtin_shufflevector(xy, zz, PYRT_INT3_1);
    *(__global realvu *)(p + 2 * PYRT_LANES) = __builtin_shufflevector(xy, zz, PYRT_INT3_2);
}

PYRT_FN void pyrt_store2_block(realv u, realv v, __global real *p)
{
    realv2l uv = __builtin_shufflevector(u, v, PYRT_SEQ2L);
    *(__global realvu *)p = __builtin_shufflevector(uv, uv, PYRT_INT2_0);
    *(__global realvu *)(p + PYRT_LANES) = __builtin_shufflevector(uv, uv, PYRT_INT2_1);
}

PYRT_FN realv pyrt_load_block(__global const real *p) { return *(__global const realvu *)p; }
PYRT_FN void pyrt_store_block(realv v, __global real *p) { *(__global realvu *)p = v; }
PYRT_FN void pyrt_store_int_block(idxv v, __global int *p)
{
    *(__global intvu *)p = __builtin_convertvector(v, intv);
}
PYRT_FN void pyrt_store_uchar_block(idxv v, __global uchar *p)
{
    *(__global ucharvu *)p = __builtin_convertvector(v, ucharv);
}

/* The same for a tile of an image-shaped batch (scene.cl's pyrt_lane_ray): 4 columns by
 * PYRT_TILE_ROWS rows (4x4 on 16 lanes, 4x2 on 8), lane 4r + c is pixel (r, c) of the tile, rows
 * `row` rays apart; row = 0: the consecutive rays of the functions above. A tile row is 4
 * consecutive rays: one short vector each. */
#define PYRT_TILE_ROWS (PYRT_LANES / 4)
typedef PYRT_REAL_T real4u __attribute__((ext_vector_type(4), aligned(sizeof(PYRT_REAL_T))));
typedef PYRT_REAL_T real8u __attribute__((ext_vector_type(8), aligned(sizeof(PYRT_REAL_T))));
typedef PYRT_REAL_T real4l __attribute__((ext_vector_type(4)));
typedef PYRT_REAL_T real8l __attribute__((ext_vector_type(8)));
typedef PYRT_REAL_T real16l __attribute__((ext_vector_type(16)));
typedef int int4u __attribute__((ext_vector_type(4), aligned(4)));
typedef uchar uchar4u __attribute__((ext_vector_type(4), aligned(1)));
#define PYRT_L PYRT_LANES
#define PYRT_ROW(v, r) __builtin_shufflevector((v), (v), 4 * (r), 4 * (r) + 1, 4 * (r) + 2, \
                                               4 * (r) + 3)
/* x y z of the tile's row r out of xy (x then y, 2L lanes) and zz (z twice): 12 reals */
#define PYRT_ROW3_A(xy, zz, r) __builtin_shufflevector((xy), (zz), 4 * (r), PYRT_L + 4 * (r), \
    2 * PYRT_L + 4 * (r), 4 * (r) + 1, PYRT_L + 1 + 4 * (r), 2 * PYRT_L + 1 + 4 * (r),        \
    4 * (r) + 2, PYRT_L + 2 + 4 * (r))
#define PYRT_ROW3_B(xy, zz, r) __builtin_shufflevector((xy), (zz), 2 * PYRT_L + 2 + 4 * (r),  \
    4 * (r) + 3, PYRT_L + 3 + 4 * (r), 2 * PYRT_L + 3 + 4 * (r))
#define PYRT_ROW2(uv, r) __builtin_shufflevector((uv), (uv), 4 * (r), PYRT_L + 4 * (r),       \
    4 * (r) + 1, PYRT_L + 1 + 4 * (r), 4 * (r) + 2, PYRT_L + 2 + 4 * (r), 4 * (r) + 3,      \
    PYRT_L + 3 + 4 * (r))
/* PUT(r) for each tile row (shuffle indices must be constants: no loop) */
#if PYRT_TILE_ROWS == 4
#define PYRT_EACH_ROW(PUT) PUT(0) PUT(1) PUT(2) PUT(3)
#else
#define PYRT_EACH_ROW(PUT) PUT(0) PUT(1)
#endif

PYRT_FN void pyrt_store_rows(realv v, __global real *p, size_t row)
{
    if (row == 0) {
        pyrt_store_block(v, p);
        return;
    }
#define PYRT_PUT(r) *(__global real4u *)(p + (r) * row) = PYRT_ROW(v, r);
    PYRT_EACH_ROW(PYRT_PUT)
#undef PYRT_PUT
}

PYRT_FN void pyrt_store_int_rows(idxv v, __global int *p, size_t row)
{
    if (row == 0) {
        pyrt_store_int_block(v, p);
        return;
    }
    intv i = __builtin_convertvector(v, intv);
#define PYRT_PUT(r) *(__global int4u *)(p + (r) * row) = PYRT_ROW(i, r);
    PYRT_EACH_ROW(PYRT_PUT)
#undef PYRT_PUT
}

PYRT_FN void pyrt_store_uchar_rows(idxv v, __global uchar *p, size_t row)
{
    if (row == 0) {
        pyrt_store_uchar_block(v, p);
        return;
    }
    ucharv c = __builtin_convertvector(v, ucharv);
#define PYRT_PUT(r) *(__global uchar4u *)(p + (r) * row) = PYRT_ROW(c, r);
    PYRT_EACH_ROW(PYRT_PUT)
#undef PYRT_PUT
}

PYRT_FN void pyrt_store2_rows(realv u, realv v, __global real *p, size_t row)
{
    if (row == 0) {
        pyrt_store2_block(u, v, p);
        return;
    }
    realv2l uv = __builtin_shufflevector(u, v, PYRT_SEQ2L);
#define PYRT_PUT(r) *(__global real8u *)(p + 2 * (r) * row) = PYRT_ROW2(uv, r);
    PYRT_EACH_ROW(PYRT_PUT)
#undef PYRT_PUT
}

PYRT_FN void pyrt_store3_rows(vec3 v, __global real *p, size_t row)
{
    if (row == 0) {
        pyrt_store3_block(v, p);
        return;
    }
    realv2l xy = __builtin_shufflevector(v.x, v.y, PYRT_SEQ2L);
    realv2l zz = __builtin_shufflevector(v.z, v.z, PYRT_DUPL);
#define PYRT_PUT(r)                                                                         \
    *(__global real8u *)(p + 3 * (r) * row) = PYRT_ROW3_A(xy, zz, r);                       \
    *(__global real4u *)(p + 3 * (r) * row + 8) = PYRT_ROW3_B(xy, zz, r);
    PYRT_EACH_ROW(PYRT_PUT)
#undef PYRT_PUT
}

/* Rows of (x, y, z) reals: tile row r is 12 reals at p + 3·r·row. */
PYRT_FN vec3 pyrt_load3_rows(__global const real *p, size_t row)
{
    if (row == 0)
        return pyrt_load3_block(p);
    real4l x4[PYRT_TILE_ROWS], y4[PYRT_TILE_ROWS], z4[PYRT_TILE_ROWS];
    /* unrolled: a loop kept the rows in stack arrays, joined by loads that stalled on the
     * narrower stores before them */
    _Pragma("unroll") for (int r = 0; r < PYRT_TILE_ROWS; r++) {
        real8l a = *(__global const real8u *)(p + 3 * r * row);
        real4l b = *(__global const real4u *)(p + 3 * r * row + 8);
        real8l bb = __builtin_shufflevector(b, b, 0, 1, 2, 3, 0, 1, 2, 3);
        real16l c = __builtin_shufflevector(a, bb, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12,
                                            13, 14, 15);
        x4[r] = __builtin_shufflevector(c, c, 0, 3, 6, 9);
        y4[r] = __builtin_shufflevector(c, c, 1, 4, 7, 10);
        z4[r] = __builtin_shufflevector(c, c, 2, 5, 8, 11);
    }
#define PYRT_JOIN2(a, b) __builtin_shufflevector((a), (b), 0, 1, 2, 3, 4, 5, 6, 7)
#if PYRT_TILE_ROWS == 4
#define PYRT_JOIN(q)                                                                        \
    __builtin_shufflevector(PYRT_JOIN2(q[0], q[1]), PYRT_JOIN2(q[2], q[3]), 0, 1, 2, 3, 4,  \
                            5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15)
#else
#define PYRT_JOIN(q) PYRT_JOIN2(q[0], q[1])
#endif
    vec3 v = v3(PYRT_JOIN(x4), PYRT_JOIN(y4), PYRT_JOIN(z4));
    return v;
}

PYRT_FN realv pyrt_load_rows_1(__global const real *p, size_t row)
{
    if (row == 0)
        return pyrt_load_block(p);
    real4l q[PYRT_TILE_ROWS];
    _Pragma("unroll") for (int r = 0; r < PYRT_TILE_ROWS; r++)
        q[r] = *(__global const real4u *)(p + r * row);
    return PYRT_JOIN(q);
}
#undef PYRT_JOIN
#undef PYRT_JOIN2
#else
#define PYRT_BLOCKS 0
#endif

#endif /* PYRT_LANES_H */
