"""Camera rays against POV-Ray 3.7's formulas (povray-semantics §2), written here independently:
pixel centres, row 0 at the top, angle across right, look_at/sky re-aiming, orthographic."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest

import pyrt
from pyrt.camera import camera_frame, camera_rays
from pyrt.scenefile import Camera


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def expected_rays(loc, d, r, u, w, h, ortho):
    """Per pixel, as tracepixel.cpp does it: x += 0.5, y −= 0.5 on the integer pixel, then
    y0 = ((H − 1) − y)/H − 0.5 (the same centre, reached another way)."""
    out = np.empty((h, w, 6))
    for j in range(h):
        for i in range(w):
            x, y = i + 0.5, j - 0.5
            x0 = x / w - 0.5
            y0 = ((h - 1) - y) / h - 0.5
            s = x0 * np.asarray(r) + y0 * np.asarray(u)
            if ortho:
                out[j, i] = [*(np.asarray(loc) + s), *unit(d)]
            else:
                out[j, i] = [*loc, *unit(np.asarray(d) + s)]
    return out


def povray_frame(cam: Camera, w, h):
    """The frame POV-Ray ends with, computed with rotations instead of cross products."""
    loc = np.asarray(cam.location, float)
    d = np.asarray(cam.direction or (0, 0, 1), float)
    u = np.asarray(cam.up or (0, 1, 0), float)
    r = np.asarray(cam.right or (w / h, 0, 0), float)
    if cam.angle is not None:
        d = unit(d) * np.linalg.norm(r) / 2 / math.tan(math.radians(cam.angle) / 2)
    if cam.look_at is not None:
        # with sky = y: yaw about y then pitch about the new x (left-handed, y up)
        f = unit(np.asarray(cam.look_at, float) - loc)
        assert tuple(cam.sky) == (0.0, 1.0, 0.0)
        yaw = math.atan2(f[0], f[2])
        pitch = math.asin(-f[1])
        fwd = np.array([math.sin(yaw) * math.cos(pitch), -math.sin(pitch),
                        math.cos(yaw) * math.cos(pitch)])
        right = np.array([math.cos(yaw), 0.0, -math.sin(yaw)])
        upv = np.array([math.sin(yaw) * math.sin(pitch), math.cos(pitch),
                        math.cos(yaw) * math.sin(pitch)])
        handed = np.linalg.det(np.stack([r, u, d]))  # = (u × d)·r
        d = np.linalg.norm(d) * fwd
        u = np.linalg.norm(u) * upv
        r = math.copysign(np.linalg.norm(r), handed) * right
    return loc, d, r, u


CAMERAS = [
    (Camera(), 7, 5),
    (Camera(location=(1, 2, 3), direction=(0, 0, 2), up=(0, 1.5, 0), right=(2, 0, 0)), 9, 4),
    (Camera(location=(0, 2, -6), look_at=(0, 0.5, 0), angle=55), 11, 7),
    (Camera(location=(3, 1, -4), look_at=(-1, 0.2, 2), angle=30), 8, 13),
    (Camera(location=(-2, 5, 1), look_at=(1, 0, 2), angle=100), 5, 5),
    (Camera(right=(-1.2, 0, 0), look_at=(0, 0, 5)), 6, 5),  # right-handed
    (Camera(type="orthographic", location=(0, 3, -5), look_at=(0, 0, 0)), 9, 6),
    (Camera(type="orthographic", location=(1, 1, -3), look_at=(0, 0, 0), angle=40), 7, 7),
    (Camera(type="orthographic", up=(0, 4, 0), right=(6, 0, 0), location=(0, 0, -10)), 6, 4),
]


def test_frame_steps_match_an_independent_model():
    for cam, w, h in CAMERAS:
        if cam.type == "orthographic":
            continue
        f = camera_frame(cam, w, h)
        loc, d, r, u = povray_frame(cam, w, h)
        for got, want in ((f.location, loc), (f.direction, d), (f.right, r), (f.up, u)):
            np.testing.assert_allclose(got, want, atol=1e-12)


@pytest.mark.parametrize(("cam", "w", "h"), CAMERAS,
                         ids=[f"{c.type[:5]}-{w}x{h}" for c, w, h in CAMERAS])
def test_rays_are_povray_pixel_centres(cam, w, h, dtype):
    f = camera_frame(cam, w, h)
    want = expected_rays(f.location, f.direction, f.right, f.up, w, h, f.orthographic)
    got = camera_rays(f, w, h, dtype=dtype).reshape(h, w, 6)
    tol = 2e-6 if dtype == np.float32 else 1e-14
    np.testing.assert_allclose(got, want, atol=tol * max(1.0, np.abs(want).max()))


def test_horizontal_field_of_view_is_the_angle_across_right():
    # pixel centres sit half a pixel inside the image edges: the outermost pair of columns
    # spans 2·atan(tan(A/2)·(W − 1)/W)
    w, h, angle = 101, 31, 55.0
    f = camera_frame(Camera(location=(0, 0, 0), look_at=(0, 0, 1), angle=angle), w, h)
    rays = camera_rays(f, w, h, dtype=np.float64).reshape(h, w, 6)
    left, right = rays[h // 2, 0, 3:], rays[h // 2, -1, 3:]
    got = math.degrees(math.acos(float(left @ right)))
    want = 2 * math.degrees(math.atan(math.tan(math.radians(angle / 2)) * (w - 1) / w))
    assert got == pytest.approx(want, abs=1e-9)
    # the centre pixel of an odd-sized image looks exactly at look_at
    np.testing.assert_allclose(rays[h // 2, w // 2, 3:], [0, 0, 1], atol=1e-15)


def test_row_zero_is_the_top_and_column_zero_the_left():
    f = camera_frame(Camera(location=(0, 0, -5), look_at=(0, 0, 0), angle=60), 4, 4)
    rays = camera_rays(f, 4, 4, dtype=np.float64).reshape(4, 4, 6)
    assert rays[0, 0, 4] > 0 and rays[-1, 0, 4] < 0      # up is +y at the top row
    assert rays[0, 0, 3] < 0 and rays[0, -1, 3] > 0      # +x is to the right (left-handed)


def test_orthographic_with_angle_spans_the_look_at_distance():
    # width = 2·|look_at − location|·tan(A/2) (povray-semantics §2, step 4)
    f = camera_frame(Camera(type="orthographic", location=(0, 0, -4), look_at=(0, 0, 0),
                            angle=60), 10, 5)
    assert np.linalg.norm(f.right) == pytest.approx(2 * 4 * math.tan(math.radians(30)))
    assert np.linalg.norm(f.up) == pytest.approx(np.linalg.norm(f.right) / 2)


def test_block_of_pixels_equals_the_same_rows_of_the_whole_image():
    f = camera_frame(Camera(location=(0, 1, -3), look_at=(0, 0, 0), angle=45), 13, 9)
    whole = camera_rays(f, 13, 9)
    part = camera_rays(f, 13, 9, first_pixel=20, count=50)
    np.testing.assert_array_equal(part, whole[20:70])


def test_degenerate_cameras_are_refused():
    with pytest.raises(ValueError, match="sky"):
        camera_frame(Camera(location=(0, 0, 0), look_at=(0, 5, 0)), 4, 3)
    with pytest.raises(ValueError, match="outside"):
        camera_rays(camera_frame(Camera(), 4, 3), 4, 3, first_pixel=10, count=5)


# ---- the spherical camera (POV-Ray's `spherical angle h, v`) --------------------------------

def pixel_angles(w, h, h_deg, v_deg):
    """Longitude and latitude (radians) of each pixel centre, (h, w) arrays."""
    i, j = np.meshgrid(np.arange(w), np.arange(h))
    return ((i + 0.5) / w - 0.5) * math.radians(h_deg), (0.5 - (j + 0.5) / h) * math.radians(v_deg)


def povray_axis_rotation(axis, angle):
    """tracepixel.cpp's Compute_Axis_Rotation_Transform as the matrix it fills, element by
    element; POV-Ray applies it to row vectors (v·M)."""
    x, y, z = np.asarray(axis, float) / np.linalg.norm(axis)
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[x * x + c * (1 - x * x), x * y * (1 - c) + z * s, x * z * (1 - c) - y * s],
                     [x * y * (1 - c) - z * s, y * y + c * (1 - y * y), y * z * (1 - c) + x * s],
                     [x * z * (1 - c) + y * s, y * z * (1 - c) - x * s, z * z + c * (1 - z * z)]])


SPHERICAL = [
    (Camera(type="spherical"), 36, 18, (360, 180)),
    (Camera(type="spherical", location=(1, 2, -3), angle=200), 41, 23, (200, 100)),
    (Camera(type="spherical", location=(0, 1, 0), look_at=(3, 1.5, 2), angle=(360, 30)),
     64, 9, (360, 30)),
    (Camera(type="spherical", look_at=(-1, -2, 0.5), sky=(0.2, 1, 0.1), angle=(90, 60)),
     21, 15, (90, 60)),
]


@pytest.mark.parametrize(("cam", "w", "h", "spans"), SPHERICAL)
def test_spherical_rays_are_latitude_then_longitude(cam, w, h, spans, dtype):
    """In an orthonormal frame POV-Ray's two turns give the textbook direction
    cos(lat)·(cos(lon)·D̂ + sin(lon)·R̂) + sin(lat)·Û: longitude toward right, latitude
    toward up, the angles spanning the spans across the pixel centres."""
    f = camera_frame(cam, w, h)
    assert f.spherical_angles == spans
    d, r, u = (unit(v) for v in (f.direction, f.right, f.up))
    lon, lat = pixel_angles(w, h, *spans)
    want = (np.cos(lat)[..., None] * (np.cos(lon)[..., None] * d + np.sin(lon)[..., None] * r)
            + np.sin(lat)[..., None] * u)
    got = pyrt.primary_rays(cam, w, h, dtype=dtype)
    assert got.shape == (h, w, 6) and got.dtype == dtype
    tol = 3e-7 if dtype == np.float32 else 1e-15
    np.testing.assert_allclose(got[..., 3:], want, atol=tol)
    origins = np.broadcast_to(f.location, (h, w, 3)).astype(dtype)
    np.testing.assert_array_equal(got[..., :3], origins)


def test_spherical_rays_in_a_skewed_frame_follow_povrays_matrices(dtype):
    """up and direction not at right angles, right-handed (right = −x): the directions are
    POV-Ray's row vector D·M(R, −lat)·M(U, lon), normalised."""
    cam = Camera(type="spherical", up=(0, 3, 0.8), right=(-2, 0, 0), direction=(0.3, 0, 5),
                 angle=(150, 70))
    w, h = 17, 11
    lon, lat = pixel_angles(w, h, 150, 70)
    want = np.empty((h, w, 3))
    for j in range(h):
        for i in range(w):
            v = np.array(cam.direction) @ povray_axis_rotation(cam.right, -lat[j, i])
            v = v @ povray_axis_rotation(cam.up, lon[j, i])
            want[j, i] = v / np.linalg.norm(v)
    got = pyrt.primary_rays(cam, w, h, dtype=dtype)
    np.testing.assert_allclose(got[..., 3:], want, atol=3e-7 if dtype == np.float32 else 1e-15)


def test_spherical_camera_ranges_a_room_like_a_lidar():
    """Analytic ranges through the whole query path: from (0, 2, 0), a 360° x 60° scan of the
    floor plane y = 0 hits at t = 2/sin(−lat) in the lower rows and misses in the upper ones;
    inside a sphere of radius 5 about the camera every ray has t = 5."""
    cam = Camera(type="spherical", location=(0, 2, 0), angle=(360, 60))
    w, h = 32, 12
    rays = pyrt.primary_rays(cam, w, h, dtype=np.float64)
    floor = pyrt.Scene()
    floor.add_plane([0, 1, 0], 0)
    t = floor.cast_rays(rays, dtype=np.float64).t_hit
    _, lat = pixel_angles(w, h, 360, 60)
    below = lat < 0
    np.testing.assert_allclose(t[below], 2 / np.sin(-lat[below]), rtol=1e-13)
    assert np.all(np.isinf(t[~below]))
    room = pyrt.Scene()
    room.add_sphere([0, 2, 0], 5)
    np.testing.assert_allclose(room.cast_rays(rays).t_hit, 5, rtol=2e-7)


def test_spherical_defaults_and_bad_angles():
    assert camera_frame(Camera(type="spherical", angle=120), 8, 4).spherical_angles == (120, 60)
    assert camera_frame(Camera(type="spherical", angle=(300,)), 8, 4).spherical_angles == (300, 150)
    assert camera_frame(Camera(), 8, 4).spherical_angles is None
    for angle, match in (((0, 10), "horizontal span"), ((361, 10), "horizontal span"),
                         ((90, 181), "vertical span"), ((90, -1), "vertical span"),
                         ((1, 2, 3), "h or \\(h, v\\)"), ("wide", "h or \\(h, v\\)")):
        with pytest.raises(ValueError, match=r"camera\.angle: .*" + match):
            pyrt.primary_rays(Camera(type="spherical", angle=angle), 8, 4)
    with pytest.raises(ValueError, match=r"camera\.angle: a perspective camera takes one number"):
        pyrt.primary_rays(Camera(angle=(60, 40)), 8, 4)


def test_cameras_built_in_code_are_checked_like_scene_files():
    # before: an unknown type rendered as a perspective camera, angle 250 as a flipped one
    with pytest.raises(ValueError, match=r"camera\.type: expected one of"):
        pyrt.primary_rays(Camera(type="fisheye"), 8, 4)
    with pytest.raises(ValueError, match=r"camera\.angle: must be between 0 and 180"):
        pyrt.primary_rays(Camera(angle=250), 8, 4)
    with pytest.raises(TypeError, match="width must be a positive integer"):
        pyrt.primary_rays(Camera(), 8.0, 4)
    with pytest.raises(ValueError, match="height must be between 1 and 65536"):
        pyrt.primary_rays(Camera(), 8, 0)


def test_primary_rays_are_the_renderers_rays():
    cam = Camera(location=(0, 2, -6), look_at=(0, 0.5, 0), angle=55)
    f = camera_frame(cam, 13, 7)
    np.testing.assert_array_equal(pyrt.primary_rays(cam, 13, 7).reshape(-1, 6),
                                  camera_rays(f, 13, 7))


PROBE = """#version 3.7;
global_settings {{ assumed_gamma 1.0 }}
camera {{ spherical location <1,2,-3> {modifiers} }}
sphere {{ <1,2,-3>, 1000 texture {{
  pigment {{ average pigment_map {{
    [1 function {{ min(max(((x-1)/1000+1)/2,0),1) }} color_map {{ [0 rgb 0][1 rgb <3,0,0>] }}]
    [1 function {{ min(max(((y-2)/1000+1)/2,0),1) }} color_map {{ [0 rgb 0][1 rgb <0,3,0>] }}]
    [1 function {{ min(max(((z+3)/1000+1)/2,0),1) }} color_map {{ [0 rgb 0][1 rgb <0,0,3>] }}]
  }} }} finish {{ ambient 0 diffuse 0 emission 1 }} }} }}
"""


@pytest.mark.povray
@pytest.mark.skipif(shutil.which("povray") is None, reason="make test installs povray")
@pytest.mark.parametrize(("modifiers", "cam"), [
    ("", Camera(type="spherical", location=(1, 2, -3))),
    ("angle 200, 80 look_at <0,0.5,0>",
     Camera(type="spherical", location=(1, 2, -3), angle=(200, 80), look_at=(0, 0.5, 0))),
    ("angle 120 look_at <3,1,2> sky <0.2,1,0.1>",
     Camera(type="spherical", location=(1, 2, -3), angle=120, look_at=(3, 1, 2),
            sky=(0.2, 1, 0.1))),
    ("angle 90, 60 up <0,3,0.8> right <-2,0,0> direction <0.3,0,5>",
     Camera(type="spherical", location=(1, 2, -3), angle=(90, 60), up=(0, 3, 0.8),
            right=(-2, 0, 0), direction=(0.3, 0, 5))),
])
def test_spherical_directions_equal_povrays(modifiers, cam, tmp_path):
    """POV-Ray's own directions (povray-semantics §2's probe: an emissive sphere about the
    camera whose colour encodes the direction) at its 16-bit quantum, 1.5e-5."""
    from pyrt.povray_backend import run_povray

    w, h = 31, 17
    run = run_povray(PROBE.format(modifiers=modifiers), w, h, tmp_path, "probe")
    theirs = 2 * run.pixels[..., :3].astype(np.float64) / 65535 - 1  # 16-bit PNG
    ours = pyrt.primary_rays(cam, w, h, dtype=np.float64)[..., 3:]
    assert np.abs(ours - theirs).max() < 2e-5


# ---- spherical_rays: a channel table's rays -------------------------------------------------

def test_spherical_rays_on_a_uniform_table_equal_the_spherical_cameras(dtype):
    """The numpy helper and the kernel's two axis rotations, written independently, agree
    where the table is the camera's pixel centres."""
    cam = Camera(type="spherical", location=(1, 2, -3), look_at=(3, 2, 1), angle=(300, 40))
    w, h = 30, 8
    f = camera_frame(cam, w, h)
    lon, lat = pixel_angles(w, h, 300, 40)
    got = pyrt.spherical_rays(cam.location, np.degrees(lon[0]), np.degrees(lat[:, 0]),
                              forward=f.direction, up=f.up, dtype=dtype)
    want = pyrt.primary_rays(cam, w, h, dtype=np.float64)
    assert got.shape == want.shape and got.dtype == dtype
    np.testing.assert_allclose(got, want, atol=3e-7 if dtype == np.float32 else 1e-15)


def test_a_lidar_channel_table_ranges_the_ground_analytically():
    """VLP-16's 16 channels (-15° to +15° in 2° steps), 1.8 m above the plane y = 0, turned
    about y: the downward channels meet it at t = 1.8/sin(-el) whatever the azimuth."""
    el = np.arange(-15.0, 16.0, 2.0)
    az = np.linspace(-180, 180, 900, endpoint=False)
    rays = pyrt.spherical_rays([5.0, 1.8, -2.0], az, el, dtype=np.float64)
    ground = pyrt.Scene()
    ground.add_plane([0, 1, 0], 0)
    t = ground.cast_rays(rays, dtype=np.float64, surface=False).t_hit
    down = el < 0
    want = 1.8 / np.sin(np.radians(-el[down]))[:, None]
    np.testing.assert_allclose(t[down], np.broadcast_to(want, (down.sum(), len(az))), rtol=1e-13)
    assert np.all(np.isinf(t[~down]))
    # azimuth 90 looks along +x (right of +z in the left-handed world), 180 along -z
    np.testing.assert_allclose(pyrt.spherical_rays([0, 0, 0], [90, 180], [0])[0, :, 3:],
                               [[1, 0, 0], [0, 0, -1]], atol=1e-7)


def test_spherical_rays_pairs_frames_and_bad_input():
    pairs = pyrt.spherical_rays([0, 0, 0], np.zeros((4, 3)), [10, 20, 30], grid=False)
    assert pairs.shape == (4, 3, 6)
    np.testing.assert_allclose(pairs[0, :, 4], np.sin(np.radians([10, 20, 30])), rtol=1e-6)
    # an up not at right angles to forward is straightened: elevation 90 is that straightened up
    tilted = pyrt.spherical_rays([0, 0, 0], [0], [90], up=(0, 1, 1), forward=(0, 0, 1),
                                 dtype=np.float64)
    np.testing.assert_allclose(tilted[0, 0, 3:], [0, 1, 0], atol=1e-15)
    # a scalar angle in a grid is a table of one: one channel swept, one bearing tilted
    sweep = pyrt.spherical_rays([0, 0, 0], [0, 90], 30.0, dtype=np.float64)
    assert sweep.shape == (1, 2, 6)
    c, s = np.cos(np.radians(30)), np.sin(np.radians(30))
    np.testing.assert_allclose(sweep[0, :, 3:], [[0, s, c], [c, s, 0]], atol=1e-15)
    assert pyrt.spherical_rays([0, 0, 0], 45, [0, 10, 20]).shape == (3, 1, 6)
    for kwargs, error, match in (
            ({"origin": [0, 0]}, ValueError, "origin must be 3 finite numbers"),
            ({"elevation_deg": [95]}, ValueError, r"elevation_deg must lie in \[-90, 90\]"),
            ({"azimuth_deg": [np.nan]}, ValueError, "azimuth_deg must be finite"),
            ({"azimuth_deg": [[1, 2]]}, ValueError, "must be 1-D"),
            ({"up": (0, 0, 2)}, ValueError, "up must not be parallel to forward"),
            ({"forward": (0, 0, 0)}, ValueError, "forward must not be the zero vector"),
            ({"azimuth_deg": "wide"}, TypeError, "azimuth_deg must be numbers")):
        args = {"origin": [0, 0, 0], "azimuth_deg": [0, 10], "elevation_deg": [0]} | kwargs
        with pytest.raises(error, match=match):
            pyrt.spherical_rays(args.pop("origin"), args.pop("azimuth_deg"),
                                args.pop("elevation_deg"), **args)
    with pytest.raises(ValueError, match="do not broadcast"):
        pyrt.spherical_rays([0, 0, 0], [1, 2], [1, 2, 3], grid=False)
