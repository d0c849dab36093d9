"""``pyrt export`` (a scene file as POV-Ray SDL) and ``pyrt compare`` (both backends, pixel by
pixel); see README, "Command line"."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from .render_cli import check_size_args


def add_parsers(sub) -> None:
    p = sub.add_parser("export", help="write a scene file as a POV-Ray 3.7 .pov file")
    p.add_argument("scene", metavar="SCENE.toml")
    p.add_argument("-o", "--output", default=None,
                   help="the .pov file (default: the scene's name with .pov)")
    p.add_argument("-W", "--width", type=int, default=None)
    p.add_argument("-H", "--height", type=int, default=None)
    p.add_argument("--aov", choices=("id", "distance", "normal"), default=None,
                   help="write that AOV pass instead of the lit image")
    p.set_defaults(func=run_export)

    p = sub.add_parser("compare", help="render with both backends and compare them",
                       description="Render SCENE with pyrt's kernels and with POV-Ray 3.7 at "
                                   "the same size and report how far apart they are.")
    p.add_argument("scene", metavar="SCENE.toml")
    p.add_argument("-W", "--width", type=int, default=None)
    p.add_argument("-H", "--height", type=int, default=None)
    p.add_argument("--dtype", choices=("float32", "float64"), default="float32")
    p.add_argument("--device", default=None)
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.add_argument("--diff", metavar="OUT.png", default=None,
                   help="write |beauty difference| (scaled to its maximum; magenta where the "
                        "geometry ids differ)")
    p.add_argument("--timeout", type=float, default=600.0)
    p.add_argument("--max-id-mismatch", type=float, default=None, metavar="PERCENT",
                   help="fail when more than PERCENT %% of the pixels have different ids")
    p.add_argument("--max-distance-error", type=float, default=None, metavar="REL",
                   help="fail when the 99.9th percentile relative distance error exceeds REL")
    p.add_argument("--max-normal-error", type=float, default=None, metavar="RAD",
                   help="fail when the 99.9th percentile normal angle exceeds RAD")
    p.add_argument("--max-beauty-diff", type=float, default=None, metavar="X",
                   help="fail when the 99.9th percentile |beauty difference| exceeds X")
    p.add_argument("--min-psnr", type=float, default=None, metavar="DB",
                   help="fail when the beauty PSNR is below DB")
    p.set_defaults(func=run_compare)


def run_export(args: argparse.Namespace) -> int:
    import povexport

    from .scenefile import load_scene

    check_size_args(args)
    out = Path(args.output) if args.output else Path(Path(args.scene).stem + ".pov")
    if out.suffix.lower() != ".pov":
        raise ValueError(f"output {str(out)!r}: expected a .pov file")
    folder = out.parent if str(out.parent) else Path(".")
    if not folder.is_dir():
        raise ValueError(f"output {str(out)!r}: folder {str(folder)!r} does not exist")
    desc = load_scene(args.scene)
    povexport.export(desc, out, args.width, args.height, aov=args.aov)
    return 0


def failures(report: dict, args) -> list[str]:
    """The thresholds (command-line --max-*/--min-*) that the report breaks."""
    out = []
    mismatch = (1 - report["geometry_id"]["agreement"]) * 100
    checks = [
        ("--max-id-mismatch", args.max_id_mismatch, mismatch, "%"),
        ("--max-distance-error", args.max_distance_error,
         report["distance_rel_error"]["p99_9"], ""),
        ("--max-normal-error", args.max_normal_error, report["normal_angle_rad"]["p99_9"], ""),
        ("--max-beauty-diff", args.max_beauty_diff, report["beauty"]["p99_9_abs_diff"], ""),
    ]
    for flag, limit, value, unit in checks:
        if limit is not None and value > limit:
            out.append(f"{flag} {limit:g}{unit}: measured {value:.3g}{unit}")
    psnr = report["beauty"]["psnr_db"]
    if args.min_psnr is not None and psnr < args.min_psnr:
        out.append(f"--min-psnr {args.min_psnr:g}: measured {psnr:.1f} dB")
    return out


def run_compare(args: argparse.Namespace) -> int:
    from .compare import compare_scene, difference_image, format_report
    from .imageio import output_format, write_image
    from .scenefile import load_scene

    check_size_args(args)
    if args.diff:
        output_format(args.diff)
    desc = load_scene(args.scene)
    report, ours, pov = compare_scene(desc, args.width, args.height,
                                      dtype=np.dtype(args.dtype), device=args.device,
                                      timeout=args.timeout)
    broken = failures(report, args)
    report["failed_thresholds"] = broken
    if args.diff:
        write_image(args.diff, difference_image(ours, pov))
    if args.json:
        print(json.dumps(report, indent=2, default=lambda v: None if not math.isfinite(v)
                         else v))
    else:
        print(format_report(report, Path(args.scene).name))
        for line in broken:
            print(f"  FAILED {line}")
    if broken:
        print(f"pyrt compare: {len(broken)} threshold(s) exceeded", file=sys.stderr)
        return 1
    return 0
