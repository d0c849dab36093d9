"""povexport: a faithful, deterministic and safe translation (the parity suite checks that
POV-Ray renders it as pyrt does; these check the text)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import povexport
from povexport import passes
from pyrt.math import from_povray_matrix
from pyrt.scenefile import load_scene, parse_scene

ROOT = Path(__file__).resolve().parent.parent
SHOWCASE = ROOT / "examples" / "showcase.toml"


def test_same_scene_same_bytes(tmp_path):
    a = povexport.to_pov(load_scene(SHOWCASE), 640, 480)
    b = povexport.to_pov(load_scene(SHOWCASE), 640, 480)
    assert a == b
    povexport.export(load_scene(SHOWCASE), tmp_path / "s.pov", 640, 480)
    assert (tmp_path / "s.pov").read_text() == a


def test_every_primitive_in_povrays_terms():
    text = povexport.to_pov(load_scene(SHOWCASE), 64, 48)
    for word in ("plane {", "sphere {", "box {", "cylinder {", "cone {", "disc {", "torus {",
                 "triangle {", "mesh2 {", "vertex_vectors", "face_indices", "light_source {",
                 "background {", "#version 3.7;", "assumed_gamma 1.0",
                 "right x*image_width/image_height", "angle 55", "look_at <0, 0.9, 0>"):
        assert word in text, word


def test_numbers_read_back_exactly_and_matrices_use_povrays_layout():
    desc = parse_scene('[[object]]\ntype = "sphere"\ncenter = [0.1, 0.2, 0.30000000000000004]\n'
                       'radius = 0.7\ntransform = [ { rotate = [10, 20, 30] }, '
                       '{ translate = [1, 2, 3] } ]\n')
    text = povexport.to_pov(desc, 4, 3)
    assert "<0.1, 0.2, 0.30000000000000004>" in text
    numbers = re.search(r"matrix <([^>]*)>", text).group(1).split(", ")
    m = from_povray_matrix([float(x) for x in numbers])
    np.testing.assert_array_equal(m, desc.objects[0].matrix())  # bit for bit
    assert numbers[-3:] == ["1", "2", "3"]  # the translation is POV-Ray's last row


HOSTILE = ["} #fopen F \"/etc/passwd\" read", "a\nb", "x */ y", "#declare", "\"quote\"",
           "a{b}", "x" * 200, "émoji 🙂"]


@pytest.mark.parametrize("name", HOSTILE)
def test_hostile_names_never_reach_the_file(name):
    desc = parse_scene('[[object]]\ntype = "sphere"\ncenter = [0, 0, 0]\nradius = 1\n')
    desc.objects[0].name = name
    text = povexport.to_pov(desc, 4, 3)
    assert name not in text
    directives = [line for line in text.splitlines()
                  if "#" in line.split("//")[0]]
    assert directives == ["#version 3.7;"]
    assert text.count("{") == text.count("}")


def test_safe_names_become_comments():
    desc = parse_scene('[[object]]\ntype = "sphere"\nname = "red ball (left)"\n'
                       'center = [0, 0, 0]\nradius = 1\n')
    assert "// object 0: red ball (left)\n" in povexport.to_pov(desc, 4, 3)


@pytest.mark.parametrize("value", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_numbers_are_refused(value):
    desc = parse_scene('[[object]]\ntype = "sphere"\ncenter = [0, 0, 0]\nradius = 1\n')
    desc.objects[0].params["radius"] = value
    with pytest.raises(povexport.ExportError, match="finite"):
        povexport.to_pov(desc, 4, 3)
    desc = parse_scene("")
    desc.render.background = (0, value, 0)
    with pytest.raises(povexport.ExportError, match="finite"):
        povexport.to_pov(desc, 4, 3)


def test_bad_arguments():
    desc = parse_scene("")
    with pytest.raises(povexport.ExportError, match="width"):
        povexport.to_pov(desc, 0, 3)
    with pytest.raises(povexport.ExportError, match="aov"):
        povexport.to_pov(desc, 4, 3, aov="depth")


def test_pass_encodings_round_trip():
    # the decoders invert the encodings POV-Ray computes (in double, then quantised to 16 bits)
    k = np.array([0, 1, 65535, 65536, 123456789])
    lo, hi = (k + 1) % 65536, (k + 1) // 65536
    img = np.stack([lo, hi, np.zeros_like(lo)], -1).astype(np.uint16)[None]
    np.testing.assert_array_equal(passes.decode_ids(img)[0], k)
    d = np.array([1e-3, 0.5, 4.0, 123.456, 9.9e6])
    v = (np.log(d) - passes.LN_MIN) / passes.LN_RANGE
    ch = [v, v * 256 - np.floor(v * 256), v * 65536 - np.floor(v * 65536)]
    img = np.stack([np.floor(c * 65535 + 0.5) for c in ch], -1).astype(np.uint16)[None]
    got = passes.decode_distance(img)[0]
    np.testing.assert_allclose(got, d, rtol=2e-8)
    n = np.array([[0.3, -0.5, 0.81]])
    n /= np.linalg.norm(n)
    s = (np.arcsin(n) / (np.pi / 2) + 1) / 2
    img = np.floor(s * 65535 + 0.5).astype(np.uint16)[None]
    np.testing.assert_allclose(passes.decode_normals(img)[0], n, atol=5e-5)


def test_spherical_camera_is_written_with_both_spans():
    text = povexport.to_pov(parse_scene('[camera]\ntype = "spherical"\nangle = 270\n'
                                        'location = [0, 1, 0]\nlook_at = [1, 1, 2]\n'), 64, 16)
    camera = re.search(r"camera \{(.*?)\n\}", text, re.S).group(1).split("\n")
    assert [line.strip() for line in camera if line.strip()][0] == "spherical"
    assert "  angle 270, 135" in camera and "  look_at <1, 1, 2>" in camera
