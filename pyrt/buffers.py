"""Moving numpy arrays to and from a device, without copies on CPU devices.

A CPU device shares host memory, so its buffers wrap the numpy arrays themselves
(CL_MEM_USE_HOST_PTR) and results are made visible by mapping, which PoCL does in place. Other
devices get ordinary device buffers and explicit copies.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np
import pyopencl as cl

from .device import ComputeDevice, check_not_forked

mf = cl.mem_flags

# A cl.Kernel holds its arguments between set_args and the enqueue, and pyrt keeps one per
# kernel name (programs.Program): two Python threads launching the same kernel could each
# enqueue the other's arguments (measured before this lock, 4 threads casting on one scene:
# ~20 % of results wrong, and segmentation faults when a kernel wrote into a freed array).
# OpenCL takes the arguments at the enqueue, so the lock spans only those two steps.
_enqueue_lock = threading.Lock()


def input_buffer(cd: ComputeDevice, array: np.ndarray) -> cl.Buffer:
    """A read-only buffer holding ``array`` (C-contiguous, non-empty)."""
    if cd.is_cpu:
        return cl.Buffer(cd.context, mf.READ_ONLY | mf.USE_HOST_PTR, hostbuf=array)
    return cl.Buffer(cd.context, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=array)


def output_buffer(cd: ComputeDevice, array: np.ndarray) -> cl.Buffer:
    """A write-only buffer whose results :func:`read_back` puts into ``array``."""
    if cd.is_cpu:
        return cl.Buffer(cd.context, mf.WRITE_ONLY | mf.USE_HOST_PTR, hostbuf=array)
    return cl.Buffer(cd.context, mf.WRITE_ONLY, size=array.nbytes)


@dataclass
class OutputBlock:
    """Output arrays in one host allocation (:func:`output_block`)."""

    arrays: list[np.ndarray]
    span: np.ndarray    # the uint8 memory holding them, from an aligned address
    offsets: list[int]  # of each array in span, in bytes, multiples of the sub-buffer alignment


def output_block(cd: ComputeDevice, specs: list[tuple[tuple[int, ...], np.dtype]]
                 ) -> OutputBlock:
    """Empty arrays of the given (shape, dtype)s, all in one host allocation at offsets a
    sub-buffer may start at: :func:`output_buffers` then hands the kernel a sub-buffer of one
    buffer for each, and the results come back with one map instead of one per array (each
    map costs ~15 µs, which small batches feel). The arrays keep the whole block alive: meant
    for small batches."""
    align = cd.sub_buffer_align
    spans, total = [], 0
    for shape, dtype in specs:
        nbytes = math.prod(shape) * np.dtype(dtype).itemsize
        spans.append((total, nbytes))
        total += -(-max(nbytes, 1) // align) * align
    # np.empty aligns its data to 16 bytes only: over-allocate and start at an aligned address
    raw = np.empty(total + align, np.uint8)
    span = raw[-raw.__array_interface__["data"][0] % align:][:total]
    arrays = [span[off:off + nbytes].view(dtype).reshape(shape)
              for (off, nbytes), (shape, dtype) in zip(spans, specs, strict=True)]
    return OutputBlock(arrays, span, [off for off, _ in spans])


def output_buffers(cd: ComputeDevice, arrays: list[np.ndarray], written: int | None = None,
                   block: OutputBlock | None = None
                   ) -> tuple[list[cl.Buffer], list[tuple[cl.Buffer, np.ndarray]]]:
    """Buffers for a kernel to write ``arrays`` into, and the (buffer, array) pairs that
    :func:`read_back_all` then makes visible: the first ``written`` arrays (all by default;
    the others are stand-ins the kernel leaves alone). With ``block`` (whose arrays these
    are, whole) on a CPU device: a sub-buffer of one buffer each, and one read-back."""
    if block is None or not cd.is_cpu:
        bufs = [output_buffer(cd, a) for a in arrays]
        return bufs, list(zip(bufs, arrays, strict=True))[:written]
    parent = cl.Buffer(cd.context, mf.WRITE_ONLY | mf.USE_HOST_PTR, hostbuf=block.span)
    subs = [parent.get_sub_region(off, max(a.nbytes, 1))
            for off, a in zip(block.offsets, arrays, strict=True)]
    return subs, [(parent, block.span)]


def inout_buffer(cd: ComputeDevice, array: np.ndarray) -> cl.Buffer:
    """A read-write buffer that starts as ``array`` (for kernels that write only some
    entries); :func:`read_back` returns the result into ``array``."""
    if cd.is_cpu:
        return cl.Buffer(cd.context, mf.READ_WRITE | mf.USE_HOST_PTR, hostbuf=array)
    return cl.Buffer(cd.context, mf.READ_WRITE | mf.COPY_HOST_PTR, hostbuf=array)


def read_back(cd: ComputeDevice, buf: cl.Buffer, array: np.ndarray) -> None:
    """Make the kernel's writes to ``buf`` visible in ``array`` (blocking)."""
    read_back_all(cd, [(buf, array)])


@contextmanager
def in_flight(cd: ComputeDevice) -> Iterator[None]:
    """Around a kernel's enqueue and the read-back of its results. Should anything raise in
    between (a Ctrl-C lands as soon as the enqueue call returns), wait for the queue before
    the exception unwinds: on a CPU device the kernel writes into the numpy arrays themselves,
    and it must not outlive them (a freed array under a running kernel is a crash)."""
    try:
        yield
    except BaseException:
        cd.queue.finish()
        raise


def read_back_all(cd: ComputeDevice, outputs: list[tuple[cl.Buffer, np.ndarray]]) -> None:
    """Make the kernel's writes to each (buffer, array) of ``outputs`` visible in the array
    (blocking). On a CPU device the buffers wrap the arrays: their maps are enqueued together
    and waited for once (a blocking map each cost ~60 µs); elsewhere, blocking copies."""
    if not cd.is_cpu:
        for buf, arr in outputs:
            cl.enqueue_copy(cd.queue, arr, buf, is_blocking=True)
        return
    maps = [cl.enqueue_map_buffer(cd.queue, buf, cl.map_flags.READ, 0, arr.shape, arr.dtype,
                                  is_blocking=False) for buf, arr in outputs]
    cl.wait_for_events([event for _, event in maps])
    for mapped, _ in maps:
        mapped.base.release(cd.queue)


def launch(cd: ComputeDevice, kernel, n_items: int, local: int, args: list,
           outputs: list[tuple[cl.Buffer, np.ndarray]]) -> None:
    """Run ``kernel`` over ``n_items`` work-items (rounded up to work-groups of ``local``)
    with ``args``, then read each (buffer, array) of ``outputs`` back, inside
    :func:`in_flight`. In a process forked after OpenCL was opened it raises
    ForkedProcessError instead of waiting forever (objects made before the fork, such as a
    Renderer, reach here without another device lookup)."""
    check_not_forked()
    with in_flight(cd):
        with _enqueue_lock:
            _declare_scalars(kernel, args)
            kernel(cd.queue, (global_size(n_items, local),), (local,), *args)
        read_back_all(cd, outputs)


def _declare_scalars(kernel, args: list) -> None:
    """Tell PyOpenCL the numpy types of the kernel's scalar arguments (None for buffers) once
    per kernel and signature: it then packs them itself, where an undeclared scalar cost
    ~11 µs to set (measured, PyOpenCL 2026.1 on PoCL; a query passes nine: ~0.1 ms of a
    small batch's time), against ~0.2 µs for a buffer."""
    if not all(a is None or isinstance(a, (cl.MemoryObjectHolder, np.generic)) for a in args):
        return  # something else (a caller's own kind of argument): PyOpenCL's general path
    # buffers and None (a null buffer) are not scalars
    signature = tuple(a.dtype if isinstance(a, np.generic) else None for a in args)
    if getattr(kernel, "_pyrt_signature", None) != signature:
        kernel.set_scalar_arg_dtypes(list(signature))
        kernel._pyrt_signature = signature


def global_size(n: int, local: int = 64) -> int:
    """``n`` rounded up to a multiple of the work-group size."""
    return ((n + local - 1) // local) * local
