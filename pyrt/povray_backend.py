"""``pyrt render --backend povray``: the same scene rendered by POV-Ray 3.7 itself.

povexport writes the lit image and, for AOVs, flat emissive passes (povexport.passes); each
runs as povray-semantics §9 recommends: headless (``-D``), antialiasing off, 16-bit linear PNG
(``+FN16 File_Gamma=1.0``), one thread per core, in a private temporary folder with its own
HOME and INI (so no stray ``povray.ini`` or user configuration is read), under a timeout. The
PNGs are read back with OpenImageIO into the same :class:`~pyrt.renderer.RenderResult` as the
OpenCL backend (beauty clipped to [0, 1] by POV-Ray's 16-bit output).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from .errors import PyrtError
from .imageio import read_image
from .renderer import RenderResult, RenderStats, image_size, parse_aovs

POVRAY_INI = ("Display=off\nAntialias=off\nOutput_File_Type=N\nBits_Per_Color=16\n"
              "File_Gamma=1.0\nVerbose=off\nPause_When_Done=off\n")
DEFAULT_TIMEOUT = 600.0


class PovrayError(PyrtError, RuntimeError):
    """POV-Ray is missing, failed (its own message and the .pov line), or timed out."""


def povray_executable() -> str:
    exe = shutil.which("povray")
    if exe is None:
        raise PovrayError("povray is not installed: install POV-Ray 3.7 (Debian/Ubuntu package "
                          "'povray': sudo apt-get install povray; make test installs it)")
    return exe


class PovrayRun:
    """One povray invocation's results: the image, its statistics and wall time."""

    def __init__(self, pixels: np.ndarray, stderr: str, seconds: float) -> None:
        self.pixels = pixels
        self.stderr = stderr
        self.seconds = seconds

    def stat(self, label: str) -> int:
        m = re.search(rf"^{label}:\s+(\d+)", self.stderr, re.M)
        return int(m.group(1)) if m else 0

    @property
    def trace_seconds(self) -> float:
        m = re.search(r"Trace Time:.*\(([\d.]+) seconds\)", self.stderr)
        return float(m.group(1)) if m else float("nan")


def run_povray(pov_text: str, width: int, height: int, workdir: Path, name: str, *,
               timeout: float = DEFAULT_TIMEOUT, threads: int | None = None) -> PovrayRun:
    """Render ``pov_text`` in ``workdir`` (private, writable) and return its 16-bit image."""
    exe = povray_executable()
    home = workdir / "home"
    home.mkdir(exist_ok=True)
    ini = workdir / "pyrt.ini"
    ini.write_text(POVRAY_INI)
    pov = workdir / f"{name}.pov"
    pov.write_text(pov_text, encoding="ascii")
    png = workdir / f"{name}.png"
    fatal = workdir / f"{name}.fatal.txt"
    env = {"HOME": str(home), "POVINI": str(ini), "PATH": os.environ.get("PATH", "/usr/bin"),
           "LANG": "C"}
    threads = threads or os.cpu_count() or 1
    cmd = [exe, f"+I{pov.name}", f"+O{png.name}", f"+W{width}", f"+H{height}", "-D", "-A",
           "+FN16", "File_Gamma=1.0", f"+WT{threads}", "-GR", f"+GF{fatal.name}"]
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, cwd=workdir, env=env, capture_output=True, text=True,
                              timeout=timeout)
    except subprocess.TimeoutExpired:
        raise PovrayError(f"povray did not finish {name}.pov within {timeout:g} s "
                          "(raise --timeout)") from None
    seconds = time.perf_counter() - t0
    if proc.returncode != 0 or not png.is_file():
        detail = fatal.read_text(errors="replace").strip() if fatal.is_file() else ""
        detail = detail or proc.stderr.strip()[-2000:]
        raise PovrayError(f"povray failed on {name}.pov (exit {proc.returncode}): {detail}")
    pixels, _ = read_image(png)
    return PovrayRun(pixels, proc.stderr, seconds)


def render_povray(desc, width: int | None = None, height: int | None = None, *, aovs=(),
                  alpha: bool = False, timeout: float = DEFAULT_TIMEOUT,
                  keep_dir: str | os.PathLike | None = None,
                  threads: int | None = None) -> RenderResult:
    """Render ``desc`` with POV-Ray: the lit image, plus one pass per AOV in ``aovs``
    (distance, normal, geometry_id; ``alpha=True`` also runs the id pass for coverage).
    ``keep_dir`` receives the generated .pov files and POV-Ray's PNGs."""
    import povexport
    from povexport import passes

    w = image_size("width", desc.render.width if width is None else width)
    h = image_size("height", desc.render.height if height is None else height)
    names = parse_aovs(aovs)
    if "primitive_id" in names:
        raise ValueError("the povray backend has no primitive_id AOV (POV-Ray cannot report "
                         "which part of a shape was hit); use --backend opencl")
    povray_executable()
    with tempfile.TemporaryDirectory(prefix="pyrt-povray-") as tmp:
        work = Path(tmp)
        runs: dict[str, PovrayRun] = {}
        wanted = [None]
        if alpha or names:
            wanted.append("id")
        wanted += [a for a in ("distance", "normal") if a in names]
        for aov in wanted:
            label = aov or "beauty"
            runs[label] = run_povray(povexport.to_pov(desc, w, h, aov=aov), w, h, work, label,
                                     timeout=timeout, threads=threads)
        if keep_dir is not None:
            dest = Path(keep_dir)
            dest.mkdir(parents=True, exist_ok=True)
            for f in work.iterdir():
                if f.suffix in (".pov", ".png"):
                    shutil.copy2(f, dest / f.name)
    beauty = (runs["beauty"].pixels[..., :3].astype(np.float64) / 65535).astype(np.float32)
    ids = passes.decode_ids(runs["id"].pixels) if "id" in runs else None
    hit = None if ids is None else ids >= 0
    distance = normal = None
    if "distance" in runs:
        distance = np.where(hit, passes.decode_distance(runs["distance"].pixels),
                            np.inf).astype(np.float32)
    if "normal" in runs:
        normal = np.where(hit[..., None], passes.decode_normals(runs["normal"].pixels),
                          0).astype(np.float32)
    main = runs["beauty"]
    stats = RenderStats(w, h, primary_rays=w * h,
                        shadow_rays=main.stat("Shadow Ray Tests"),
                        reflected_rays=main.stat("Reflected Rays"),
                        trace_seconds=main.trace_seconds,
                        wall_seconds=sum(r.seconds for r in runs.values()))
    return RenderResult(beauty=beauty, alpha=None if hit is None else hit.astype(np.float32),
                        distance=distance, normal=normal,
                        geometry_id=ids if "geometry_id" in names else None,
                        primitive_id=None, stats=stats, backend="povray")
