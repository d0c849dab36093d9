"""``pyrt render SCENE.toml``: a scene file in, an image out (README, "Command line").

Everything the user can get wrong is checked before the render starts (scene file, output
extension and folder, AOV names, device), and reported as one line naming the file, the
object and the field, with exit status 2. The output appears atomically, at the end.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np


BACKENDS = ("opencl", "povray")


def add_parser(sub) -> None:
    p = sub.add_parser("render", help="render a TOML scene file to an image",
                       description="Render a TOML scene file (README, 'Scene file') with "
                                   "POV-Ray's camera and classic lighting.")
    p.add_argument("scene", metavar="SCENE.toml", help="the scene file")
    p.add_argument("-o", "--output", default=None,
                   help="output image: .png, .exr, .tif/.tiff or .npz (default: the scene's "
                        "name with .png, in the current folder)")
    p.add_argument("--backend", choices=BACKENDS, default="opencl",
                   help="opencl: pyrt's kernels (default); povray: POV-Ray 3.7")
    p.add_argument("-W", "--width", type=int, default=None, help="image width in pixels")
    p.add_argument("-H", "--height", type=int, default=None, help="image height in pixels")
    p.add_argument("--aov", default="",
                   help="extra outputs, comma-separated: distance,normal,geometry_id,"
                        "primitive_id (needs .exr or .npz)")
    p.add_argument("--dtype", choices=("float32", "float64"), default="float32",
                   help="precision of the ray kernels (default float32)")
    p.add_argument("--device", default=None, help="cpu, gpu, pocl or PLATFORM:DEVICE")
    p.add_argument("--bits", type=int, choices=(8, 16), default=8,
                   help="bits per channel of PNG and TIFF output (default 8, as POV-Ray)")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    p.add_argument("--keep-pov", metavar="DIR", default=None,
                   help="povray backend: keep the generated .pov files and POV-Ray's images "
                        "in DIR")
    p.add_argument("--timeout", type=float, default=600.0,
                   help="povray backend: seconds each POV-Ray run may take (default 600)")
    p.set_defaults(func=run)


class _Progress:
    """A tqdm bar on stderr for renders that take over about a second; nothing when stderr is
    not a terminal or --quiet was given."""

    def __init__(self, enabled: bool, label: str) -> None:
        self.bar = None
        self.enabled = enabled and sys.stderr.isatty()
        self.label = label

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled:
            return
        if self.bar is None:
            from tqdm import tqdm

            self.bar = tqdm(total=total, unit="px", unit_scale=True, desc=self.label,
                            delay=1.0, leave=False, file=sys.stderr)
        self.bar.update(done - self.bar.n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def check_size_args(args: argparse.Namespace) -> None:
    """-W/-H, when given, as the renderer accepts them (the message names the flag)."""
    from .renderer import image_size

    for name in ("width", "height"):
        if getattr(args, name) is not None:
            image_size(f"--{name}", getattr(args, name))


def run(args: argparse.Namespace) -> int:
    from .imageio import output_format, write_image
    from .renderer import Renderer, parse_aovs
    from .scenefile import load_scene

    t0 = time.perf_counter()
    aovs = parse_aovs(args.aov)
    out = Path(args.output) if args.output else Path(Path(args.scene).stem + ".png")
    output_format(out, aovs)
    check_size_args(args)
    desc = load_scene(args.scene)
    if args.timeout <= 0:
        raise ValueError(f"--timeout must be > 0 seconds, got {args.timeout}")
    if args.backend == "povray":
        from .povray_backend import render_povray

        result = render_povray(desc, args.width, args.height, aovs=aovs,
                               alpha=out.suffix.lower() in (".exr", ".npz"),
                               timeout=args.timeout, keep_dir=args.keep_pov)
    else:
        renderer = Renderer(desc, dtype=np.dtype(args.dtype), device=args.device)
        progress = _Progress(not args.quiet, Path(args.scene).name)
        try:
            result = renderer.render(args.width, args.height, progress=progress,
                                     aovs=aovs)  # only what the output holds
        finally:
            progress.close()
    write_image(out, result.beauty, result.alpha, result.aovs(aovs), bits=args.bits)
    if not args.quiet:
        s = result.stats
        print(f"pyrt render ({args.backend}): {os.fspath(out)} {s.width}x{s.height} in "
              f"{time.perf_counter() - t0:.2f} s (trace {s.trace_seconds:.3f} s, "
              f"{s.rays / 1e6:.2f} Mrays: {s.primary_rays} camera, {s.shadow_rays} shadow, "
              f"{s.reflected_rays} reflected; {s.mrays_per_second:.1f} Mrays/s)",
              file=sys.stderr)
    return 0
