"""``python -m benchmarks.transform [--quick]``: the 4x4 transform kernel against numpy.

Prints Mpoints/s (medians) for numpy float32 ``p @ A.T + t``, pyrt.math in float64 and the
OpenCL kernel in both precisions, end to end from numpy arrays to numpy results.
"""

from __future__ import annotations

import argparse

from pyrt.demo import run


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="10^6 points, 3 repeats")
    parser.add_argument("--device", default=None)
    args = parser.parse_args(argv)
    n, repeats = (1_000_000, 3) if args.quick else (10_000_000, 7)
    results = run(n_points=n, repeats=repeats, device=args.device)
    base = results["numpy float32 (p @ A.T + t)"]["seconds"]
    print("\nspeed-up over numpy float32:")
    for label, r in results.items():
        print(f"  {label:32} {base / r['seconds']:6.2f}x")


if __name__ == "__main__":
    main()
