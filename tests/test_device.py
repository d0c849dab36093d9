"""Device choice: arguments, PYRT_DEVICE, PYOPENCL_CTX, defaults, and the errors for each."""

import subprocess
import sys

import pyopencl as cl
import pytest

import pyrt
from pyrt import device as devmod


def test_default_device_is_a_gpu_or_the_pocl_cpu(monkeypatch):
    monkeypatch.delenv("PYRT_DEVICE", raising=False)
    monkeypatch.delenv("PYOPENCL_CTX", raising=False)
    cd = pyrt.get_device()
    all_devs = [d for _, _, d in devmod.all_devices()]
    if any(d.type & cl.device_type.GPU for d in all_devs):
        assert cd.device.type & cl.device_type.GPU
    else:
        assert cd.is_cpu
        if any(d.platform.name.strip() == devmod.POCL_PLATFORM_NAME for d in all_devs):
            assert cd.device.platform.name.strip() == devmod.POCL_PLATFORM_NAME


@pytest.mark.parametrize("spec", ["cpu", "pocl", "CPU", "0:0"])
def test_string_specs_pick_a_device(spec):
    cd = pyrt.get_device(spec)
    assert isinstance(cd.device, cl.Device)
    assert pyrt.get_device(spec) is cd  # memoised: one context per device and process


def test_pyopencl_objects_are_accepted(cd):
    assert pyrt.get_device(cd.device).device == cd.device
    via_ctx = pyrt.get_device(cd.context)
    assert via_ctx.context is cd.context
    via_queue = pyrt.get_device(cd.queue)
    assert via_queue.queue is cd.queue


def test_pyrt_device_environment_variable(monkeypatch):
    monkeypatch.setenv("PYRT_DEVICE", "pocl")
    monkeypatch.setenv("PYOPENCL_CTX", "nonsense-that-must-not-be-read")
    assert pyrt.get_device().device.platform.name.strip() == devmod.POCL_PLATFORM_NAME


def test_pyopencl_ctx_is_honoured_and_never_prompts(monkeypatch):
    monkeypatch.delenv("PYRT_DEVICE", raising=False)
    monkeypatch.setenv("PYOPENCL_CTX", "0:0")
    p, d, want = devmod.all_devices()[0]
    assert pyrt.get_device().device == want


def test_bad_pyopencl_ctx_is_a_clear_error(monkeypatch):
    monkeypatch.delenv("PYRT_DEVICE", raising=False)
    monkeypatch.setenv("PYOPENCL_CTX", "57:3")
    with pytest.raises(pyrt.DeviceSelectionError, match="PYOPENCL_CTX='57:3'"):
        pyrt.get_device()


@pytest.mark.parametrize(("spec", "match"), [("tpu", "is not a device"),
                                             ("9:9", "matches no OpenCL device")])
def test_bad_device_string_names_the_argument_and_lists_devices(spec, match):
    with pytest.raises(pyrt.DeviceSelectionError, match=rf"device='{spec}' {match}.*available"):
        pyrt.get_device(spec)


def test_bad_device_env_names_the_variable(monkeypatch):
    monkeypatch.setenv("PYRT_DEVICE", "quantum")
    with pytest.raises(ValueError, match="PYRT_DEVICE='quantum'"):
        pyrt.get_device()


def test_device_of_wrong_type():
    with pytest.raises(TypeError, match="device must be None"):
        pyrt.get_device(3.5)


def test_no_platform_raises_named_error_with_fixes(monkeypatch):
    def no_platforms():
        raise cl.LogicError("clGetPlatformIDs failed: PLATFORM_NOT_FOUND_KHR")

    monkeypatch.setattr(devmod.cl, "get_platforms", no_platforms)
    with pytest.raises(pyrt.NoOpenCLPlatformError, match=r"pyopencl\[pocl\].*pocl-opencl-icd"):
        pyrt.get_device("cpu")
    monkeypatch.setattr(devmod.cl, "get_platforms", list)
    with pytest.raises(pyrt.NoOpenCLPlatformError, match="no OpenCL platform found"):
        devmod.all_devices()


def test_float64_on_a_device_without_fp64_is_refused(cd, monkeypatch):
    monkeypatch.setattr(devmod, "device_has_fp64", lambda dev: False)
    with pytest.raises(pyrt.DeviceCapabilityError, match="cl_khr_fp64"):
        pyrt.transform_points_cl([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
                                 [[1.0, 2.0, 3.0]], dtype="float64", device=cd)


def test_pyrt_devices_cli_lists_every_device():
    out = subprocess.run([sys.executable, "-m", "pyrt", "devices"], capture_output=True,
                         text=True, check=True).stdout
    lines = [ln for ln in out.splitlines() if ln[:1] in "* " and "|" in ln]
    assert len(lines) == len(devmod.all_devices())
    for ln in lines:
        assert "compute units" in ln and "GiB" in ln and "fp64" in ln and "driver" in ln
    assert sum(ln.startswith("*") for ln in lines) == 1


def test_pyrt_cli_bad_device_exits_2_without_traceback():
    r = subprocess.run([sys.executable, "-m", "pyrt", "demo", "--device", "tpu", "--points", "10"],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert "device='tpu'" in r.stderr and "Traceback" not in r.stderr


def test_an_interrupted_launch_waits_for_its_kernel():
    """buffers.in_flight: an exception between a kernel's enqueue and its read-back (a Ctrl-C)
    waits for the queue before unwinding, so no kernel outlives the arrays it writes (the
    SIGINT test in test_render_cli.py once died with SIGSEGV without it)."""
    import types

    from pyrt import buffers

    calls = []
    cd = types.SimpleNamespace(queue=types.SimpleNamespace(finish=lambda: calls.append(1)))
    with pytest.raises(KeyboardInterrupt), buffers.in_flight(cd):
        raise KeyboardInterrupt
    assert calls == [1]
    with buffers.in_flight(cd):
        pass
    assert calls == [1]  # no wait when nothing went wrong


def test_the_default_device_really_compiles():
    """The probe itself, on the device the suite runs on: a one-line kernel builds."""
    cd = pyrt.get_device()
    assert devmod.compiler_failure(cd.device) is None


def _failing_first(monkeypatch, listed):
    """Make the probe fail on the first of ``listed`` (what PoCL 3.0's LLVM 14 says on a CPU
    it does not know) and pass on the others; return the probed devices in order."""
    probed = []

    def probe(dev):
        probed.append(dev)
        return "error: unknown target CPU 'generic'" if dev == listed[0] else None

    monkeypatch.setattr(devmod, "compiler_failure", probe)
    return probed


def _fake_cpu(name):
    """A stand-in for a PoCL CPU device, for the choice among devices (a host may have one)."""
    from types import SimpleNamespace
    platform = SimpleNamespace(name=devmod.POCL_PLATFORM_NAME, version="OpenCL 3.0 fake")
    return SimpleNamespace(type=cl.device_type.CPU, platform=platform, name=name)


def test_a_device_whose_compiler_fails_is_skipped(monkeypatch):
    # two distinct devices, whatever this host has (the AVX2 host has one: PoCL's own)
    listed = [(0, 0, _fake_cpu("cpu a")), (0, 1, _fake_cpu("cpu b"))]
    devs = [dev for _, _, dev in listed]
    probed = _failing_first(monkeypatch, devs)
    chosen = devmod._choose_default(listed)
    assert chosen is devs[1]
    assert probed == devs
    # the strings choose among their matches the same way
    monkeypatch.setattr(devmod, "all_devices", lambda: listed)
    probed = _failing_first(monkeypatch, devs)
    assert devmod._pick_from_string("cpu", "device") is devs[1]
    assert probed == devs


def test_no_compiling_device_is_a_clear_error(monkeypatch):
    monkeypatch.setattr(devmod, "compiler_failure",
                        lambda dev: "error: unknown target CPU 'generic'")
    with pytest.raises(pyrt.NoWorkingCompilerError,
                       match=r"(?s)can compile kernels.*unknown target CPU 'generic'"
                             r".*pocl-opencl-icd"):
        devmod._choose_default(devmod.all_devices())
    # `pyrt devices` still lists every device, says why, and marks none as the default
    monkeypatch.setattr(devmod, "_defaults", {})
    monkeypatch.delenv("PYRT_DEVICE", raising=False)
    monkeypatch.delenv("PYOPENCL_CTX", raising=False)
    lines = devmod.device_lines()
    assert len(lines) == len(devmod.all_devices())
    assert all("compiler fails: error: unknown target CPU" in ln for ln in lines)
    assert not any(ln.startswith("*") for ln in lines)


def test_the_probe_reports_a_real_compiler_error(cd, monkeypatch):
    """compiler_failure on a source that cannot build: the log's error line, not a raise."""
    monkeypatch.setattr(devmod, "_PROBE_SOURCE", "__kernel void pyrt_probe(__global float *x) { x[0] = no_such_name; }")
    monkeypatch.setattr(devmod, "_probe_results", {})
    failure = devmod.compiler_failure(cd.device)
    assert failure is not None and "error" in failure.lower()


def test_a_kind_with_an_index_is_the_nth_device_of_that_kind():
    listed = [dev for _, _, dev in devmod.all_devices()]
    cpus = [dev for dev in listed if dev.type & cl.device_type.CPU]
    for i, want in enumerate(cpus):
        assert pyrt.get_device(f"cpu:{i}").device == want
    pocls = [dev for dev in listed if dev.platform.name.strip() == devmod.POCL_PLATFORM_NAME]
    for i, want in enumerate(pocls):
        assert pyrt.get_device(f"POCL:{i}").device == want
    with pytest.raises(pyrt.DeviceSelectionError,
                       match=rf"device='cpu:{len(cpus)}': there are {len(cpus)} CPU device"):
        pyrt.get_device(f"cpu:{len(cpus)}")
    n_gpus = sum(bool(dev.type & cl.device_type.GPU) for dev in listed)
    with pytest.raises(pyrt.DeviceSelectionError, match=f"there are {n_gpus} GPU"):
        pyrt.get_device(f"gpu:{n_gpus}")
    with pytest.raises(pyrt.DeviceSelectionError, match="is not a device"):
        pyrt.get_device("cpu:x")
