"""``python -m benchmarks.render [--quick]``: the renderer against POV-Ray 3.7 (issues 5, 6).

``examples/showcase.toml`` and ``examples/torus.toml`` at 1024×768 with shadows and
reflections, and POV-Ray on the same scenes as povexport writes them, run side by side in this
process, in turns:

- trace: pyrt's camera rays, hits, shadows and shading (``RenderStats.trace_seconds``) of the
  image alone (``aovs=()``, what POV-Ray computes; with every AOV too, and a new Renderer's
  first image, whose output arrays are fresh pages, for the record) of a Renderer that has
  rendered before (a frame loop's steady state: its dropped results' arrays are reused) against
  POV-Ray's "Trace Time"; rays counted POV-Ray's way (camera + reflected: POV-Ray counts its
  shadow rays apart) and with the shadow rays too;
- process: the wall time of a whole ``pyrt render`` (Python start, device, kernels from the
  cache, render, PNG) against the whole ``povray`` process (parse, render, PNG), and that of
  ``pyrt render --backend povray`` (export, povray, PNG read back and written again).

Medians of several runs; this 2-core machine is noisy. Targets: trace ≥ 10× POV-Ray's Mrays/s,
process ≤ 0.5× POV-Ray's wall time.
"""

from __future__ import annotations

import argparse
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


from pyrt.renderer import Renderer
from pyrt.scenefile import load_scene

ROOT = Path(__file__).resolve().parent.parent
SCENES = [ROOT / "examples" / "showcase.toml", ROOT / "examples" / "torus.toml"]


def povray_run(pov: Path, width: int, height: int, tmp: Path) -> tuple[float, float, int]:
    """(process wall seconds, trace seconds, rays) of one povray run, 2 threads."""
    ini = tmp / "batch.ini"
    ini.write_text("Display=off\nAntialias=off\nVerbose=off\nPause_When_Done=off\n")
    (tmp / "home").mkdir(exist_ok=True)
    env = {"HOME": str(tmp / "home"), "POVINI": str(ini), "PATH": "/usr/bin:/bin"}
    t0 = time.perf_counter()
    proc = subprocess.run(["povray", f"+I{pov}", f"+O{tmp / 'pov.png'}", f"+W{width}",
                           f"+H{height}", "-D", "-A", "+FN8", "+WT2", "-GR"], env=env,
                          capture_output=True, text=True, cwd=tmp, check=True)
    wall = time.perf_counter() - t0
    trace = float(re.search(r"Trace Time:.*\(([\d.]+) seconds\)", proc.stderr).group(1))
    rays = int(re.search(r"^Rays:\s+(\d+)", proc.stderr, re.M).group(1))
    return wall, trace, rays


def pyrt_process(scene: Path, width: int, height: int, tmp: Path,
                 backend: str = "opencl") -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "pyrt", "render", str(scene), "-W", str(width),
                    "-H", str(height), "-o", str(tmp / "pyrt.png"), "--quiet", "--backend",
                    backend], check=True)
    return time.perf_counter() - t0


def bench_scene(scene: Path, w: int, h: int, repeats: int, have_povray: bool) -> None:
    import povexport

    desc = load_scene(scene)
    renderer = Renderer(desc)
    renderer.render(64, 48)  # builds the programs
    traces, traces_aov, traces_fresh, pov, procs, pov_backend = [], [], [], [], [], []
    with tempfile.TemporaryDirectory() as tmpdir:
        tmp = Path(tmpdir)
        pov_file = tmp / "scene.pov"
        povexport.export(desc, pov_file, w, h)
        pyrt_process(scene, 64, 48, tmp)  # the kernel cache is warm, as for any second run
        for _ in range(repeats):  # in turns, so drift hits both alike
            # the image alone, as POV-Ray makes it (and `pyrt render -o x.png` asks for);
            # with every AOV too, for the record
            traces.append(renderer.render(w, h, aovs=()).stats)
            traces_aov.append(renderer.render(w, h).stats)
            # a new Renderer: its output arrays are fresh pages, as in a first render
            traces_fresh.append(Renderer(desc).render(w, h, aovs=()).stats)
            procs.append(pyrt_process(scene, w, h, tmp))
            if have_povray:
                pov.append(povray_run(pov_file, w, h, tmp))
                pov_backend.append(pyrt_process(scene, w, h, tmp, "povray"))
    trace_s = statistics.median(s.trace_seconds for s in traces)
    s = traces[0]
    pov_way = s.primary_rays + s.reflected_rays
    print(f"{scene.name} {w}x{h}, {len(desc.objects)} objects, {len(desc.lights)} lights, "
          f"medians of {repeats} runs")
    print(f"  pyrt   trace {trace_s * 1e3:7.1f} ms  rays: {s.primary_rays} camera, "
          f"{s.shadow_rays} shadow, {s.reflected_rays} reflected")
    print(f"         {pov_way / trace_s / 1e6:6.2f} Mrays/s counted as POV-Ray does "
          f"(camera + reflected), {s.rays / trace_s / 1e6:6.2f} with shadow rays; "
          f"with every AOV {statistics.median(t.trace_seconds for t in traces_aov) * 1e3:.1f} ms; "
          f"a new Renderer's first image (fresh output pages) "
          f"{statistics.median(t.trace_seconds for t in traces_fresh) * 1e3:.1f} ms")
    proc_s = statistics.median(procs)
    print(f"         pyrt render process {proc_s:.2f} s wall")
    if not have_povray:
        print("  povray not installed (make test installs it): no comparison")
        return
    pov_wall = statistics.median(p[0] for p in pov)
    pov_trace = statistics.median(p[1] for p in pov)
    pov_rays = pov[0][2]
    pov_rate = pov_rays / pov_trace / 1e6
    print(f"  povray trace {pov_trace * 1e3:7.1f} ms  {pov_rays} rays: {pov_rate:6.2f} Mrays/s; "
          f"process {pov_wall:.2f} s wall (2 threads); pyrt render --backend povray "
          f"{statistics.median(pov_backend):.2f} s")
    ratio = (pov_way / trace_s / 1e6) / pov_rate
    print(f"  trace: pyrt {ratio:.2f}x POV-Ray's Mrays/s (target >= 10x: "
          f"{'met' if ratio >= 10 else 'NOT met'})")
    pr = proc_s / pov_wall
    print(f"  process: pyrt {pr:.2f}x POV-Ray's wall time (target <= 0.5x: "
          f"{'met' if pr <= 0.5 else 'NOT met'})")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats")
    args = ap.parse_args(argv)
    repeats = 3 if args.quick else 7
    have_povray = shutil.which("povray") is not None
    for scene in SCENES:
        bench_scene(scene, 1024, 768, repeats, have_povray)


if __name__ == "__main__":
    main()
