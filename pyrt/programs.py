"""Building OpenCL programs once per (context, families, precision, options, source).

In memory the cache is a dict per context (weakly keyed, so it dies with the context). On disk
PoCL keeps its own kernel cache (keyed on the source and options; PYRT_CACHE_DIR moves it);
other drivers use PyOpenCL's cache, which keys on source, options and device.
"""

from __future__ import annotations

import os
import threading
import weakref

import pyopencl as cl

from . import kernel_source
from .device import ComputeDevice, cache_root
from .errors import KernelBuildError

_cache: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_lock = threading.Lock()


class Program:
    """A built program and one ``cl.Kernel`` object per kernel name, fetched once."""

    def __init__(self, program: cl.Program) -> None:
        self.program = program
        self._kernels: dict[str, cl.Kernel] = {}

    def kernel(self, name: str) -> cl.Kernel:
        knl = self._kernels.get(name)
        if knl is None:
            knl = cl.Kernel(self.program, name)
            self._kernels[name] = knl
        return knl


def _pyopencl_cache_dir() -> str | None:
    root = cache_root()
    if root is None:
        return None
    path = os.path.join(root, "pyopencl")
    os.makedirs(path, exist_ok=True)
    return path


def get_program(
    cd: ComputeDevice,
    families: tuple[str, ...] | str,
    precision: str,
    extra_options: tuple[str, ...] = (),
) -> Program:
    """The built program for ``families`` in ``precision`` on ``cd``, from cache if built."""
    if isinstance(families, str):
        families = (families,)
    if precision == "float64":
        cd.require_fp64()
    source = kernel_source.assemble(*families)
    options = [*kernel_source.build_options(precision), *extra_options]
    key = (families, precision, tuple(options), kernel_source.source_digest(source))
    with _lock:
        per_context = _cache.setdefault(cd.context, {})
        prog = per_context.get(key)
        if prog is None:
            prog = Program(_build(cd, families, precision, source, options))
            per_context[key] = prog
    return prog


def _build(cd, families, precision, source, options) -> cl.Program:
    try:
        return cl.Program(cd.context, source).build(
            options=options, devices=[cd.device], cache_dir=_pyopencl_cache_dir()
        )
    except cl.Error as exc:
        raise KernelBuildError("+".join(families), precision, options, cd.name, str(exc)) from exc
