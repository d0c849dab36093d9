"""Finding the OpenCL C sources and assembling one self-contained program text.

The kernels ship in the wheel as ``pyrt/kernels`` and live in ``kernels/`` of a checkout (an
editable install uses the checkout's). ``#include "common/…"`` lines are resolved here, each
header once, with ``#line`` markers so that compiler messages name the right file and line:
nothing depends on the driver's ``-I`` handling or on the files being on a real file system.
"""

from __future__ import annotations

import functools
import hashlib
import os
import re
import time
from importlib import resources
from importlib.resources.abc import Traversable
from pathlib import Path

PRECISIONS = ("float32", "float64")

_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"\s*$')


@functools.lru_cache(maxsize=1)
def _fixed_dirs() -> tuple[tuple[str, Traversable], ...]:
    """The installed package's and the checkout's kernel folders: the same for the whole
    process, and finding them costs a quarter of a millisecond (every query asks)."""
    return (("installed package", resources.files("pyrt") / "kernels"),
            ("checkout", Path(__file__).resolve().parent.parent / "kernels"))


def candidate_dirs() -> list[tuple[str, Traversable]]:
    """The places searched for kernels, in order, with a label for error messages."""
    out: list[tuple[str, Traversable]] = []
    env = os.environ.get("PYRT_KERNEL_DIR")
    if env:
        out.append(("PYRT_KERNEL_DIR", Path(env)))
    out.extend(_fixed_dirs())
    return out


def kernel_dir() -> Traversable:
    """The first kernel folder that exists; FileNotFoundError listing every place tried."""
    tried = []
    for label, path in candidate_dirs():
        if path.is_dir() and (path / "common").is_dir():
            return path
        tried.append(f"{label}: {path}")
    raise FileNotFoundError(
        "pyrt kernels not found; looked in " + "; ".join(tried) + ". Set PYRT_KERNEL_DIR."
    )


def families() -> list[str]:
    """Names of the kernel families available (one ``<family>.cl`` file each)."""
    return sorted(p.name[:-3] for p in kernel_dir().iterdir() if p.name.endswith(".cl"))


def _expand(root: Traversable, name: str, seen: set[str], out: list[str]) -> None:
    if name in seen:
        return
    seen.add(name)
    node = root
    for part in name.split("/"):
        node = node / part
    if not node.is_file():
        raise FileNotFoundError(f"kernel source {name!r} not found in {root}")
    out.append(f'#line 1 "{name}"')
    for number, line in enumerate(node.read_text(encoding="utf-8").splitlines(), start=1):
        match = _INCLUDE.match(line)
        if match:
            _expand(root, match.group(1), seen, out)
            out.append(f'#line {number + 1} "{name}"')
        else:
            out.append(line)


_assembled: dict = {}


SIGNATURE_SECONDS = 0.5
_signatures: dict[str, tuple[float, tuple]] = {}


def _signature(root: Traversable) -> tuple:
    """Names, sizes and modification times of the kernel files: a changed file (kernel
    development) invalidates the assembled text; reading them all again costs milliseconds
    per query, which small batches would feel. Looked at most every SIGNATURE_SECONDS per
    folder (the look itself, ~50 stat calls, cost 0.15 ms of a 1,000-ray query's 1 ms), so an
    edited kernel is picked up within that time."""
    now = time.monotonic()
    seen = _signatures.get(str(root))
    if seen is not None and now - seen[0] < SIGNATURE_SECONDS:
        return seen[1]
    sig = _read_signature(root)
    _signatures[str(root)] = (now, sig)
    return sig


def _read_signature(root: Traversable) -> tuple:
    try:
        entries = []
        for folder in (os.fspath(root), os.path.join(os.fspath(root), "common")):
            with os.scandir(folder) as it:
                entries += [(e.path, e.stat().st_mtime_ns, e.stat().st_size) for e in it
                            if e.is_file()]
        return tuple(sorted(entries))
    except (TypeError, OSError):  # not a plain folder (a zip): no caching
        return (object(),)


_roots: dict = {}


def _current_root() -> Traversable:
    """kernel_dir(), looked for again at most every SIGNATURE_SECONDS per PYRT_KERNEL_DIR value
    (its three stat calls cost ~25 µs of every query)."""
    env = os.environ.get("PYRT_KERNEL_DIR")
    now = time.monotonic()
    seen = _roots.get(env)
    if seen is not None and now - seen[0] < SIGNATURE_SECONDS:
        return seen[1]
    root = kernel_dir()
    _roots[env] = (now, root)
    return root


def assemble(*family_names: str) -> str:
    """The full program text for one or more families, headers inlined once.

    ``pyrt.kernel_source.assemble("transform")`` shows exactly what is compiled.
    """
    if not family_names:
        raise ValueError("assemble needs at least one kernel family")
    root = _current_root()
    key = (str(root), family_names, _signature(root))
    text = _assembled.get(key)
    if text is None:
        seen: set[str] = set()
        lines: list[str] = []
        for family in family_names:
            _expand(root, f"{family}.cl", seen, lines)
        text = "\n".join(lines) + "\n"
        _assembled[key] = text
    return text


def build_options(precision: str) -> list[str]:
    """Compiler options for a precision. Deliberately no value-unsafe math options."""
    if precision not in PRECISIONS:
        raise ValueError(f"precision must be one of {PRECISIONS}, not {precision!r}")
    return ["-D", f"PYRT_REAL_DOUBLE={1 if precision == 'float64' else 0}"]


_digests: dict[str, str] = {}


def source_digest(text: str) -> str:
    """SHA-256 of a program text, remembered: get_program asks for it on every query, and
    assemble hands back the same text object, so the lookup is by identity."""
    digest = _digests.get(text)
    if digest is None:
        digest = hashlib.sha256(text.encode("utf-8")).hexdigest()
        _digests[text] = digest
    return digest
