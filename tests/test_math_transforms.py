"""4x4 transforms: against scipy's rotations, hand-written matrices and POV-Ray's documented
behaviour (povray-semantics.md §1)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import pyrt.math as pm


def test_axis_rotations_match_scipy(rng):
    angles = rng.uniform(-np.pi, np.pi, size=20)
    for fn, axis in ((pm.rotate_x, "x"), (pm.rotate_y, "y"), (pm.rotate_z, "z")):
        got = fn(angles)
        want = Rotation.from_euler(axis, angles[:, None]).as_matrix()
        np.testing.assert_allclose(got[:, :3, :3], want, atol=1e-15)
        np.testing.assert_array_equal(got[:, 3], np.tile([0, 0, 0, 1], (20, 1)))


def test_rotate_axis_matches_scipy_rotvec(rng):
    axes = rng.normal(size=(50, 3))
    angles = rng.uniform(-4, 4, size=50)
    unit = axes / np.linalg.norm(axes, axis=1)[:, None]
    want = Rotation.from_rotvec(unit * angles[:, None]).as_matrix()
    np.testing.assert_allclose(pm.rotate_axis(axes, angles)[:, :3, :3], want, atol=1e-14)


def test_rotate_axis_rejects_zero_axis():
    with pytest.raises(ValueError, match="axis must be non-zero"):
        pm.rotate_axis([0, 0, 0], 1.0)


def test_translate_scale_shear_act_on_points():
    p = np.array([1.0, 2.0, 3.0])
    np.testing.assert_array_equal(pm.transform_points(pm.translate([1, -1, 2]), p), [2, 1, 5])
    np.testing.assert_array_equal(pm.transform_points(pm.scale([2, 3, 4]), p), [2, 6, 12])
    np.testing.assert_array_equal(pm.transform_points(pm.scale(2), p), [2, 4, 6])
    np.testing.assert_array_equal(pm.transform_points(pm.shear(xy=1.0), p), [3, 2, 3])
    np.testing.assert_array_equal(pm.transform_points(pm.shear(zx=0.5, zy=1), p), [1, 2, 5.5])


def test_directions_ignore_translation_and_normals_use_inverse_transpose(rng):
    m = pm.chain(pm.scale([1, 4, 0.5]), pm.rotate_axis([1, 1, 0], 0.7), pm.translate([5, 6, 7]))
    d = rng.normal(size=(30, 3))
    np.testing.assert_allclose(pm.transform_directions(m, d), d @ m[:3, :3].T, rtol=1e-14)
    # a normal stays perpendicular to every tangent of the transformed surface
    n = rng.normal(size=(30, 3))
    t = np.cross(n, rng.normal(size=(30, 3)))  # tangent: perpendicular to n
    n2 = pm.transform_normals(m, n)
    t2 = pm.transform_directions(m, t)
    assert np.abs(np.einsum("ij,ij->i", n2, t2)).max() < 1e-12


def test_compose_is_matrix_product_and_chain_is_written_order():
    t = pm.translate([1, 0, 0])
    r = pm.rotate_z(np.pi / 2)
    p = np.array([1.0, 0.0, 0.0])
    # chain(r, t): rotate first (x -> y), then move by +x
    np.testing.assert_allclose(pm.transform_points(pm.chain(r, t), p), [1, 1, 0], atol=1e-15)
    # compose(r, t) = r·t: move first (to x = 2), then rotate (to y = 2)
    np.testing.assert_allclose(pm.transform_points(pm.compose(r, t), p), [0, 2, 0], atol=1e-15)


def test_compose_reproduces_the_notes_worked_product():
    a = [[1, 7], [2, 3], [5, 4]]
    b = [[2, 5, 8, 10], [2.2, 3, -2.5, 5]]
    want = [[17.4, 26, -9.5, 45], [10.6, 19, 8.5, 35], [18.8, 37, 30, 70]]
    np.testing.assert_allclose(pm.compose(a, b), want, rtol=1e-14)


def test_compose_rejects_nonconforming_shapes():
    with pytest.raises(ValueError, match=r"matrices\[1\]"):
        pm.compose(np.eye(4), np.eye(3))


def test_invert_round_trips_and_rejects_singular(rng):
    m = pm.chain(pm.scale([2, 3, 0.25]), pm.rotate_axis(rng.normal(size=3), 1.1),
                 pm.translate(rng.normal(size=3)))
    np.testing.assert_allclose(pm.invert(m) @ m, np.eye(4), atol=1e-14)
    singular = pm.scale([1, 0, 1])
    with pytest.raises(ValueError, match="m is singular"):
        pm.invert(singular)
    with pytest.raises(ValueError, match="m has a singular linear part"):
        pm.transform_normals(singular, [0, 1, 0])


def test_projective_points_are_divided_by_w():
    m = np.eye(4)
    m[3] = [0, 0, 1, 0]  # w' = z
    np.testing.assert_allclose(pm.transform_points(m, [2.0, 4.0, 2.0]), [1, 2, 1])


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: pm.translate([1, 2]), "t"),
        (lambda: pm.scale([1, 2, 3, 4]), "s"),
        (lambda: pm.transform_points(np.eye(3), [1, 2, 3]), "m"),
        (lambda: pm.transform_points(np.eye(4), [[1, 2, np.nan]]), "p"),
        (lambda: pm.rotate_x("ninety"), "angle"),
        (lambda: pm.invert(np.full((4, 4), np.inf)), "m"),
    ],
)
def test_bad_input_names_the_argument(call, name):
    with pytest.raises((ValueError, TypeError), match=rf"^{name} "):
        call()


# --- POV-Ray semantics (povray-semantics.md §1) -------------------------------------------

def test_povray_rotate_y90_sends_x_to_minus_z_and_z_to_x():
    m = pm.povray_rotate([0, 90, 0])
    np.testing.assert_allclose(pm.transform_points(m, [1, 0, 0]), [0, 0, -1], atol=1e-15)
    np.testing.assert_allclose(pm.transform_points(m, [0, 0, 1]), [1, 0, 0], atol=1e-15)


def test_povray_rotate_z90_sends_x_to_y_and_x90_sends_y_to_z():
    np.testing.assert_allclose(pm.transform_points(pm.povray_rotate([0, 0, 90]), [1, 0, 0]),
                               [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(pm.transform_points(pm.povray_rotate([90, 0, 0]), [0, 1, 0]),
                               [0, 0, 1], atol=1e-15)


def test_povray_rotate_is_x_then_y_then_z():
    a, b, c = 30.0, 45.0, 60.0
    # POV-Ray's row-vector matrices (Compute_Rotation_Transform), multiplied as p·Rx·Ry·Rz
    ca, sa = np.cos(np.radians(a)), np.sin(np.radians(a))
    cb, sb = np.cos(np.radians(b)), np.sin(np.radians(b))
    cc, sc = np.cos(np.radians(c)), np.sin(np.radians(c))
    rx = np.array([[1, 0, 0], [0, ca, sa], [0, -sa, ca]])
    ry = np.array([[cb, 0, -sb], [0, 1, 0], [sb, 0, cb]])
    rz = np.array([[cc, sc, 0], [-sc, cc, 0], [0, 0, 1]])
    p = np.array([0.3, -1.2, 2.5])
    want = p @ rx @ ry @ rz
    np.testing.assert_allclose(pm.transform_points(pm.povray_rotate([a, b, c]), p), want,
                               atol=1e-14)


def test_povray_matrix_reads_rows_and_last_row_is_translation():
    nums = [1, 2, 3, 4, 5, 6, 7, 8, 10, 0.5, -1, 2]
    m = pm.from_povray_matrix(nums)
    p = np.array([1.0, -2.0, 0.5])
    # POV-Ray: x' = m00·x + m10·y + m20·z + m30, ... (Parse_Matrix, MTransPoint)
    rows = np.array(nums).reshape(4, 3)
    want = p[0] * rows[0] + p[1] * rows[1] + p[2] * rows[2] + rows[3]
    np.testing.assert_allclose(pm.transform_points(m, p), want, rtol=1e-15)
    np.testing.assert_array_equal(pm.to_povray_matrix(m), nums)


def test_to_povray_matrix_rejects_projective():
    m = np.eye(4)
    m[3, 2] = 1
    with pytest.raises(ValueError, match="m must be affine"):
        pm.to_povray_matrix(m)


def test_povray_transform_applies_in_written_order():
    steps = [{"scale": [2, 1, 1]}, {"rotate": [0, 0, 90]}, {"translate": [0, 0, 5]}]
    m = pm.povray_transform(steps)
    # scale x by 2 -> (2,0,0); rotate z 90 -> (0,2,0); translate -> (0,2,5)
    np.testing.assert_allclose(pm.transform_points(m, [1, 0, 0]), [0, 2, 5], atol=1e-15)
    swapped = pm.povray_transform([steps[2], steps[1], steps[0]])
    assert not np.allclose(pm.transform_points(swapped, [1, 0, 0]), [0, 2, 5])


@pytest.mark.parametrize(
    ("steps", "match"),
    [
        ([{"spin": [1, 2, 3]}], r"steps\[0\] has unknown transform 'spin'"),
        ([{"scale": 2, "rotate": [0, 1, 0]}], r"steps\[0\] must be a mapping with exactly one"),
        ([{"rotate": [0, 1, 0]}, {"scale": [1, 0, 1]}], r"steps\[1\]\.scale: s must have no zero"),
        ([{"matrix": [1, 2, 3]}], r"steps\[0\]\.matrix: numbers must have shape"),
    ],
)
def test_povray_transform_errors_name_the_step(steps, match):
    with pytest.raises(ValueError, match=match):
        pm.povray_transform(steps)
