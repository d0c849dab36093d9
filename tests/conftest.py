"""Shared fixtures: the OpenCL device (PYRT_TEST_DEVICE overrides), the kernel precision as a
parameter, and a seeded random generator."""

from __future__ import annotations

import os

import numpy as np
import pytest

import pyrt


@pytest.fixture(scope="session")
def cd() -> pyrt.ComputeDevice:
    return pyrt.get_device(os.environ.get("PYRT_TEST_DEVICE") or None)


@pytest.fixture(params=[np.float32, np.float64], ids=["float32", "float64"])
def dtype(request, cd):
    if request.param == np.float64 and not cd.has_fp64:
        pytest.skip(f"{cd.name} has no cl_khr_fp64")
    return request.param


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)


def ulp_tolerance(dtype) -> float:
    """Relative tolerance for a handful of roundings in the given precision."""
    return 16 * float(np.finfo(dtype).eps)
