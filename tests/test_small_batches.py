"""Small batches take a shorter path through the launch (queries.SMALL_BATCH: outputs in one
block read back with one map; buffers._declare_scalars: scalar arguments packed by PyOpenCL):
the answers must be those of the general path, bit for bit, and the arrays handed back must
not overlap, within a result or with the next query's."""

from __future__ import annotations

import itertools

import numpy as np
import pyopencl as cl
import pytest

import pyrt
from pyrt import buffers, queries
from pyrt.math.povray import povray_rotate

KEYS = ("t_hit", "hit", "geometry_ids", "primitive_ids", "primitive_uvs", "primitive_normals",
        "front_face")


def _scene() -> pyrt.Scene:
    import trimesh

    s = pyrt.Scene()
    s.add_sphere([0, 0, 0], 1.0)
    s.add_box([-1, -0.8, -0.9], [0.9, 0.8, 1.0], transform=povray_rotate([20, 30, 0]))
    s.add_torus(1.5, 0.3)
    s.add_plane([0, 1, 0], -2.0)
    m = trimesh.creation.icosphere(subdivisions=3)
    s.add_mesh(np.asarray(m.vertices) + [3, 0, 0], np.asarray(m.faces))
    return s


def _rays(rng, shape):
    o = rng.normal(scale=0.5, size=(*shape, 3)) + [0, 0.3, -6]
    d = rng.normal(scale=0.25, size=(*shape, 3)) + [0, 0, 1]
    o.reshape(-1, 3)[0], d.reshape(-1, 3)[0] = [0, 0, -6], [0, 0, 1]  # at the sphere
    return o, d


@pytest.mark.parametrize("shape", [(1,), (7,), (256,), (16, 12)])
def test_small_batches_answer_as_the_general_path(dtype, rng, monkeypatch, shape):
    scene = _scene()
    o, d = _rays(rng, shape)
    small = {surface: scene.cast_rays(origins=o, directions=d, dtype=dtype, surface=surface)
             for surface in (True, False)}
    occluded = scene.test_occlusions(origins=o, directions=d, dtype=dtype)
    monkeypatch.setattr(queries, "SMALL_BATCH", 0)  # every batch takes the general path
    for surface in (True, False):
        general = scene.cast_rays(origins=o, directions=d, dtype=dtype, surface=surface)
        for key in KEYS[:4] + (KEYS[4:] if surface else ()):
            np.testing.assert_array_equal(small[surface][key], general[key], err_msg=key)
    hit = small[True]["hit"].ravel()
    assert hit[0] and (hit.size == 1 or not hit.all())
    np.testing.assert_array_equal(occluded, scene.test_occlusions(origins=o, directions=d,
                                                                  dtype=dtype))


def test_outputs_of_a_small_batch_are_independent_arrays(rng):
    scene = _scene()
    o, d = _rays(rng, (50,))
    hits = scene.cast_rays(origins=o, directions=d)
    arrays = [hits[k] for k in KEYS]
    for a, b in itertools.combinations(arrays, 2):
        assert not np.shares_memory(a, b)
    expected = {k: hits[k].copy() for k in KEYS}
    again = scene.cast_rays(origins=o, directions=d)  # a new block, not the old one reused
    for k in KEYS:
        assert not np.shares_memory(again[k], hits[k])
        np.testing.assert_array_equal(hits[k], expected[k])
        np.testing.assert_array_equal(again[k], expected[k])


def test_output_block_places_arrays_where_sub_buffers_may_start(cd):
    specs = [((5,), np.float32), ((3, 2), np.float64), ((1,), np.uint8), ((4, 3), np.int32)]
    block = buffers.output_block(cd, specs)
    align = cd.sub_buffer_align
    for a, off, (shape, dt) in zip(block.arrays, block.offsets, specs, strict=True):
        assert a.shape == shape and a.dtype == dt and a.flags.c_contiguous
        assert off % align == 0
        assert a.__array_interface__["data"][0] % align == 0
        assert a.__array_interface__["data"][0] - block.span.__array_interface__["data"][0] == off
    for a, b in itertools.combinations(block.arrays, 2):
        assert not np.shares_memory(a, b)


def test_scalar_arguments_reach_the_kernel(cd):
    """buffers.launch declares the scalar arguments' types to PyOpenCL (packed by it, not
    guessed; None, a null buffer, is no scalar); a wrong packing would scramble these values,
    and a kernel launched again with other values must see those."""
    prg = cl.Program(cd.context, """
        __kernel void affine(__global float *out, const float a, const uint b, const ulong n,
                             __global float *extra, const int c)
        {
            size_t i = get_global_id(0);
            if (i < n)
                out[i] = a * (float)i + (float)b + (float)c;
            if (extra && i < n)
                extra[i] = 1.0f;
        }""").build()
    knl = cl.Kernel(prg, "affine")
    for a, b, c, n in ((2.5, 7, -3, 100), (-0.25, 4000000000, 11, 37)):
        out = np.full(128, np.nan, np.float32)
        buf = buffers.output_buffer(cd, out)
        extra = None  # a null buffer (the renderer passes one for each output not asked for)
        buffers.launch(cd, knl, n, 64, [buf, np.float32(a), np.uint32(b), np.uint64(n),
                                        extra, np.int32(c)], [(buf, out)])
        i = np.arange(n, dtype=np.float32)
        np.testing.assert_array_equal(out[:n], np.float32(a) * i + np.float32(b) + np.float32(c))
        assert np.isnan(out[n:]).all()
