"""pyrt in worker processes: spawned workers get the parent's answers; a process forked after
its parent opened the OpenCL devices gets ForkedProcessError instead of a kernel that never
finishes (PoCL's CPU worker threads do not survive a fork)."""

from __future__ import annotations

import multiprocessing
import os
import pickle
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import pyrt

CHILD_DEADLINE_S = 60
# Python 3.12+ warns that forking a multi-threaded process (PoCL's threads) may deadlock the
# child: the very case these tests make sure pyrt reports instead of hanging in.
FORK_WARNING = "ignore:This process .* is multi-threaded:DeprecationWarning"


def _scene() -> pyrt.Scene:
    scene = pyrt.Scene()
    scene.add_sphere((0, 0, 5), 1.0)
    scene.add_torus(1.0, 0.25)
    return scene


def _rays(n: int = 500):
    rng = np.random.default_rng(3)
    d = rng.normal(size=(n, 3)) * [0.2, 0.2, 1.0] + [0, 0, 1.0]
    return np.tile([0.0, 0.1, -3.0], (n, 1)), d


def _in_forked_child(body) -> str:
    """Run body() in a child made by os.fork; its outcome (the exception's type and message,
    or "returned") comes back through a pipe. A child that hangs is killed at the deadline."""
    read_end, write_end = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: never return into pytest
        os.close(read_end)
        try:
            body()
            outcome = "returned"
        except BaseException as exc:  # noqa: BLE001 - reported to the parent
            outcome = f"{type(exc).__name__}: {exc}"
        os.write(write_end, outcome.encode())
        os._exit(0)
    os.close(write_end)
    deadline = time.monotonic() + CHILD_DEADLINE_S
    while os.waitpid(pid, os.WNOHANG) == (0, 0):
        if time.monotonic() > deadline:
            os.kill(pid, 9)
            os.waitpid(pid, 0)
            os.close(read_end)
            pytest.fail(f"the forked child did not finish in {CHILD_DEADLINE_S} s (a hang)")
        time.sleep(0.05)
    with os.fdopen(read_end, "rb") as f:
        return f.read().decode()


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")
@pytest.mark.filterwarnings(FORK_WARNING)
def test_a_query_in_a_process_forked_after_use_raises_instead_of_hanging():
    scene = _scene()
    o, d = _rays()
    scene.cast_rays(origins=o, directions=d)  # the parent has opened the devices
    outcome = _in_forked_child(lambda: scene.cast_rays(origins=o, directions=d))
    assert outcome.startswith("ForkedProcessError: "), outcome
    assert "spawn" in outcome
    assert f"from pid {os.getpid()}" in outcome


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")
@pytest.mark.filterwarnings(FORK_WARNING)
def test_a_renderer_made_before_the_fork_raises_in_the_child():
    from pathlib import Path

    examples = Path(__file__).resolve().parents[1] / "examples"
    renderer = pyrt.renderer.Renderer(pyrt.load_scene(examples / "torus.toml"))
    renderer.render(16, 12)
    outcome = _in_forked_child(lambda: renderer.render(16, 12))
    assert outcome.startswith("ForkedProcessError: "), outcome


def test_the_error_survives_pickling():
    """A multiprocessing pool sends a worker's exception back pickled."""
    err = pickle.loads(pickle.dumps(pyrt.ForkedProcessError(10, 11)))
    assert isinstance(err, pyrt.ForkedProcessError)
    assert isinstance(err, RuntimeError)
    assert (err.parent_pid, err.pid) == (10, 11)
    assert "pid 11" in str(err)


def _cast_in_worker(args):
    scene, o, d = args
    hits = scene.cast_rays(origins=o, directions=d)
    return hits["t_hit"], hits["geometry_ids"]


def test_spawned_workers_get_the_parents_hits():
    scene = _scene()
    o, d = _rays()
    want = scene.cast_rays(origins=o, directions=d)
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        t, ids = pool.map(_cast_in_worker, [(scene, o, d)])[0]
    np.testing.assert_array_equal(t, want["t_hit"])
    np.testing.assert_array_equal(ids, want["geometry_ids"])


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")
def test_a_fork_before_the_first_query_works():
    """No false alarm: a child forked before the parent opened any device opens its own."""
    script = textwrap.dedent("""
        import os, sys
        import numpy as np
        import pyrt
        scene = pyrt.Scene()
        scene.add_sphere((0, 0, 5), 1.0)
        o, d = np.zeros((64, 3)), np.tile([0.0, 0.0, 1.0], (64, 1))
        pid = os.fork()
        t = scene.cast_rays(origins=o, directions=d)["t_hit"]
        ok = bool(np.all(t == 4.0))
        if pid == 0:
            os._exit(0 if ok else 3)
        _, status = os.waitpid(pid, 0)
        print("parent", ok, "child status", status)
        sys.exit(0 if ok and status == 0 else 1)
    """)
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=CHILD_DEADLINE_S * 2, check=False)
    assert run.returncode == 0, run.stdout + run.stderr


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")
def test_a_callers_own_context_is_guarded_too():
    """pyrt never listed the devices itself here: the caller made the context, and pyrt's
    first query with it marks the process."""
    script = textwrap.dedent("""
        import faulthandler, os, sys
        import numpy as np
        import pyopencl as cl
        import pyrt
        ctx = cl.Context([cl.get_platforms()[0].get_devices()[0]])
        scene = pyrt.Scene()
        scene.add_sphere((0, 0, 5), 1.0)
        o, d = np.zeros((64, 3)), np.tile([0.0, 0.0, 1.0], (64, 1))
        scene.cast_rays(origins=o, directions=d, device=ctx)
        pid = os.fork()
        if pid == 0:
            faulthandler.dump_traceback_later(30, exit=True)  # a hang fails, never blocks
            try:
                scene.cast_rays(origins=o, directions=d, device=ctx)
                os._exit(3)
            except pyrt.ForkedProcessError:
                os._exit(0)
        _, status = os.waitpid(pid, 0)
        sys.exit(0 if status == 0 else 1)
    """)
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=CHILD_DEADLINE_S * 2, check=False)
    assert run.returncode == 0, run.stdout + run.stderr
