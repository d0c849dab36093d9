"""Choosing the OpenCL device every pyrt kernel runs on.

Order of precedence (never an interactive prompt):

1. the ``device=`` argument: ``None``, ``"cpu"``, ``"gpu"``, ``"pocl"``, one of those with an
   index (``"gpu:1"``: the second GPU in ``pyrt devices`` order), ``"P:D"`` (platform and device
   index, as ``pyrt devices`` numbers them), or a pyopencl ``Device``, ``Context`` or
   ``CommandQueue``;
2. the ``PYRT_DEVICE`` environment variable, with the same string forms;
3. ``PYOPENCL_CTX``, with PyOpenCL's own meaning;
4. a GPU, if any platform has one;
5. the PoCL CPU device (the embedded ``pocl-binary-distribution`` wheel), else any CPU device.

Steps 4 and 5 (and the strings ``"cpu"``, ``"gpu"``, ``"pocl"``) skip a device whose OpenCL C
compiler fails on a one-line kernel: the embedded PoCL 3.0's LLVM 14 does not know some newer
CPUs (AMD Zen 5: "unknown target CPU 'generic'"), and a system PoCL beside it may. A device
named exactly (``"gpu:1"``, ``"P:D"``, a pyopencl object) is used as given.
"""

from __future__ import annotations

import os
import tempfile
import warnings
from dataclasses import dataclass
from functools import cached_property
from typing import Union

import pyopencl as cl

from .errors import (
    DeviceCapabilityError,
    DeviceSelectionError,
    ForkedProcessError,
    NoOpenCLPlatformError,
    NoWorkingCompilerError,
)

DeviceLike = Union[None, str, cl.Device, cl.Context, cl.CommandQueue]

POCL_PLATFORM_NAME = "Portable Computing Language"


@dataclass(frozen=True, eq=False)
class ComputeDevice:
    """A device with the context and in-order queue pyrt launches its kernels on."""

    device: cl.Device
    context: cl.Context
    queue: cl.CommandQueue

    @property
    def name(self) -> str:
        return f"{self.device.platform.name.strip()} / {self.device.name.strip()}"

    # asked ~13 times a query: remembered (each look-up is a driver call)
    @cached_property
    def is_cpu(self) -> bool:
        """CPU devices share host memory: buffers wrap numpy arrays instead of copying."""
        return bool(self.device.type & cl.device_type.CPU)

    @cached_property
    def sub_buffer_align(self) -> int:
        """Bytes a sub-buffer's offset must be a multiple of (CL_DEVICE_MEM_BASE_ADDR_ALIGN)."""
        return max(1, int(self.device.mem_base_addr_align) // 8)

    @property
    def has_fp64(self) -> bool:
        return device_has_fp64(self.device)

    def require_fp64(self, what: str = "dtype=float64") -> None:
        """Raise a clear error (never downcast silently) when the device has no float64."""
        if not self.has_fp64:
            raise DeviceCapabilityError(
                f"{what} needs double precision, but the OpenCL device '{self.name}' has no "
                "cl_khr_fp64; use dtype=float32 or choose another device (device= or PYRT_DEVICE)"
            )


def device_has_fp64(device: cl.Device) -> bool:
    try:
        return bool(device.double_fp_config)
    except cl.Error:
        return "cl_khr_fp64" in device.extensions


# ---------------------------------------------------------------------------------------------
# caches: PoCL reads POCL_CACHE_DIR once, when its platform starts, so set it before that

def cache_root() -> str | None:
    """Where pyrt's on-disk program caches live: PYRT_CACHE_DIR, else None (driver default),
    else a per-user temporary folder when there is no HOME to hold a cache."""
    root = os.environ.get("PYRT_CACHE_DIR")
    if root:
        return root
    if not os.environ.get("HOME"):
        return os.path.join(tempfile.gettempdir(), f"pyrt-cache-{os.getuid()}")
    return None


def configure_caches() -> None:
    root = cache_root()
    if root and "POCL_CACHE_DIR" not in os.environ:
        path = os.path.join(root, "pocl")
        os.makedirs(path, exist_ok=True)
        os.environ["POCL_CACHE_DIR"] = path


# ---------------------------------------------------------------------------------------------
# enumeration

def platforms() -> list[cl.Platform]:
    """All OpenCL platforms, or NoOpenCLPlatformError when the ICD loader finds none."""
    configure_caches()
    try:
        found = cl.get_platforms()
    except cl.Error as exc:
        raise NoOpenCLPlatformError(str(exc).strip()) from exc
    if not found:
        raise NoOpenCLPlatformError()
    return list(found)


# The process that first listed the devices. PoCL starts its CPU device's worker threads when
# its devices are listed (clGetDeviceIDs; listing platforms alone is harmless), and a forked
# child has none of them: its first kernel never finishes (measured: a multiprocessing.Pool
# with the fork start method hung on a parent that had cast rays). Other drivers are no safer
# across a fork. A child of that process gets ForkedProcessError instead of the hang.
_devices_listed_in: int | None = None


def check_not_forked() -> None:
    """Raise ForkedProcessError in a process forked after its parent listed the devices."""
    if _devices_listed_in is not None and _devices_listed_in != os.getpid():
        raise ForkedProcessError(_devices_listed_in, os.getpid())


def _note_devices_opened() -> None:
    global _devices_listed_in
    if _devices_listed_in is None:
        _devices_listed_in = os.getpid()


def all_devices() -> list[tuple[int, int, cl.Device]]:
    """(platform index, device index, device) for every device of every platform."""
    check_not_forked()
    out = []
    for p_index, platform in enumerate(platforms()):
        try:
            devices = platform.get_devices()
        except cl.Error:  # a platform with no devices raises DEVICE_NOT_FOUND
            devices = []
        out.extend((p_index, d_index, dev) for d_index, dev in enumerate(devices))
    _note_devices_opened()
    if not out:
        raise NoOpenCLPlatformError("platforms exist but expose no device")
    return out


def _is_pocl(dev: cl.Device) -> bool:
    return dev.platform.name.strip() == POCL_PLATFORM_NAME


def _of_type(dev: cl.Device, kind: int) -> bool:
    return bool(dev.type & kind)


def _available_text() -> str:
    return "; ".join(f"{p}:{d} {dev.name.strip()}" for p, d, dev in all_devices())


_KINDS = {
    "gpu": lambda dev: _of_type(dev, cl.device_type.GPU),
    "cpu": lambda dev: _of_type(dev, cl.device_type.CPU),
    "pocl": _is_pocl,
}


def _pick_from_string(spec: str, source: str) -> cl.Device:
    key = spec.strip().lower()
    devices = all_devices()
    kind, _, index = key.partition(":")
    if kind in _KINDS and index.isdigit():
        # "gpu:1": the second GPU in `pyrt devices` order, used as given (no probe)
        found = [dev for _, _, dev in devices if _KINDS[kind](dev)]
        if int(index) >= len(found):
            raise DeviceSelectionError(
                f"{source}={spec!r}: there are {len(found)} {kind.upper()} device(s), numbered "
                f"from 0 (available: {_available_text()})"
            )
        return found[int(index)]
    if key == "gpu":
        found = [dev for _, _, dev in devices if _of_type(dev, cl.device_type.GPU)]
    elif key == "cpu":
        found = sorted(
            (dev for _, _, dev in devices if _of_type(dev, cl.device_type.CPU)),
            key=lambda dev: not _is_pocl(dev),
        )
    elif key == "pocl":
        found = sorted(
            (dev for _, _, dev in devices if _is_pocl(dev)),
            key=lambda dev: not _of_type(dev, cl.device_type.CPU),
        )
    else:
        parts = key.split(":")
        if len(parts) != 2 or not all(p.isdigit() for p in parts):
            raise DeviceSelectionError(
                f"{source}={spec!r} is not a device: expected 'cpu', 'gpu', 'pocl', one of "
                "them with an index ('gpu:1') or 'PLATFORM:DEVICE' indices (available: "
                f"{_available_text()})"
            )
        want = (int(parts[0]), int(parts[1]))
        found = [dev for p, d, dev in devices if (p, d) == want]
    if not found:
        raise DeviceSelectionError(
            f"{source}={spec!r} matches no OpenCL device (available: {_available_text()})"
        )
    if len(found) == 1:
        return found[0]
    return _first_that_compiles(found)


_defaults: dict[int, cl.Device] = {}


def _default_device() -> cl.Device:
    """A GPU, else PoCL's CPU device, else any CPU: chosen once per process (the devices do not
    change, and the choice cost ~30 µs of every small query)."""
    dev = _defaults.get(os.getpid())
    if dev is None:
        dev = _defaults[os.getpid()] = _choose_default(all_devices())
    return dev


def _choose_default(listed) -> cl.Device:
    devices = [dev for _, _, dev in listed]
    gpus = [dev for dev in devices if _of_type(dev, cl.device_type.GPU)]
    if gpus:
        return gpus[0]
    cpus = sorted(
        (dev for dev in devices if _of_type(dev, cl.device_type.CPU)),
        key=lambda dev: not _is_pocl(dev),
    )
    others = [dev for dev in devices if dev not in gpus and dev not in cpus]
    return _first_that_compiles(gpus + cpus + others)


# ---------------------------------------------------------------------------------------------
# compiler probe: a device is listed even where its compiler cannot build for this CPU

_PROBE_SOURCE = "__kernel void pyrt_probe(__global float *x) { x[get_global_id(0)] += 1.0f; }"
_probe_results: dict[tuple[int, int], str | None] = {}


def compiler_failure(dev: cl.Device) -> str | None:
    """None where ``dev`` builds a one-line OpenCL C kernel, else the compiler's complaint
    (its first error line). Probed once per device and process (a few milliseconds)."""
    key = (os.getpid(), dev.int_ptr)
    if key not in _probe_results:
        try:
            with warnings.catch_warnings():  # a log of mere warnings is no failure
                warnings.simplefilter("ignore", cl.CompilerWarning)
                cl.Program(_for_device(dev).context, _PROBE_SOURCE).build(devices=[dev])
            _probe_results[key] = None
        except cl.Error as exc:
            _probe_results[key] = _first_error_line(str(exc))
    return _probe_results[key]


def _first_error_line(log: str) -> str:
    lines = [ln.strip() for ln in log.splitlines() if ln.strip()]
    for ln in lines:
        if ln.lower().startswith("error"):
            return ln
    return lines[0] if lines else "the build failed with an empty log"


def _first_that_compiles(candidates: list[cl.Device]) -> cl.Device:
    failures = []
    for dev in candidates:
        failure = compiler_failure(dev)
        if failure is None:
            return dev
        name = f"{dev.platform.name.strip()} {dev.platform.version.strip()} / {dev.name.strip()}"
        failures.append((name, failure))
    raise NoWorkingCompilerError(failures)


# ---------------------------------------------------------------------------------------------
# selection, memoised per process (contexts do not survive a fork)

_by_device: dict[tuple[int, int], ComputeDevice] = {}


def _for_device(dev: cl.Device) -> ComputeDevice:
    key = (os.getpid(), dev.int_ptr)
    cd = _by_device.get(key)
    if cd is None:
        ctx = cl.Context([dev])
        cd = ComputeDevice(dev, ctx, cl.CommandQueue(ctx))
        _by_device[key] = cd
    return cd


def get_device(device: DeviceLike = None) -> ComputeDevice:
    """Resolve a ``device=`` argument to a :class:`ComputeDevice` (see the module docstring).

    Raises
    ------
    NoOpenCLPlatformError
        no OpenCL platform is installed.
    ForkedProcessError
        this process is a fork of one that had opened the devices (OpenCL cannot run here).
    DeviceSelectionError
        the argument or an environment variable names no existing device.
    TypeError
        ``device`` is of an unsupported type.
    """
    check_not_forked()
    cd = _resolve(device)
    _note_devices_opened()  # also for devices that came from the caller or PYOPENCL_CTX
    return cd


def _resolve(device: DeviceLike) -> ComputeDevice:
    if isinstance(device, ComputeDevice):
        return device
    if isinstance(device, cl.CommandQueue):
        return ComputeDevice(device.device, device.context, device)
    if isinstance(device, cl.Context):
        dev = device.devices[0]
        return ComputeDevice(dev, device, cl.CommandQueue(device, dev))
    if isinstance(device, cl.Device):
        return _for_device(device)
    if isinstance(device, str):
        return _for_device(_pick_from_string(device, "device"))
    if device is not None:
        raise TypeError(
            "device must be None, 'cpu', 'gpu', 'pocl' (optionally ':INDEX'), "
            "'PLATFORM:DEVICE', or a pyopencl Device, Context or CommandQueue, not "
            f"{type(device).__name__}"
        )
    env = os.environ.get("PYRT_DEVICE")
    if env:
        return _for_device(_pick_from_string(env, "PYRT_DEVICE"))
    if os.environ.get("PYOPENCL_CTX") is not None:
        return _from_pyopencl_ctx()
    return _for_device(_default_device())


def _from_pyopencl_ctx() -> ComputeDevice:
    platforms()  # a missing platform should read as such, not as a PYOPENCL_CTX problem
    try:
        ctx = cl.create_some_context(interactive=False)
    except Exception as exc:  # pyopencl raises several types for a bad answer
        raise DeviceSelectionError(
            f"PYOPENCL_CTX={os.environ.get('PYOPENCL_CTX')!r} selects no device ({exc}); "
            f"available: {_available_text()}"
        ) from exc
    return _for_device(ctx.devices[0])


# ---------------------------------------------------------------------------------------------
# description, for `pyrt devices`

def _type_name(bits: int) -> str:
    for kind in ("GPU", "CPU", "ACCELERATOR", "CUSTOM"):
        if bits & getattr(cl.device_type, kind):
            return kind
    return cl.device_type.to_string(bits)


def describe(dev: cl.Device) -> dict[str, object]:
    """The facts `pyrt devices` prints for one device."""
    return {
        "platform": dev.platform.name.strip(),
        "name": dev.name.strip(),
        "type": _type_name(dev.type),
        "compute_units": int(dev.max_compute_units),
        "memory_bytes": int(dev.global_mem_size),
        "fp64": device_has_fp64(dev),
        "opencl": dev.version.strip(),
        "driver": dev.driver_version.strip(),
    }


def device_lines() -> list[str]:
    """One line per device: index, platform, name, type, units, memory, fp64, versions, and
    the compiler's complaint where it cannot build kernels; ``*`` marks the default (none
    where no device compiles)."""
    try:
        default = get_device().device.int_ptr
    except NoWorkingCompilerError:
        default = None
    lines = []
    for p, d, dev in all_devices():
        info = describe(dev)
        mark = "*" if dev.int_ptr == default else " "
        failure = compiler_failure(dev)
        lines.append(
            f"{mark} {p}:{d}  {info['platform']} | {info['name']} | {info['type']} | "
            f"{info['compute_units']} compute units | "
            f"{info['memory_bytes'] / 2**30:.1f} GiB | "
            f"fp64 {'yes' if info['fp64'] else 'no'} | {info['opencl']} | driver {info['driver']}"
            + (f" | compiler fails: {failure}" if failure else "")
        )
    return lines
