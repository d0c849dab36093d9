"""pyrt.math: the lecture notes' chapters 1–4 (vectors, matrices, transforms, homogeneous
coordinates, look-at and projections, quaternions) as a vectorised float64 numpy library.

Conventions: column vectors (``p' = M·p``), 4x4 affine matrices, radians (the ``povray_*``
helpers take degrees, as SDL does), quaternions in (w, x, y, z) order. Every function takes one
value or a batch (``(..., 3)``, ``(..., 4, 4)``, ``(..., 4)``) and raises ValueError/TypeError
naming the argument for wrong shapes, non-finite values, zero vectors or singular matrices.
"""

from .povray import (
    from_povray_matrix,
    povray_rotate,
    povray_scale,
    povray_transform,
    povray_translate,
    to_povray_matrix,
)
from .projection import (
    FLIP_Z,
    frustum,
    look_at,
    opengl_to_povray_points,
    opengl_to_povray_transform,
    ortho,
    perspective,
    povray_to_opengl_points,
    povray_to_opengl_transform,
)
from .quaternions import (
    quat_conjugate,
    quat_from_axis_angle,
    quat_from_euler,
    quat_from_matrix,
    quat_inverse,
    quat_multiply,
    quat_norm,
    quat_normalize,
    quat_rotate,
    quat_slerp,
    quat_to_axis_angle,
    quat_to_euler,
    quat_to_matrix,
)
from .transforms import (
    IDENTITY,
    chain,
    compose,
    from_homogeneous,
    invert,
    is_affine,
    normal_matrix,
    rotate_axis,
    rotate_x,
    rotate_y,
    rotate_z,
    scale,
    shear,
    to_homogeneous,
    transform_directions,
    transform_normals,
    transform_points,
    translate,
)
from .vectors import (
    angle_between,
    change_of_basis,
    complete_perpendicular,
    cross,
    dot,
    norm,
    normalize,
    orthonormal_frame,
    perpendicular,
    project,
)

import types as _types

__all__ = sorted(
    name for name, value in globals().items()
    if not name.startswith("_") and not isinstance(value, _types.ModuleType)
)
