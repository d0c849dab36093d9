"""``python -m benchmarks.parity``: the parity suite's figures per scene, as a Markdown table
(README, "Parity with POV-Ray"): both backends at each scene's size (the examples at 256×192,
as in tests/test_povray_parity.py), pyrt in float32 and float64."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pyrt.compare import compare_results
from pyrt.povray_backend import render_povray
from pyrt.renderer import render
from pyrt.scenefile import load_scene

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    scenes = sorted((ROOT / "tests" / "scenes").glob("*.toml"))
    examples = sorted((ROOT / "examples").glob("*.toml"))
    print("| scene | size | dtype | id agreement | distance rel. err. 99.9% / max "
          "| normal angle 99.9% / max (rad) | beauty within 2/255 | beauty max diff |")
    print("|---|---|---|---|---|---|---|---|")
    for path in scenes + examples:
        desc = load_scene(path)
        w, h = (256, 192) if path in examples else (desc.render.width, desc.render.height)
        pov = render_povray(desc, w, h, aovs=("distance", "normal", "geometry_id"))
        for dt in (np.float32, np.float64):
            r = compare_results(render(desc, w, h, dtype=dt), pov)
            g, d, n, b = (r["geometry_id"], r["distance_rel_error"], r["normal_angle_rad"],
                          r["beauty"])
            print(f"| {path.stem} | {w}x{h} | {np.dtype(dt).name} | {g['agreement']:.2%} "
                  f"| {d['p99_9']:.1e} / {d['max']:.1e} | {n['p99_9']:.1e} / {n['max']:.1e} "
                  f"| {b['within_2_of_255']:.3%} | {b['max_abs_diff']:.1e} |")


if __name__ == "__main__":
    main()
