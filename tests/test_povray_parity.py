"""Parity with POV-Ray 3.7 itself (issue 6): every scene of tests/scenes/ and examples/,
rendered by both backends at the scene's size and compared pixel by pixel."""

from __future__ import annotations

import functools
import shutil
from pathlib import Path

import pytest

from pyrt.compare import compare_results
from pyrt.povray_backend import render_povray
from pyrt.renderer import render
from pyrt.scenefile import load_scene

ROOT = Path(__file__).resolve().parent.parent
SCENES = sorted((ROOT / "tests" / "scenes").glob("*.toml"))
EXAMPLES = sorted((ROOT / "examples").glob("*.toml"))
EXAMPLE_SIZE = (256, 192)  # the examples are 800x600: smaller here to keep the suite quick

pytestmark = [pytest.mark.povray,
              pytest.mark.skipif(shutil.which("povray") is None,
                                 reason="make test installs povray")]


@functools.lru_cache(maxsize=None)
def povray_result(path: Path):
    desc = load_scene(path)
    w, h = EXAMPLE_SIZE if path in EXAMPLES else (desc.render.width, desc.render.height)
    return render_povray(desc, w, h, aovs=("distance", "normal", "geometry_id"))


def test_the_suite_covers_what_the_issue_names():
    assert len(SCENES) >= 10
    kinds = {o.type for p in SCENES for o in load_scene(p).objects}
    assert kinds == {"sphere", "plane", "box", "cylinder", "cone", "disc", "torus", "triangle",
                     "mesh", "instance", "infinite_cylinder", "infinite_cone"}
    cams = {load_scene(p).camera.type for p in SCENES}
    assert cams == {"perspective", "orthographic", "spherical"}
    sizes = [(load_scene(p).render.width, load_scene(p).render.height) for p in SCENES]
    assert all(w % 2 and h % 2 for w, h in sizes)  # odd sizes: no symmetric pixel centre luck


@pytest.mark.parametrize("path", SCENES + EXAMPLES, ids=lambda p: p.stem)
def test_matches_povray(path, dtype):
    pov = povray_result(path)
    ours = render(load_scene(path), pov.stats.width, pov.stats.height, dtype=dtype)
    report = compare_results(ours, pov)
    ids = report["geometry_id"]
    assert ids["off_silhouette"] == 0, ids
    assert ids["agreement"] >= 0.9999, ids
    assert report["distance_rel_error"]["p99_9"] <= 1e-5, report["distance_rel_error"]
    assert report["normal_angle_rad"]["p99_9"] <= 1e-3, report["normal_angle_rad"]
    assert report["beauty"]["within_2_of_255"] >= 0.999, report["beauty"]


def test_a_wrong_model_is_caught(dtype):
    """Negative controls: the same comparison fails for a model that ignores brilliance on one
    sphere, and for a camera turned by 0.05°, so the thresholds above can fail."""
    path = ROOT / "tests" / "scenes" / "finishes.toml"
    pov = povray_result(path)
    desc = load_scene(path)
    desc.objects[1].finish.brilliance = 1.0
    report = compare_results(render(desc, dtype=dtype), pov)
    assert report["beauty"]["within_2_of_255"] < 0.999
    desc = load_scene(path)
    desc.camera.angle += 0.05
    report = compare_results(render(desc, dtype=dtype), pov)
    assert report["geometry_id"]["off_silhouette"] > 0 or report["geometry_id"]["agreement"] < 0.9999
    assert report["distance_rel_error"]["p99_9"] > 1e-5
