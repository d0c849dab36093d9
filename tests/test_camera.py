"""Camera rays against POV-Ray 3.7's formulas (povray-semantics §2), written here independently:
pixel centres, row 0 at the top, angle across right, look_at/sky re-aiming, orthographic."""

from __future__ import annotations

import math

import numpy as np
import pytest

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
