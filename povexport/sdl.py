"""Writing values as POV-Ray SDL text: finite numbers in shortest round-trip form, vectors,
and comments that no user text can break out of."""

from __future__ import annotations

import math
import re

import numpy as np


class ExportError(ValueError):
    """A value that cannot be written to a .pov file (non-finite number, bad type)."""


def sdl_number(value, what: str = "value") -> str:
    """``repr`` of a finite float (it reads back exactly), or an int; ExportError for NaN,
    Inf, booleans and anything that is not a real number."""
    if isinstance(value, (bool, np.bool_)):
        raise ExportError(f"{what}: expected a number, got {value!r}")
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ExportError(f"{what}: expected a number, got {value!r}") from None
    if not math.isfinite(v):
        raise ExportError(f"{what}: POV-Ray needs finite numbers, got {v!r}")
    text = repr(v)
    return text[:-2] if text.endswith(".0") else text


def sdl_vector(values, what: str = "vector") -> str:
    """``<x, y, z>`` (any length) from finite numbers."""
    vals = list(np.asarray(values, dtype=object).reshape(-1))
    return "<" + ", ".join(sdl_number(v, what) for v in vals) + ">"


# Letters, digits, spaces and a few harmless marks: nothing that can end a comment (newline,
# "*/"), open a directive ("#") or a block ("{", "}"), or quote.
_SAFE_NAME = re.compile(r"[A-Za-z0-9 _.,:;+\-()\[\]=]{1,80}")


def safe_comment(text: str | None) -> str | None:
    """``text`` if it can be written inside a ``//`` comment unchanged, else None (dropped)."""
    if not isinstance(text, str) or not _SAFE_NAME.fullmatch(text):
        return None
    return text
