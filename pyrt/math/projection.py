"""The OpenGL matrices, exactly as the GLU/GL reference pages define them, and the conversion
between POV-Ray's left-handed, y-up world and OpenGL's right-handed one.

All matrices are 4x4 float64, column vectors. ``near`` and ``far`` are positive distances in
front of an OpenGL camera that looks down −z; clip space maps them to z = −1 and z = +1.
"""

from __future__ import annotations

import numpy as np

from ._validate import as_real_array, as_scalar
from .vectors import orthonormal_frame

# Flipping z turns one handedness into the other (x right and y up stay).
FLIP_Z = np.diag([1.0, 1.0, -1.0, 1.0])


def look_at(eye, center, up) -> np.ndarray:
    """gluLookAt: rows u, v, w of the frame with ``w = (eye − center)/‖…‖`` (the camera looks
    down −w), and translation ``−u·eye, −v·eye, −w·eye`` (ERRATA: translate by −eye first)."""
    eye = as_real_array("eye", eye, last=(3,))
    center = as_real_array("center", center, last=(3,))
    if eye.shape != (3,) or center.shape != (3,):
        raise ValueError("eye and center must each be one point of shape (3,)")
    if np.array_equal(eye, center):
        raise ValueError("eye and center must differ")
    u, v, w = orthonormal_frame(eye - center, up)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = u, v, w
    m[:3, 3] = -(m[:3, :3] @ eye)
    return m


def _check_range(lo_name, lo, hi_name, hi):
    lo = as_scalar(lo_name, lo)
    hi = as_scalar(hi_name, hi)
    if lo == hi:
        raise ValueError(f"{lo_name} and {hi_name} must differ")
    return lo, hi


def ortho(left, right, bottom, top, near, far) -> np.ndarray:
    """glOrtho: scale to 2/(r−l), 2/(t−b), −2/(f−n) and translate by −(r+l)/(r−l),
    −(t+b)/(t−b), −(f+n)/(f−n) (ERRATA: divided by the widths, not by 2)."""
    l, r = _check_range("left", left, "right", right)
    b, t = _check_range("bottom", bottom, "top", top)
    n, f = _check_range("near", near, "far", far)
    return np.array([
        [2 / (r - l), 0, 0, -(r + l) / (r - l)],
        [0, 2 / (t - b), 0, -(t + b) / (t - b)],
        [0, 0, -2 / (f - n), -(f + n) / (f - n)],
        [0, 0, 0, 1.0],
    ])


def frustum(left, right, bottom, top, near, far) -> np.ndarray:
    """glFrustum (``near``, ``far`` > 0)."""
    l, r = _check_range("left", left, "right", right)
    b, t = _check_range("bottom", bottom, "top", top)
    n = as_scalar("near", near, positive=True)
    f = as_scalar("far", far, positive=True)
    if n == f:
        raise ValueError("near and far must differ")
    return np.array([
        [2 * n / (r - l), 0, (r + l) / (r - l), 0],
        [0, 2 * n / (t - b), (t + b) / (t - b), 0],
        [0, 0, -(f + n) / (f - n), -2 * f * n / (f - n)],
        [0, 0, -1.0, 0],
    ])


def perspective(fovy_deg, aspect, near, far) -> np.ndarray:
    """gluPerspective with ``f = cot(fovy/2)``: ``[[f/aspect,0,0,0],[0,f,0,0],
    [0,0,(far+near)/(near−far), 2·far·near/(near−far)],[0,0,−1,0]]``."""
    fovy = as_scalar("fovy_deg", fovy_deg)
    if not 0 < fovy < 180:
        raise ValueError(f"fovy_deg must be in (0, 180), got {fovy}")
    aspect = as_scalar("aspect", aspect, positive=True)
    n = as_scalar("near", near, positive=True)
    f_ = as_scalar("far", far, positive=True)
    if n == f_:
        raise ValueError("near and far must differ")
    f = 1.0 / np.tan(np.radians(fovy) / 2)
    return np.array([
        [f / aspect, 0, 0, 0],
        [0, f, 0, 0],
        [0, 0, (f_ + n) / (n - f_), 2 * f_ * n / (n - f_)],
        [0, 0, -1.0, 0],
    ])


def povray_to_opengl_points(p) -> np.ndarray:
    """Coordinates of the same physical points in OpenGL's right-handed world (z negated).
    Its own inverse, so it also converts back."""
    p = as_real_array("p", p, last=(3,))
    return p * np.array([1.0, 1.0, -1.0])


opengl_to_povray_points = povray_to_opengl_points


def povray_to_opengl_transform(m) -> np.ndarray:
    """The same physical transform expressed in the other handedness: ``F·M·F`` with
    F = diag(1, 1, −1, 1). Its own inverse."""
    m = as_real_array("m", m, last=(4, 4))
    return FLIP_Z @ m @ FLIP_Z


opengl_to_povray_transform = povray_to_opengl_transform
