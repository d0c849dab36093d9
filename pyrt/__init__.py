"""pyrt: batch ray–primitive intersection in OpenCL, with POV-Ray's left-handed conventions.

The kernels run on any OpenCL device; the embedded PoCL CPU driver (``pyopencl[pocl]``) is the
default when no GPU is present. See the README for the API.
"""

__version__ = "0.1.0"

from . import math, occupancy
from .camera import primary_rays, spherical_rays
from .device import ComputeDevice, get_device
from .errors import (
    DeviceCapabilityError,
    DeviceSelectionError,
    ForkedProcessError,
    KernelBuildError,
    NoOpenCLPlatformError,
    NoWorkingCompilerError,
    PyrtError,
)
from .hits import Hits, Intersections
from .renderer import RenderResult, render
from .scene import Scene
from .scenefile import (
    Camera,
    Finish,
    Light,
    RenderSettings,
    SceneDescription,
    SceneFileError,
    SceneObject,
    load_scene,
    save_scene,
)
from .spawn import offset_ray_origins
from .transform_kernel import transform_directions_cl, transform_normals_cl, transform_points_cl

__all__ = [
    "Camera",
    "ComputeDevice",
    "Finish",
    "Light",
    "RenderResult",
    "RenderSettings",
    "SceneDescription",
    "SceneFileError",
    "SceneObject",
    "load_scene",
    "render",
    "save_scene",
    "Hits",
    "Intersections",
    "Scene",
    "DeviceCapabilityError",
    "DeviceSelectionError",
    "ForkedProcessError",
    "KernelBuildError",
    "NoOpenCLPlatformError",
    "NoWorkingCompilerError",
    "PyrtError",
    "__version__",
    "get_device",
    "math",
    "offset_ray_origins",
    "primary_rays",
    "spherical_rays",
    "transform_directions_cl",
    "transform_normals_cl",
    "transform_points_cl",
]
