"""The ``pyrt`` command line: ``pyrt devices``, ``pyrt demo``, ``pyrt render``,
``pyrt export``, ``pyrt compare``."""

from __future__ import annotations

import argparse
import sys

from . import __version__
from .errors import PyrtError


def _cmd_devices(args: argparse.Namespace) -> int:
    from .device import device_lines

    for line in device_lines():
        print(line)
    print("(* = the default device: PYRT_DEVICE, else PYOPENCL_CTX, else a GPU, else PoCL;"
          " a device whose compiler fails is passed over)")
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    from .demo import run

    run(n_rays=args.rays, device=args.device)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="pyrt", description=__doc__)
    parser.add_argument("--version", action="version", version=f"pyrt {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    p = sub.add_parser("devices", help="list the OpenCL devices pyrt can use")
    p.set_defaults(func=_cmd_devices)
    p = sub.add_parser("demo", help="run the main job on the default device")
    p.add_argument("--rays", "--points", dest="rays", type=int, default=10_000_000,
                   help="batch size (default 10^7; --points is the old name)")
    p.add_argument("--device", default=None, help="cpu, gpu, pocl or PLATFORM:DEVICE")
    p.set_defaults(func=_cmd_demo)
    from . import pov_cli, render_cli

    render_cli.add_parser(sub)
    pov_cli.add_parsers(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (PyrtError, ValueError, TypeError, OSError) as exc:
        print(f"pyrt {args.command}: error: {exc}", file=sys.stderr)
        return 2 if isinstance(exc, (ValueError, TypeError, OSError)) else 1
    except KeyboardInterrupt:
        print(f"pyrt {args.command}: interrupted", file=sys.stderr)
        return 130
