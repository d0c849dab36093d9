"""Exceptions that pyrt raises on purpose, each with a message that says how to fix it."""

from __future__ import annotations


class PyrtError(Exception):
    """Base class of pyrt's own errors (argument errors are plain ValueError/TypeError)."""


class NoOpenCLPlatformError(PyrtError, RuntimeError):
    """No OpenCL platform is visible to the ICD loader, so no kernel can run."""

    def __init__(self, detail: str = "") -> None:
        msg = (
            "no OpenCL platform found"
            + (f" ({detail})" if detail else "")
            + ". Fixes: install the embedded PoCL CPU driver with "
            "`pip install 'pyopencl[pocl]'` (what `make demo` does), or a system driver "
            "such as Debian's `apt-get install pocl-opencl-icd`, or a GPU vendor's OpenCL; "
            "check that OCL_ICD_VENDORS / OCL_ICD_FILENAMES, if set, point at a driver."
        )
        super().__init__(msg)


class NoWorkingCompilerError(PyrtError, RuntimeError):
    """Every OpenCL device pyrt could choose by default failed to build a one-line kernel (the
    embedded PoCL 3.0's LLVM 14 rejects CPUs it does not know, AMD Zen 5 among them)."""

    def __init__(self, failures: list[tuple[str, str]]) -> None:
        self.failures = list(failures)
        lines = "".join(f"\n  {name}: {log}" for name, log in self.failures)
        super().__init__(
            "no OpenCL device here can compile kernels:" + lines + "\nFixes: install a system "
            "OpenCL whose compiler knows this CPU, such as Debian's `apt-get install "
            "pocl-opencl-icd` (what `make test` does when it finds none), or a GPU vendor's "
            "OpenCL; pyrt then uses it by itself (or choose it: device= or PYRT_DEVICE)."
        )

    def __reduce__(self):
        return type(self), (self.failures,)


class ForkedProcessError(PyrtError, RuntimeError):
    """OpenCL was opened in a parent process and this process is a fork of it: the drivers'
    state does not survive a fork (PoCL's CPU worker threads are gone), so a kernel here would
    never finish."""

    def __init__(self, parent_pid: int, pid: int) -> None:
        self.parent_pid = parent_pid
        self.pid = pid
        super().__init__(
            f"this process (pid {pid}) was forked from pid {parent_pid} after pyrt had opened "
            "its OpenCL devices there, and OpenCL drivers do not survive a fork (a kernel "
            "here would wait forever). Start worker processes with the 'spawn' or "
            "'forkserver' method instead: multiprocessing.get_context('spawn').Pool(...), or "
            "concurrent.futures.ProcessPoolExecutor(mp_context=multiprocessing.get_context("
            "'spawn')); or fork before the parent's first pyrt query."
        )

    def __reduce__(self):  # a Pool sends its workers' errors back pickled
        return type(self), (self.parent_pid, self.pid)


class DeviceSelectionError(PyrtError, ValueError):
    """A device request (argument or environment variable) matches no OpenCL device."""


class DeviceCapabilityError(PyrtError, ValueError):
    """The chosen device lacks a feature the call needs (for example cl_khr_fp64)."""


class KernelBuildError(PyrtError, RuntimeError):
    """An OpenCL program failed to build; carries everything needed to reproduce it."""

    def __init__(self, family: str, precision: str, options: list[str], device: str, log: str):
        self.family = family
        self.precision = precision
        self.options = list(options)
        self.device = device
        self.log = log
        super().__init__(
            f"building the '{family}' kernels ({precision}) failed on {device}\n"
            f"options: {' '.join(options)}\n"
            f"compiler log:\n{log.strip() or '(empty)'}"
        )
