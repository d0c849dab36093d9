"""The OpenGL matrices against their reference-page definitions and their defining mappings."""

import numpy as np
import pytest

import pyrt.math as pm


def _clip(m, p):
    h = m @ np.append(p, 1.0)
    return h[:3] / h[3]


def test_look_at_matches_glu_reference_page():
    eye = np.array([1.0, 2.0, 3.0])
    center = np.array([-2.0, 0.5, 0.0])
    up = np.array([0.1, 1.0, 0.2])
    # GLU man page: f = normalize(center − eye), s = f × up', u = s' × f, M = [s; u; −f] · T(−eye)
    f = (center - eye) / np.linalg.norm(center - eye)
    s = np.cross(f, up / np.linalg.norm(up))
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    rot = np.eye(4)
    rot[0, :3], rot[1, :3], rot[2, :3] = s, u, -f
    tr = np.eye(4)
    tr[:3, 3] = -eye
    np.testing.assert_allclose(pm.look_at(eye, center, up), rot @ tr, atol=1e-15)
    # the eye goes to the origin, the centre onto −z
    np.testing.assert_allclose(pm.transform_points(pm.look_at(eye, center, up), eye), 0,
                               atol=1e-15)
    c = pm.transform_points(pm.look_at(eye, center, up), center)
    np.testing.assert_allclose(c, [0, 0, -np.linalg.norm(center - eye)], atol=1e-14)


def test_look_at_rejects_eye_equal_center():
    with pytest.raises(ValueError, match="eye and center must differ"):
        pm.look_at([1, 1, 1], [1, 1, 1], [0, 1, 0])


def test_ortho_maps_the_box_onto_the_unit_cube():
    m = pm.ortho(-1, 3, -2, 4, 0.5, 10)
    np.testing.assert_allclose(_clip(m, [-1, -2, -0.5]), [-1, -1, -1], atol=1e-15)
    np.testing.assert_allclose(_clip(m, [3, 4, -10]), [1, 1, 1], atol=1e-15)


def test_frustum_and_perspective_map_near_and_far_to_minus_one_and_one():
    near, far = 0.5, 20.0
    m = pm.perspective(60, 1.5, near, far)
    top = near * np.tan(np.radians(30))
    np.testing.assert_allclose(_clip(m, [1.5 * top, top, -near]), [1, 1, -1], atol=1e-14)
    np.testing.assert_allclose(_clip(m, [0, 0, -far]), [0, 0, 1], atol=1e-14)
    # a symmetric glFrustum is gluPerspective
    np.testing.assert_allclose(pm.frustum(-1.5 * top, 1.5 * top, -top, top, near, far), m,
                               atol=1e-14)


def test_perspective_matches_the_errata_formula():
    f = 1 / np.tan(np.radians(45) / 2)
    n, fa = 1.0, 100.0
    want = [[f / 2, 0, 0, 0], [0, f, 0, 0],
            [0, 0, (fa + n) / (n - fa), 2 * fa * n / (n - fa)], [0, 0, -1, 0]]
    np.testing.assert_allclose(pm.perspective(45, 2, n, fa), want, rtol=1e-15)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: pm.perspective(0, 1, 1, 2), "fovy_deg must be in"),
        (lambda: pm.perspective(60, -1, 1, 2), "aspect must be > 0"),
        (lambda: pm.frustum(-1, 1, -1, 1, 0, 2), "near must be > 0"),
        (lambda: pm.ortho(1, 1, -1, 1, 0, 2), "left and right must differ"),
    ],
)
def test_projection_bad_input(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_handedness_conversion_turns_povray_rotation_into_opengl_rotation():
    # POV-Ray's rotate y*90 (left-handed) is, seen in right-handed coordinates, rotate_y(−90°)
    m = pm.povray_to_opengl_transform(pm.povray_rotate([0, 90, 0]))
    np.testing.assert_allclose(m, pm.rotate_y(-np.pi / 2), atol=1e-15)
    # POV-Ray's default camera looks along +z; in OpenGL that is the canonical −z
    np.testing.assert_array_equal(pm.povray_to_opengl_points([0, 0, 1]), [0, 0, -1])
    # the conversion is an involution and preserves the point/transform relation
    rng = np.random.default_rng(1)
    t = pm.chain(pm.povray_rotate(rng.uniform(-90, 90, 3)), pm.translate(rng.normal(size=3)))
    p = rng.normal(size=3)
    lhs = pm.povray_to_opengl_points(pm.transform_points(t, p))
    rhs = pm.transform_points(pm.povray_to_opengl_transform(t), pm.povray_to_opengl_points(p))
    np.testing.assert_allclose(lhs, rhs, atol=1e-14)
    np.testing.assert_allclose(pm.opengl_to_povray_transform(pm.povray_to_opengl_transform(t)), t)
