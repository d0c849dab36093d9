"""Rendering: shading against an independent float64 evaluation of POV-Ray's classic lighting,
the showcase's geometry ids against cast_rays, AOV semantics, and POV-Ray's own image."""

from __future__ import annotations

import math
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from pyrt.camera import camera_frame
from pyrt.imageio import read_image
from pyrt.renderer import Renderer, parse_aovs, render
from pyrt.scenefile import load_scene, parse_scene

ROOT = Path(__file__).resolve().parent.parent
SHOWCASE = ROOT / "examples" / "showcase.toml"

LIGHTING = """
[camera]
location = [0.5, 2.5, -6]
look_at = [0, 0.8, 0]
angle = 60
[render]
width = 40
height = 30
background = [0.1, 0.2, 0.3]
ambient_light = [0.6, 0.7, 0.8]
max_trace_level = 4
[[light]]
location = [4, 7, -5]
color = [1, 0.9, 0.8]
[[light]]
location = [-5, 3, -2]
color = [0.4, 0.5, 0.6]
fade_distance = 3
fade_power = 2
[[light]]
location = [0, 6, 3]
color = [0.2, 0.2, 0.1]
shadowless = true
[[object]]
type = "plane"
normal = [0, 1, 0]
distance = 0
color = [0.5, 0.6, 0.7]
finish = { ambient = 0.2, diffuse = 0.7, reflection = 0.4, specular = 0.3, roughness = 0.02 }
[[object]]
type = "sphere"
center = [0, 1, 0]
radius = 1
color = [0.8, 0.4, 0.2]
finish = { brilliance = 2.5, phong = 0.7, phong_size = 25, reflection = [0.3, 0.2, 0.1],
           emission = 0.05 }
[[object]]
type = "torus"
major_radius = 0.7
minor_radius = 0.2
color = [0.2, 0.8, 0.3]
finish = { ambient = [0.1, 0.0, 0.2], specular = 0.6, roughness = 0.1, reflection = 0.5 }
transform = [ { rotate = [60, 0, 0] }, { translate = [-1.8, 0.9, 0.5] } ]
[[object]]
type = "box"
corner1 = [1.3, 0, -0.4]
corner2 = [2.1, 0.8, 0.4]
color = [0.9, 0.9, 0.2]
no_shadow = true
"""


# the camera and the lights inside a closed mirror sphere: every ray meets a surface from its
# inner side, where rays leaving it meet it again (render.cl's self-skip must not apply)
INSIDE = """
[camera]
location = [0.2, 0.3, -1.2]
look_at = [0.4, -0.2, 1]
angle = 75
[render]
width = 40
height = 30
background = [0.9, 0.1, 0.9]
max_trace_level = 4
[[light]]
location = [0.5, 1.2, -0.5]
color = [1, 0.9, 0.8]
[[light]]
location = [-1, -0.5, 0.8]
color = [0.3, 0.4, 0.5]
[[object]]
type = "sphere"
center = [0, 0, 0]
radius = 2.5
color = [0.6, 0.7, 0.8]
finish = { ambient = 0.1, diffuse = 0.6, phong = 0.4, phong_size = 20, reflection = 0.5 }
[[object]]
type = "cylinder"
base = [0.6, -1, 1]
cap = [0.6, 0.4, 1]
radius = 0.3
color = [0.9, 0.3, 0.2]
finish = { reflection = 0.4, specular = 0.3, roughness = 0.05 }
[[object]]
type = "box"
corner1 = [-0.9, -1.5, 0.2]
corner2 = [-0.2, -0.6, 0.9]
color = [0.2, 0.8, 0.3]
finish = { reflection = 0.3 }
transform = [ { rotate = [0, 25, 10] } ]
"""


def reference_colour(desc, scene, casters, o, d, level, weight):
    """One ray, float64, straight from povray-semantics §4 (not the renderer's code)."""
    bg = np.array(desc.render.background)
    h = scene.cast_rays(origins=o, directions=d, tmin=1e-4, dtype=np.float64)
    if not h.hit[0]:
        return bg
    g = int(h.geometry_ids[0])
    obj = desc.objects[g]
    fin = obj.finish
    c = np.array(obj.color)
    n = h.primitive_normals[0].copy()
    if n @ d[0] > 0:
        n = -n
    p = o[0] + h.t_hit[0] * d[0]
    rgb = lambda v: np.broadcast_to(np.asarray(v, float), 3)  # noqa: E731
    col = c * rgb(fin.ambient) * np.array(desc.render.ambient_light) + c * rgb(fin.emission)
    mirror = d[0] - 2 * (d[0] @ n) * n
    for light in desc.lights:
        to = np.array(light.location) - p
        dist = np.linalg.norm(to)
        lv = to / dist
        cos = n @ lv
        if cos < 1e-10:
            continue
        if not light.shadowless and casters.test_occlusions(
                origins=p, directions=lv, tmin=1e-3, tmax=dist - 1e-3, dtype=np.float64):
            continue
        lc = np.array(light.color)
        if light.fade_power > 0:
            lc = lc * 2 / (1 + (dist / light.fade_distance) ** light.fade_power)
        col = col + fin.diffuse * cos ** fin.brilliance * c * lc
        if light.shadowless:
            continue
        if fin.phong > 0 and mirror @ lv > 0:
            col = col + fin.phong * (mirror @ lv) ** fin.phong_size * lc
        half = (lv - d[0]) / 2
        ch = half @ n / np.linalg.norm(half)
        if fin.specular > 0 and ch > 0:
            col = col + fin.specular * ch ** (1 / fin.roughness) * lc
    refl = rgb(fin.reflection)
    w = weight * refl.max()
    if refl.max() > 0 and level < desc.render.max_trace_level and w >= desc.render.adc_bailout:
        r = mirror / np.linalg.norm(mirror)
        col = col + refl * reference_colour(desc, scene, casters, p[None], r[None], level + 1, w)
    return col


def povray_pixel_ray(desc, w, h, i, j):
    f = camera_frame(desc.camera, w, h)
    x0, y0 = (i + 0.5) / w - 0.5, 0.5 - (j + 0.5) / h
    v = f.direction + x0 * f.right + y0 * f.up
    return f.location[None], (v / np.linalg.norm(v))[None]


@pytest.mark.parametrize("scene_text", [LIGHTING, INSIDE], ids=["outside", "inside"])
def test_shading_matches_an_independent_evaluation(dtype, rng, scene_text):
    desc = parse_scene(scene_text)
    w, h = desc.render.width, desc.render.height
    result = render(desc, dtype=dtype)
    scene, casters = desc.build(), desc.build(shadow_casters_only=True)
    pixels = [(int(i), int(j)) for i, j in zip(rng.integers(0, w, 90), rng.integers(0, h, 90))]
    errors = []
    for i, j in pixels:
        o, d = povray_pixel_ray(desc, w, h, i, j)
        want = reference_colour(desc, scene, casters, o, d, 1, 1.0)
        errors.append(np.abs(result.beauty[j, i] - want).max())
    errors = np.array(errors)
    # float32 colour arithmetic in the kernel; float32 geometry may move a shadow edge
    assert np.median(errors) < 1e-5
    limit = 1e-4 if dtype == np.float64 else 1e-3
    assert np.mean(errors < limit) >= (1.0 if dtype == np.float64 else 0.97), errors.max()


def test_float32_rays_leaving_a_surface_never_meet_it_again():
    """A float32 hit point lies up to an ulp off its surface, so a shadow or mirror ray from it
    could cross that surface again a little beyond t_min where the exact ray cannot (grazing
    floor pixels near the horizon were shadow acne before render.cl left such objects out of
    those rays): the float32 image is the float64 one."""
    desc = load_scene(SHOWCASE)
    single = render(desc, 1024, 768, dtype=np.float32, aovs=()).beauty
    double = render(desc, 1024, 768, dtype=np.float64, aovs=()).beauty
    differ = np.abs(single - double).max(axis=-1) > 1 / 255
    assert differ.sum() == 0, np.argwhere(differ)[:10]


@pytest.mark.parametrize("n_lanes", [8, 16], ids=["4x2-tiles", "4x4-tiles"])
def test_showcase_geometry_ids_match_cast_rays(n_lanes, monkeypatch):
    """Every pixel's ids equal a flat cast_rays batch's, with the image's packets as tiles of
    either shape (the lane count a device gets depends on its SIMD width: both run here)."""
    import pyrt.renderer as pr

    monkeypatch.setattr(pr, "lanes", lambda cd, precision="float32": n_lanes)
    desc = load_scene(SHOWCASE)
    w, h = 96, 72
    result = render(desc, w, h)
    f = camera_frame(desc.camera, w, h)
    jj, ii = np.mgrid[0:h, 0:w]
    x0, y0 = (ii + 0.5) / w - 0.5, 0.5 - (jj + 0.5) / h
    dirs = f.direction + x0[..., None] * f.right + y0[..., None] * f.up
    dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
    hits = desc.build().cast_rays(origins=f.location, directions=dirs, tmin=1e-4)
    np.testing.assert_array_equal(result.geometry_id, hits.geometry_ids)
    np.testing.assert_array_equal(result.primitive_id, hits.primitive_ids)
    assert set(np.unique(result.geometry_id)) == {-1, *range(len(desc.objects))}


def test_aovs_distance_normal_ids_alpha():
    desc = parse_scene('[camera]\nlocation = [0, 0, -5]\nlook_at = [0, 0, 0]\nangle = 40\n'
                       '[render]\nwidth = 21\nheight = 15\n'
                       '[[object]]\ntype = "sphere"\ncenter = [0, 0, 0]\nradius = 1\n')
    r = render(desc, dtype=np.float64)
    # the centre pixel looks straight at the sphere: distance 5 − 1, normal −z
    assert r.distance[7, 10] == pytest.approx(4.0, abs=1e-6)
    np.testing.assert_allclose(r.normal[7, 10], [0, 0, -1], atol=1e-6)
    bg = r.geometry_id == -1
    assert bg[0, 0] and not bg[7, 10]
    assert np.all(np.isinf(r.distance[bg])) and np.all(r.alpha[bg] == 0)
    assert np.all(r.alpha[~bg] == 1) and np.all(r.primitive_id[bg] == -1)
    assert np.all(r.normal[bg] == 0)
    np.testing.assert_allclose(np.linalg.norm(r.normal[~bg], axis=-1), 1, atol=1e-5)
    # distance is Euclidean from the camera: |P − location| with P on the sphere
    f = camera_frame(desc.camera, 21, 15)
    for j, i in np.argwhere(~bg)[::7]:
        _, d = povray_pixel_ray(desc, 21, 15, i, j)
        p = f.location + r.distance[j, i] * d[0]
        assert np.linalg.norm(p) == pytest.approx(1.0, abs=1e-5)
    # normals face the camera (a camera inside the sphere sees the flipped normal)
    inside = parse_scene('[camera]\nlocation = [0, 0, 0]\nlook_at = [0, 0, 1]\n'
                         '[render]\nwidth = 5\nheight = 5\n'
                         '[[object]]\ntype = "sphere"\ncenter = [0, 0, 0]\nradius = 2\n')
    np.testing.assert_allclose(render(inside).normal[2, 2], [0, 0, -1], atol=1e-6)


def test_aov_names_are_checked():
    assert parse_aovs("primitive_id, distance") == ("distance", "primitive_id")
    with pytest.raises(ValueError, match="unknown AOV 'depth'"):
        parse_aovs("depth")


def test_render_size_overrides_and_validation():
    desc = parse_scene(LIGHTING)
    assert render(desc, 8, 6).beauty.shape == (6, 8, 3)
    with pytest.raises(ValueError, match="width"):
        render(desc, 0, 6)
    with pytest.raises(TypeError, match="height"):
        render(desc, 8, 6.5)


def test_block_size_does_not_change_the_image(monkeypatch):
    desc = load_scene(SHOWCASE)
    whole = render(desc, 40, 30).beauty
    import pyrt.renderer as pr

    monkeypatch.setattr(pr, "BLOCK_PIXELS", 97)
    np.testing.assert_array_equal(render(desc, 40, 30).beauty, whole)


def test_empty_scene_is_background_only():
    r = render(parse_scene("[render]\nwidth = 4\nheight = 3\nbackground = [0.25, 0.5, 0.75]\n"))
    np.testing.assert_array_equal(r.beauty, np.broadcast_to([0.25, 0.5, 0.75], (3, 4, 3)))
    assert r.stats.rays == 12 and np.all(r.alpha == 0)


def run_povray(pov: Path, out: Path, w: int, h: int, tmp: Path) -> np.ndarray:
    """POV-Ray 3.7 as povray-semantics §9 runs it: its own INI, an empty HOME, linear 16 bits."""
    ini = tmp / "batch.ini"
    ini.write_text("Display=off\nAntialias=off\nOutput_File_Type=N\nBits_Per_Color=16\n"
                   "File_Gamma=1.0\nVerbose=off\nPause_When_Done=off\n")
    (tmp / "home").mkdir(exist_ok=True)
    env = {**os.environ, "HOME": str(tmp / "home"), "POVINI": str(ini)}
    proc = subprocess.run(["povray", f"+I{pov}", f"+O{out}", f"+W{w}", f"+H{h}", "-D", "-A",
                           "+FN16", "File_Gamma=1.0", "+WT2", "-GS", "-GR"], env=env,
                          capture_output=True, text=True, timeout=120, cwd=tmp)
    assert proc.returncode == 0, proc.stderr[-2000:]
    pixels, _ = read_image(out)
    return pixels.astype(np.float64) / 65535


@pytest.mark.povray
@pytest.mark.skipif(shutil.which("povray") is None, reason="make test installs povray")
def test_showcase_matches_povray(tmp_path, dtype):
    w, h = 160, 120
    pov = run_povray(ROOT / "tests" / "data" / "showcase.pov", tmp_path / "pov.png", w, h,
                     tmp_path)
    ours = np.clip(render(load_scene(SHOWCASE), w, h, dtype=dtype).beauty, 0, 1)
    err = np.abs(ours - pov).max(axis=-1)
    lsb = 1 / 65535
    if dtype == np.float64:
        assert err.max() <= 2 * lsb, err.max() / lsb
    else:  # float32 geometry may move a few far-horizon or silhouette pixels
        assert np.mean(err <= 2 * lsb) >= 0.999
        assert np.median(err) <= lsb


def test_results_held_are_never_written_again_and_dropped_ones_are_reused():
    desc = load_scene(SHOWCASE)
    r = Renderer(desc)
    first = r.render(40, 30)
    before = {k: getattr(first, k).copy() for k in ("beauty", "alpha", "distance", "normal")}
    desc.camera.location = [1.0, 2.5, -8.0]  # a different image
    second = r.render(40, 30)
    for k, want in before.items():
        np.testing.assert_array_equal(getattr(first, k), want)
        assert not np.shares_memory(getattr(first, k), getattr(second, k))
    assert not np.array_equal(first.beauty, second.beauty)
    where = second.beauty.__array_interface__["data"][0]
    del second
    third = r.render(40, 30)  # the pages of a result nobody holds are reused
    assert third.beauty.__array_interface__["data"][0] == where
    np.testing.assert_array_equal(third.beauty, Renderer(desc).render(40, 30).beauty)


def test_renderer_reuses_its_programs():
    r = Renderer(parse_scene(LIGHTING))
    a = r.render(10, 8)
    b = r.render(10, 8)
    np.testing.assert_array_equal(a.beauty, b.beauty)
    assert math.isfinite(a.stats.mrays_per_second)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_aovs_not_asked_for_are_not_computed_and_change_nothing(dtype):
    """render(aovs=...) leaves the other AOVs None; beauty, alpha and the AOVs it does compute
    are those of a render with every AOV (odd size: partial packets and no tiles)."""
    r = Renderer(load_scene(SHOWCASE), dtype=dtype)
    full = r.render(101, 77)
    some = r.render(101, 77, aovs="geometry_id,normal")
    none = r.render(101, 77, aovs=())
    for res in (some, none):
        np.testing.assert_array_equal(res.beauty, full.beauty)
        np.testing.assert_array_equal(res.alpha, full.alpha)
    np.testing.assert_array_equal(some.geometry_id, full.geometry_id)
    np.testing.assert_array_equal(some.normal, full.normal)
    assert some.distance is None and some.primitive_id is None
    assert all(getattr(none, n) is None for n in ("distance", "normal", "geometry_id",
                                                    "primitive_id"))
    assert none.stats.rays == full.stats.rays
    with pytest.raises(ValueError, match="did not compute the distance"):
        some.aovs("distance")
