"""Finding the OpenCL C sources and assembling one self-contained program text.

The kernels ship in the wheel as ``pyrt/kernels`` and live in ``kernels/`` of a checkout (an
editable install uses the checkout's). ``#include "common/…"`` lines are resolved here, each
header once, with ``#line`` markers so that compiler messages name the right file and line:
nothing depends on the driver's ``-I`` handling or on the files being on a real file system.
"""

from __future__ import annotations

import hashlib
import os
import re
from importlib import resources
from importlib.resources.abc import Traversable
from pathlib import Path

PRECISIONS = ("float32", "float64")

_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"\s*$')


def candidate_dirs() -> list[tuple[str, Traversable]]:
    """The places searched for kernels, in order, with a label for error messages."""
    out: list[tuple[str, Traversable]] = []
    env = os.environ.get("PYRT_KERNEL_DIR")
    if env:
        out.append(("PYRT_KERNEL_DIR", Path(env)))
    out.append(("installed package", resources.files("pyrt") / "kernels"))
    out.append(("checkout", Path(__file__).resolve().parent.parent / "kernels"))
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


def assemble(*family_names: str) -> str:
    """The full program text for one or more families, headers inlined once.

    ``pyrt.kernel_source.assemble("transform")`` shows exactly what is compiled.
    """
    if not family_names:
        raise ValueError("assemble needs at least one kernel family")
    root = kernel_dir()
    seen: set[str] = set()
    lines: list[str] = []
    for family in family_names:
        _expand(root, f"{family}.cl", seen, lines)
    return "\n".join(lines) + "\n"


def build_options(precision: str) -> list[str]:
    """Compiler options for a precision. Deliberately no value-unsafe math options."""
    if precision not in PRECISIONS:
        raise ValueError(f"precision must be one of {PRECISIONS}, not {precision!r}")
    return ["-D", f"PYRT_REAL_DOUBLE={1 if precision == 'float64' else 0}"]


def source_digest(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()
