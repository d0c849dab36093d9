"""The OpenCL 4x4 transform against pyrt.math's float64 numpy evaluation."""

import numpy as np
import pytest

import pyrt
import pyrt.math as pm
from conftest import ulp_tolerance


@pytest.fixture
def matrix(rng):
    return pm.chain(pm.scale([0.5, 2, 3]), pm.rotate_axis(rng.normal(size=3), 2.0),
                    pm.shear(xy=0.3), pm.translate(rng.normal(size=3) * 10))


def _rel_err(got, want):
    return np.abs(got - want).max() / np.abs(want).max()


def test_points_match_numpy(cd, dtype, matrix, rng):
    p = rng.uniform(-100, 100, size=(5000, 3)).astype(dtype)
    got = pyrt.transform_points_cl(matrix, p, dtype=dtype, device=cd)
    assert got.dtype == dtype and got.shape == p.shape
    want = pm.transform_points(matrix.astype(dtype).astype(np.float64), p.astype(np.float64))
    assert _rel_err(got, want) < ulp_tolerance(dtype)


def test_directions_match_numpy(cd, dtype, matrix, rng):
    d = rng.normal(size=(4, 7, 3))
    got = pyrt.transform_directions_cl(matrix, d, dtype=dtype, device=cd)
    assert got.shape == (4, 7, 3)
    want = pm.transform_directions(matrix.astype(dtype).astype(np.float64),
                                   d.astype(dtype).astype(np.float64))
    assert _rel_err(got, want) < ulp_tolerance(dtype)


def test_normals_stay_perpendicular_to_transformed_tangents(cd, dtype, matrix, rng):
    n = rng.normal(size=(1000, 3))
    t = np.cross(n, rng.normal(size=(1000, 3)))
    n2 = pyrt.transform_normals_cl(matrix, n, dtype=dtype, device=cd).astype(np.float64)
    t2 = pm.transform_directions(matrix, t)
    cos = np.einsum("ij,ij->i", n2, t2) / (np.linalg.norm(n2, axis=1) * np.linalg.norm(t2, axis=1))
    assert np.abs(cos).max() < 100 * np.finfo(dtype).eps
    np.testing.assert_allclose(n2, pm.transform_normals(matrix, n), rtol=0,
                               atol=ulp_tolerance(dtype) * np.abs(n2).max() * 10)


def test_projective_matrix_divides_by_w(cd, dtype):
    m = pm.perspective(60, 1.5, 0.5, 20)
    p = np.array([[0.3, -0.2, -2.0], [1.0, 1.0, -10.0]])
    got = pyrt.transform_points_cl(m, p, dtype=dtype, device=cd)
    np.testing.assert_allclose(got, pm.transform_points(m, p), rtol=ulp_tolerance(dtype))


def test_any_layout_and_dtype_of_input(cd):
    base = np.arange(60, dtype=np.float64).reshape(20, 3)
    fortran = np.asfortranarray(base)
    strided = np.arange(120, dtype=np.float32).reshape(20, 6)[:, ::2]
    m = pm.translate([1, 2, 3])
    np.testing.assert_array_equal(pyrt.transform_points_cl(m, fortran, device=cd), base + [1, 2, 3])
    np.testing.assert_array_equal(pyrt.transform_points_cl(m, strided, device=cd),
                                  strided + np.float32([1, 2, 3]))
    np.testing.assert_array_equal(pyrt.transform_points_cl(m, [[0, 0, 0]], device=cd), [[1, 2, 3]])


def test_empty_batch_returns_empty(cd):
    out = pyrt.transform_points_cl(np.eye(4), np.zeros((0, 3)), device=cd)
    assert out.shape == (0, 3) and out.dtype == np.float32


@pytest.mark.parametrize(
    ("kwargs", "exc", "match"),
    [
        ({"matrix": np.eye(3)}, ValueError, "matrix must have shape"),
        ({"matrix": np.stack([np.eye(4)] * 2)}, ValueError, "matrix must be one 4x4"),
        ({"matrix": np.full((4, 4), np.nan)}, ValueError, "matrix must be finite"),
        ({"points": np.zeros((5, 2))}, ValueError, "points must have shape"),
        ({"points": "abc"}, TypeError, "points must be numeric"),
        ({"dtype": np.float16}, TypeError, "dtype must be numpy.float32 or numpy.float64"),
        ({"dtype": "int32"}, TypeError, "dtype must be"),
    ],
)
def test_bad_input(cd, kwargs, exc, match):
    args = {"matrix": np.eye(4), "points": np.zeros((5, 3)), "dtype": np.float32} | kwargs
    with pytest.raises(exc, match=match):
        pyrt.transform_points_cl(args["matrix"], args["points"], dtype=args["dtype"], device=cd)
