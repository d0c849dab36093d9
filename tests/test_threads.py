"""Queries from several Python threads at once give each thread its own answers.

pyrt keeps one cl.Kernel per kernel name, and a kernel holds its arguments between being set
and being enqueued; without a lock around those two steps a thread could enqueue another's
arguments (wrong results, or a kernel writing into a freed array). The GIL's switch interval
is shortened here so that the threads interleave between those steps often.
"""

from __future__ import annotations

import sys
import threading

import numpy as np
import pytest

import pyrt
from pyrt.math.transforms import translate


@pytest.fixture
def fast_switching():
    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-5)
    yield
    sys.setswitchinterval(old)


def _batches(n_batches: int, n_rays: int, seed: int):
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n_batches):
        o = rng.normal(size=(n_rays, 3)) * 0.1
        d = rng.normal(size=(n_rays, 3))
        d[:, 2] = np.abs(d[:, 2]) + 0.1 * i
        out.append((o, d))
    return out


def _scene() -> pyrt.Scene:
    scene = pyrt.Scene()
    scene.add_sphere((0, 0, 5), 1.0)
    scene.add_torus(1.0, 0.25, transform=translate((0.5, 0.0, 4.0)))
    v = np.array([[-3, -3, 7], [3, -3, 7], [0, 3, 7]], float)
    scene.add_mesh(v, np.array([[0, 1, 2]]))
    return scene


def _run_threads(work, n_threads: int) -> list:
    errors: list = []
    start = threading.Barrier(n_threads)

    def body(j):
        try:
            start.wait()
            work(j)
        except BaseException as exc:  # noqa: BLE001 - reported by the main thread
            errors.append(exc)

    threads = [threading.Thread(target=body, args=(j,)) for j in range(n_threads)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return errors


def test_threads_casting_on_one_scene_get_their_own_hits(fast_switching):
    scene = _scene()
    batches = _batches(8, 2000, seed=1)
    dtypes = (np.float32, np.float64)
    expected = {(k, dt): scene.cast_rays(origins=o, directions=d, dtype=dt)
                for k, (o, d) in enumerate(batches) for dt in dtypes}
    wrong: list = []

    def work(j):
        for it in range(40):
            k, dt = (j + it) % len(batches), dtypes[(j + it // 3) % 2]
            o, d = batches[k]
            got = scene.cast_rays(origins=o, directions=d, dtype=dt)
            want = expected[k, dt]
            for key in ("t_hit", "geometry_ids", "primitive_ids", "primitive_normals"):
                if not np.array_equal(got[key], want[key], equal_nan=True):
                    wrong.append((j, it, key))

    errors = _run_threads(work, 4)
    assert not errors, errors
    assert not wrong, f"{len(wrong)} of 160 casts differ from the same cast alone: {wrong[:5]}"


def test_threads_mixing_queries_and_first_packing(fast_switching):
    """Every thread starts on a scene not yet packed (a mesh's BVH is built on first use) and
    mixes the three queries."""
    batches = _batches(4, 1000, seed=2)
    reference = _scene()
    expected = [(reference.cast_rays(origins=o, directions=d)["t_hit"],
                 reference.count_intersections(origins=o, directions=d),
                 reference.list_intersections(origins=o, directions=d)["t_hit"])
                for o, d in batches]
    scene = _scene()
    wrong: list = []

    def work(j):
        for it in range(12):
            k = (j + it) % len(batches)
            o, d = batches[k]
            t, count, listed = expected[k]
            query = it % 3
            if query == 0:
                ok = np.array_equal(scene.cast_rays(origins=o, directions=d)["t_hit"], t,
                                    equal_nan=True)
            elif query == 1:
                ok = np.array_equal(scene.count_intersections(origins=o, directions=d), count)
            else:
                ok = np.array_equal(scene.list_intersections(origins=o, directions=d)["t_hit"],
                                    listed, equal_nan=True)
            if not ok:
                wrong.append((j, it, query))

    errors = _run_threads(work, 4)
    assert not errors, errors
    assert not wrong, wrong


def test_threads_rendering_get_their_own_images(fast_switching):
    from pathlib import Path

    examples = Path(__file__).resolve().parents[1] / "examples"
    descs = [pyrt.load_scene(examples / name) for name in ("showcase.toml", "torus.toml")]
    expected = [pyrt.render(desc, 48, 36).beauty.copy() for desc in descs]
    wrong: list = []

    def work(j):
        for it in range(8):
            k = (j + it) % 2
            if not np.array_equal(pyrt.render(descs[k], 48, 36).beauty, expected[k]):
                wrong.append((j, it))

    errors = _run_threads(work, 4)
    assert not errors, errors
    assert not wrong, wrong
