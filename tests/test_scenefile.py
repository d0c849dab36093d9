"""Scene files: the object model, the TOML round trip, and every bad-input message."""

from __future__ import annotations

import inspect
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest

import pyrt
from pyrt import scenefile as sf

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

GOOD = """
[camera]
location = [0, 2, -6]
look_at  = [0, 0.5, 0]
angle    = 55

[render]
width = 64
height = 48
background = [0.1, 0.1, 0.15]

[[light]]
location = [5, 10, -5]

[[object]]
type = "sphere"
name = "ball"
center = [0, 1, 0]
radius = 1
color = [0.9, 0.2, 0.2]
finish = { ambient = 0.1, diffuse = 0.6, brilliance = 1, phong = 0.5, phong_size = 40,
           specular = 0, roughness = 0.05, reflection = 0 }
transform = [ { scale = [1, 0.5, 1] }, { rotate = [0, 45, 0] }, { translate = [1, 0, 0] } ]
"""


def same(a, b) -> bool:
    """Deep equality of two descriptions (numpy arrays compared by value)."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(np.asarray(a), np.asarray(b))
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if hasattr(a, "__dataclass_fields__"):
        return type(a) is type(b) and all(same(getattr(a, f.name), getattr(b, f.name))
                                          for f in fields(a) if f.name != "path")
    return a == b


def test_the_issue_example_loads_with_povray_defaults():
    d = sf.parse_scene(GOOD)
    assert d.camera.angle == 55 and d.camera.up is None and d.camera.sky == (0, 1, 0)
    assert d.render.max_trace_level == 5 and d.render.ambient_light == (1, 1, 1)
    assert d.lights[0].color == (1, 1, 1)
    ball = d.objects[0]
    assert ball.type == "sphere" and ball.name == "ball" and ball.params["radius"] == 1
    assert ball.finish.phong == 0.5 and ball.finish.emission == 0
    # transform in written order, POV-Ray's meaning: p' = T·Ry·S·p
    m = ball.matrix()
    want = pyrt.math.chain(pyrt.math.scale([1, 0.5, 1]), pyrt.math.povray_rotate([0, 45, 0]),
                           pyrt.math.translate([1, 0, 0]))
    np.testing.assert_allclose(m, want)
    np.testing.assert_allclose(m @ [1, 0, 0, 1], [1 + np.sqrt(0.5), 0, -np.sqrt(0.5), 1])


def test_defaults_follow_povray_37():
    obj = sf.parse_scene('[[object]]\ntype = "torus"\nmajor_radius = 2\nminor_radius = 0.5\n')
    o = obj.objects[0]
    assert o.color == (0, 0, 0)  # POV-Ray's default pigment is black
    f = o.finish
    assert (f.ambient, f.diffuse, f.brilliance, f.phong, f.phong_size, f.specular,
            f.roughness, f.reflection) == (0.1, 0.6, 1.0, 0.0, 40.0, 0.0, 0.05, 0.0)
    assert obj.render.adc_bailout == pytest.approx(1 / 255)


def test_schema_matches_the_add_methods():
    for kind, params in sf.OBJECT_PARAMS.items():
        sig = inspect.signature(getattr(pyrt.Scene, f"add_{kind}"))
        names = [p for p in sig.parameters if p not in ("self", "transform", "name")]
        assert list(params) == names, kind
        for p, (_, required) in params.items():
            assert required == (sig.parameters[p].default is inspect.Parameter.empty), p


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.toml")), ids=lambda p: p.name)
def test_examples_round_trip(path, tmp_path):
    d = sf.load_scene(path)
    out = tmp_path / "again.toml"
    sf.save_scene(d, out)
    again = sf.load_scene(out)
    assert same(d, again)
    assert sf.dumps_scene(again) == out.read_text()


def test_round_trip_keeps_every_field():
    d = sf.parse_scene(GOOD)
    d.camera.type = "orthographic"
    d.camera.up, d.camera.right, d.camera.direction = (0, 2, 0), (3, 0, 0), (0, 0, 0.5)
    d.lights.append(sf.Light(location=(1, 2, 3), color=(0.1, 0.2, 0.3), fade_distance=4.0,
                             fade_power=2.0, shadowless=True))
    d.objects.append(sf.SceneObject("mesh", {"vertices": np.eye(3), "faces":
                                             np.array([[0, 1, 2]])}, name='a "quoted" name',
                                    no_shadow=True, transform=[{"matrix": [2, 0, 0, 0, 1, 0.5, 0, 0, 3, 1, 2, 3]}],
                                    finish=sf.Finish(ambient=(0.1, 0.2, 0.3), emission=0.5)))
    d.objects.append(sf.SceneObject("cylinder", {"base": (0, 0, 0), "cap": (0, 1, 0),
                                                 "radius": 0.1 + 0.2, "open": True}))
    again = sf.parse_scene(sf.dumps_scene(d))
    assert same(d, again)
    assert again.objects[2].params["radius"] == 0.1 + 0.2  # floats survive bit for bit


def test_spherical_camera_round_trips_with_its_spans():
    d = sf.parse_scene('[camera]\ntype = "spherical"\nangle = [360, 120]\nlook_at = [1, 0, 3]\n')
    assert d.camera.angle == (360.0, 120.0)
    again = sf.parse_scene(sf.dumps_scene(d))
    assert again.camera == d.camera
    one = sf.parse_scene('[camera]\ntype = "spherical"\nangle = 200\n')
    assert one.camera.angle == 200.0 and sf.spherical_angles(one.camera) == (200.0, 100.0)
    assert sf.spherical_angles(sf.parse_scene('[camera]\ntype = "spherical"\n').camera) == (
        360.0, 180.0)


def error_of(text: str) -> str:
    with pytest.raises(sf.SceneFileError) as info:
        sf.parse_scene(text, path="scene.toml")
    return str(info.value)


BASE = '[[object]]\ntype = "sphere"\nname = "ball"\ncenter = [0, 1, 0]\n'


@pytest.mark.parametrize(("text", "expected"), [
    ("[camera\n", "scene.toml: TOML syntax error"),
    ('[[object]]\ntype = "blob"\n', "scene.toml: object 0: type: unknown object type 'blob'"),
    (BASE + "radius = 1\nradiuss = 2\n", "object 0 ('ball'): radiuss: unknown key for a sphere"),
    (BASE + 'radius = "big"\n', "object 0 ('ball'): radius: expected a number, got a string"),
    (BASE, "object 0 ('ball'): radius: missing"),
    (BASE + "radius = -1\n", "object 0 ('ball'): radius must be > 0, got -1.0"),
    (BASE + "radius = 1\ncolor = [1, 0]\n", "object 0 ('ball'): color: expected a list of 3"),
    (BASE + "radius = 1\nfinish = { shiny = 1 }\n", "object 0 ('ball'): shiny: unknown key in "
                                                    "finish"),
    (BASE + "radius = 1\nfinish = { roughness = 0 }\n", "finish.roughness: must be > 0"),
    (BASE + "radius = 1\ntransform = [ { spin = [0, 1, 0] } ]\n", "transform[0]: unknown step"),
    (BASE + "radius = 1\ntransform = [ { scale = 0 } ]\n", "transform[0].scale"),
    (BASE + "radius = 1\ntransform = [ { matrix = [1, 0, 0] } ]\n", "POV-Ray's 12 numbers"),
    (BASE + "radius = 1\n[[object]]\ntype = \"box\"\ncorner1 = [0, 0, 0]\ncorner2 = [1, 0, 1]\n",
     "object 1: corner1 and corner2 must differ"),
    ('[[object]]\ntype = "cylinder"\nbase = [0, 0, 0]\ncap = [0, 0, 0]\nradius = 1\n',
     "object 0: base and cap must differ"),
    ('[[object]]\ntype = "mesh"\nvertices = [[0, 0, 0]]\nfaces = [[0, 0, 1]]\n',
     "object 0: faces[0] = [0, 0, 1] indexes outside the 1 vertices"),
    ('[[object]]\ntype = "mesh"\nfile = "bunny.obj"\n',
     "scene.toml: object 0: mesh file 'bunny.obj' does not exist"),
    ('[[object]]\ntype = "mesh"\nfile = "a.obj"\nfaces = [[0, 1, 2]]\n',
     "object 0: faces: a mesh from a file takes no inline vertices or faces"),
    ('[[object]]\ntype = "mesh"\nvertices = [[0, 0, 0]]\n', "object 0: faces: missing"),
    ("[camera]\nangle = 180\n", "scene.toml: [camera]: angle: must be between 0 and 180"),
    ("[camera]\nkind = 1\n", "[camera]: kind: unknown key in [camera]"),
    ('[camera]\ntype = "fisheye"\n',
     "[camera]: type: expected one of 'perspective', 'orthographic', 'spherical'"),
    ("[camera]\nangle = [60, 40]\n",
     "[camera]: angle: a perspective camera takes one number (the horizontal field of view)"),
    ('[camera]\ntype = "spherical"\nangle = [360, 90, 1]\n',
     "[camera]: angle: expected a number, or [h, v] for a spherical camera, got a list of 3"),
    ('[camera]\ntype = "spherical"\nangle = [360, 200]\n',
     "[camera]: angle: a spherical camera's vertical span must be in (0, 180]"),
    ('[camera]\ntype = "spherical"\nangle = 720\n',
     "[camera]: angle: a spherical camera's horizontal span must be in (0, 360]"),
    ("[camera]\nlook_at = [0, 0, 0]\n", "look_at: must differ from location"),
    ("[render]\nwidth = 0\n", "[render]: width: must be between 1 and 65536"),
    ("[render]\nwidth = 1.5\n", "[render]: width: expected an integer"),
    ("[[light]]\ncolor = [1, 1, 1]\n", "light 0: location: missing"),
    ("[lights]\n", "unknown table 'lights'"),
    ("camera = 3\n", "[camera]: camera: expected a table"),
])
def test_bad_scene_files_name_file_object_and_field(text, expected):
    assert expected in error_of(text)


def test_missing_file_is_reported(tmp_path):
    with pytest.raises(sf.SceneFileError, match="no such file"):
        sf.load_scene(tmp_path / "nope.toml")
    with pytest.raises(sf.SceneFileError, match="is a directory"):
        sf.load_scene(tmp_path)


def test_build_gives_geometry_ids_in_file_order():
    d = sf.load_scene(EXAMPLES / "showcase.toml")
    scene = d.build()
    assert len(scene) == len(d.objects)
    assert [o.kind for o in scene.objects] == [o.type for o in d.objects]
    # every primitive POV-Ray names (the unbounded ones and instances have scenes of their own)
    assert {o.type for o in d.objects} == set(sf.OBJECT_PARAMS) - {"instance", "infinite_cylinder",
                                                                  "infinite_cone"}
