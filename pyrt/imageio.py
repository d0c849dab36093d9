"""Writing and reading images through OpenImageIO, atomically, with POV-Ray's encodings.

- ``.png`` / ``.tif`` / ``.tiff``: RGB (RGBA with ``alpha=True``), 8 or 16 bits, encoded with
  the sRGB curve, POV-Ray 3.7's default ``File_Gamma``, and quantised as POV-Ray does:
  ``floor(clip(srgb(v), 0, 1)·(2^bits − 1) + 0.5)`` (povray-semantics §5). POV-Ray writes no
  TIFF; pyrt gives TIFF the PNG encoding.
- ``.exr``: linear float32, channels R, G, B, A, then the AOVs (``distance``, ``normal.X``,
  ``normal.Y``, ``normal.Z``, ``geometry_id``, ``primitive_id``; ids stored as float, exact
  below 2^24).
- ``.npz``: arrays ``beauty`` (H, W, 3) float32 linear, ``alpha`` (H, W) float32 and the AOVs.

Every file is written to a temporary name in the target folder and renamed into place, so an
error or Ctrl-C never leaves a partial file or a stray temporary.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path

import numpy as np

IMAGE_EXTENSIONS = (".png", ".exr", ".tif", ".tiff", ".npz")
AOV_NAMES = ("distance", "normal", "geometry_id", "primitive_id")
_AOV_FORMATS = (".exr", ".npz")


class ImageFileError(OSError):
    """An image file that cannot be written or read (the message names the file and why)."""


def output_format(path: str | os.PathLike, aovs: tuple[str, ...] = ()) -> str:
    """The extension of ``path`` (lower case) after checking that pyrt can write it with the
    AOVs asked for and that its folder exists and is writable; ValueError otherwise."""
    p = Path(path)
    ext = p.suffix.lower()
    if ext not in IMAGE_EXTENSIONS:
        raise ValueError(f"output {os.fspath(p)!r}: unknown extension {p.suffix!r}; expected "
                         f"one of {', '.join(IMAGE_EXTENSIONS)}")
    if aovs and ext not in _AOV_FORMATS:
        raise ValueError(f"output {os.fspath(p)!r}: AOVs ({','.join(aovs)}) need an .exr or "
                         f".npz output, not {ext}")
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise ValueError(f"output {os.fspath(p)!r}: folder {os.fspath(folder)!r} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ValueError(f"output {os.fspath(p)!r}: folder {os.fspath(folder)!r} is not "
                         "writable")
    if p.is_dir():
        raise ValueError(f"output {os.fspath(p)!r} is a directory")
    return ext


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[str]:
    """A temporary path next to ``path`` (same extension, so format detection works); renamed
    onto ``path`` when the block succeeds, deleted when it raises (KeyboardInterrupt too)."""
    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=f".tmp{p.suffix}", dir=folder)
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp's 0600 would make the output private
        os.replace(tmp, p)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def srgb_encode(v: np.ndarray) -> np.ndarray:
    """POV-Ray's sRGB transfer curve (threshold 0.0031308), float32, on values clipped to
    [0, 1]."""
    v = np.clip(np.asarray(v, np.float32), np.float32(0), np.float32(1))
    lo = v * np.float32(12.92)
    hi = np.float32(1.055) * np.power(v, np.float32(1 / 2.4)) - np.float32(0.055)
    return np.where(v <= np.float32(0.0031308), lo, hi).astype(np.float32)


def quantize(encoded: np.ndarray, bits: int) -> np.ndarray:
    """``floor(clip(v, 0, 1)·(2^bits − 1) + 0.5)`` as uint8 / uint16 (POV-Ray's rounding)."""
    top = np.float32((1 << bits) - 1)
    q = np.floor(np.clip(encoded, 0, 1).astype(np.float32) * top + np.float32(0.5))
    return q.astype(np.uint8 if bits == 8 else np.uint16)


def encoded_pixels(beauty: np.ndarray, alpha: np.ndarray | None, bits: int) -> np.ndarray:
    """``quantize(srgb_encode(beauty))`` (with ``quantize(alpha)`` as a fourth channel when
    given), a band of rows at a time: the temporaries stay small and are reused, where whole-
    image ones are fresh pages each (3-4x slower for a 1024x768 image in a new process)."""
    h, w = beauty.shape[:2]
    out = np.empty((h, w, 3 if alpha is None else 4), np.uint8 if bits == 8 else np.uint16)
    rows = max(1, (1 << 16) // max(w, 1))
    for r in range(0, h, rows):
        out[r:r + rows, :, :3] = quantize(srgb_encode(beauty[r:r + rows]), bits)
        if alpha is not None:
            out[r:r + rows, :, 3] = quantize(alpha[r:r + rows], bits)
    return out


def write_image(path: str | os.PathLike, beauty: np.ndarray, alpha: np.ndarray | None = None,
                aovs: Mapping[str, np.ndarray] | None = None, *, bits: int = 8,
                write_alpha: bool = False) -> None:
    """Write a linear ``beauty`` (H, W, 3) image and optional AOVs to ``path`` by extension
    (see the module docstring). ``bits`` (8 or 16) applies to PNG and TIFF; ``write_alpha``
    adds the alpha channel there (EXR and npz always carry it)."""
    aovs = dict(aovs or {})
    ext = output_format(path, tuple(aovs))
    if bits not in (8, 16):
        raise ValueError(f"bits must be 8 or 16, got {bits!r}")
    beauty = np.asarray(beauty, np.float32)
    h, w = beauty.shape[:2]
    if alpha is None:
        alpha = np.ones((h, w), np.float32)
    alpha = np.asarray(alpha, np.float32)
    with atomic_path(path) as tmp:
        if ext == ".npz":
            with open(tmp, "wb") as fh:
                np.savez(fh, beauty=beauty, alpha=alpha, **aovs)
        elif ext == ".exr":
            _write_exr(tmp, beauty, alpha, aovs)
        else:
            rgb = encoded_pixels(beauty, alpha if write_alpha else None, bits)
            _write_oiio(tmp, rgb, None, {"oiio:ColorSpace": "sRGB"})


def exr_channels(beauty, alpha, aovs: Mapping[str, np.ndarray]) -> tuple[list[str], np.ndarray]:
    names = ["R", "G", "B", "A"]
    planes = [beauty[..., 0], beauty[..., 1], beauty[..., 2], alpha]
    for name in AOV_NAMES:
        if name not in aovs:
            continue
        a = np.asarray(aovs[name])
        if a.ndim == 3:
            names += [f"{name}.{c}" for c in "XYZ"[: a.shape[2]]]
            planes += [a[..., k] for k in range(a.shape[2])]
        else:
            names.append(name)
            planes.append(a)
    return names, np.stack([np.asarray(p, np.float32) for p in planes], axis=-1)


def _write_exr(tmp: str, beauty, alpha, aovs) -> None:
    names, pixels = exr_channels(beauty, alpha, aovs)
    _write_oiio(tmp, pixels, names, {"oiio:ColorSpace": "Linear", "compression": "zip"})


def _write_oiio(tmp: str, pixels: np.ndarray, channel_names, attributes: dict) -> None:
    import OpenImageIO as oiio

    h, w, c = pixels.shape
    fmt = {np.dtype(np.uint8): oiio.UINT8, np.dtype(np.uint16): oiio.UINT16,
           np.dtype(np.float32): oiio.FLOAT}[pixels.dtype]
    spec = oiio.ImageSpec(w, h, c, fmt)
    if channel_names is not None:
        spec.channelnames = tuple(channel_names)
    elif c == 4:
        spec.alpha_channel = 3
    for key, value in attributes.items():
        spec.attribute(key, value)
    out = oiio.ImageOutput.create(tmp)
    if out is None:
        raise ImageFileError(f"OpenImageIO cannot write {tmp!r}: {oiio.geterror()}")
    try:
        if not out.open(tmp, spec) or not out.write_image(np.ascontiguousarray(pixels)):
            raise ImageFileError(f"writing {tmp!r} failed: {out.geterror()}")
    finally:
        out.close()


def read_image(path: str | os.PathLike) -> tuple[np.ndarray, list[str]]:
    """The pixels of an image file as stored (uint8/uint16/float32, (H, W, C)) and its
    channel names, read with OpenImageIO."""
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(os.fspath(path))
    if inp is None:
        raise ImageFileError(f"cannot read image {os.fspath(path)!r}: {oiio.geterror()}")
    try:
        spec = inp.spec()
        pixels = inp.read_image(spec.format)
        names = list(spec.channelnames)
    finally:
        inp.close()
    if pixels is None:
        raise ImageFileError(f"cannot read image {os.fspath(path)!r}")
    return np.asarray(pixels), names
