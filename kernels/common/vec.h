/* common/vec.h: frames and the object records' transforms, on top of math.h's vec3. */
#ifndef PYRT_VEC_H
#define PYRT_VEC_H

#include "common/math.h"

/* Two unit vectors completing the unit axis `a` to an orthonormal frame (e1, e2, a): the
 * cross product with the coordinate axis least aligned with `a`, which never degenerates. */
PYRT_FN void pyrt_frame_from_axis(vec3 a, vec3 *e1, vec3 *e2)
{
    realv fx = pyrt_fabs(a.x), fy = pyrt_fabs(a.y), fz = pyrt_fabs(a.z);
    maskv use_x = fx <= fy && fx <= fz, use_y = !use_x && fy <= fz;
    realv one = (realv)R(1.0), zero = (realv)R(0.0);
    vec3 least = v3(use_x ? one : zero, use_y ? one : zero, (use_x || use_y) ? zero : one);
    *e1 = v3_normalize(v3_cross(a, least));
    *e2 = v3_cross(a, *e1);
}

/* The angle of `v` around `a` in the frame of pyrt_frame_from_axis, as a fraction in [0, 1). */
PYRT_FN realv pyrt_turn_fraction(vec3 v, vec3 a)
{
    vec3 e1, e2;
    pyrt_frame_from_axis(a, &e1, &e2);
    realv u = pyrt_atan2(v3_dot(v, e2), v3_dot(v, e1)) * (R(0.5) / PYRT_PI);
    return u < R(0.0) ? u + R(1.0) : u;
}

/* An object's frame, from the first 15 numbers of its record (wide, see math.h):
 * object_from_world (3x4, row-major: a row of A then its translation, three times; identity
 * when the object has none) and the reference point c in object space. */
typedef struct {
    wvec3 r0, r1, r2; /* rows of A */
    wvec3 t;
    wvec3 c;
} pyrt_frame;

/* The same frame in every lane (the object loops). */
PYRT_FN pyrt_frame pyrt_frame_uniform(__global const wide *rec)
{
    pyrt_frame f;
    f.r0 = w3_rec(rec);
    f.r1 = w3_rec(rec + 4);
    f.r2 = w3_rec(rec + 8);
    f.t = w3((widev)rec[3], (widev)rec[7], (widev)rec[11]);
    f.c = w3_rec(rec + 12);
    return f;
}

/* Each lane's own object's frame: records at base + offset (a gather). */
PYRT_FN pyrt_frame pyrt_frame_gather(__global const wide *base, idxv offset)
{
    pyrt_frame f;
    f.r0 = w3_gather(base, offset);
    f.r1 = w3_gather(base + 4, offset);
    f.r2 = w3_gather(base + 8, offset);
    f.t = w3(pyrt_gather_wide(base + 3, offset), pyrt_gather_wide(base + 7, offset),
             pyrt_gather_wide(base + 11, offset));
    f.c = w3_gather(base + 12, offset);
    return f;
}

/* Rays are carried into object space in `wide` (see real.h), so that a far origin keeps its
 * digits until it has been moved next to the object (scene.cl). */
PYRT_FN wvec3 pyrt_xform_point_w(pyrt_frame f, wvec3 p)
{
    return w3(w3_dot(f.r0, p) + f.t.x, w3_dot(f.r1, p) + f.t.y, w3_dot(f.r2, p) + f.t.z);
}

PYRT_FN wvec3 pyrt_xform_dir_w(pyrt_frame f, wvec3 v)
{
    return w3(w3_dot(f.r0, v), w3_dot(f.r1, v), w3_dot(f.r2, v));
}

/* A·p + t in real: a world point in object space (only where rounding to real is harmless). */
PYRT_FN vec3 pyrt_point_to_object(pyrt_frame f, vec3 p)
{
    vec3 r0 = v3_of(f.r0), r1 = v3_of(f.r1), r2 = v3_of(f.r2), t = v3_of(f.t);
    return v3(v3_dot(r0, p) + t.x, v3_dot(r1, p) + t.y, v3_dot(r2, p) + t.z);
}

/* Aᵀ·n: world_from_object's inverse transpose, which carries object-space normals to world
 * space. */
PYRT_FN vec3 pyrt_xform_normal_to_world(pyrt_frame f, vec3 n)
{
    vec3 r0 = v3_of(f.r0), r1 = v3_of(f.r1), r2 = v3_of(f.r2);
    return v3(r0.x * n.x + r1.x * n.y + r2.x * n.z, r0.y * n.x + r1.y * n.y + r2.y * n.z,
              r0.z * n.x + r1.z * n.y + r2.z * n.z);
}

/* Whether every lane holds the same vector as lane 0 (a camera's packet: one origin). */
PYRT_FN bool v3_uniform_lanes(vec3 a)
{
    real x = pyrt_lane0(a.x), y = pyrt_lane0(a.y), z = pyrt_lane0(a.z);
    return !pyrt_any(a.x != x || a.y != y || a.z != z);
}

#endif /* PYRT_VEC_H */
