"""``pyrt compare``: the OpenCL backend against POV-Ray on one scene, pixel by pixel.

Both backends render the same size with every AOV they share; the report holds the
geometry-id agreement (and where the disagreements are: on a silhouette, i.e. next to a pixel
of another id in either image, or not), the distance and normal errors where both hit the same
object, the beauty's PSNR and differences (POV-Ray's 16-bit output is clipped to [0, 1], so
pyrt's beauty is clipped too), and each backend's wall time.
"""

from __future__ import annotations

import math
import time

import numpy as np

LSB8 = 1 / 255


def silhouette(ids: np.ndarray) -> np.ndarray:
    """Pixels with a 4-neighbour of another id."""
    edge = np.zeros(ids.shape, bool)
    dx = ids[:, 1:] != ids[:, :-1]
    dy = ids[1:, :] != ids[:-1, :]
    edge[:, 1:] |= dx
    edge[:, :-1] |= dx
    edge[1:, :] |= dy
    edge[:-1, :] |= dy
    return edge


def _stats(values: np.ndarray) -> dict:
    if values.size == 0:
        return {"median": 0.0, "p99_9": 0.0, "max": 0.0}
    return {"median": float(np.median(values)), "p99_9": float(np.quantile(values, 0.999)),
            "max": float(values.max())}


def compare_results(ours, pov) -> dict:
    """The metrics of ``ours`` (OpenCL backend) against ``pov`` (POV-Ray backend), both
    RenderResults of the same size with distance, normal and geometry_id."""
    ids_a, ids_b = ours.geometry_id, pov.geometry_id
    same = ids_a == ids_b
    edge = silhouette(ids_a) | silhouette(ids_b)
    bad = np.argwhere(~same)
    off_edge = np.argwhere(~same & ~edge)
    both = same & (ids_a >= 0)
    rel = np.abs(ours.distance[both].astype(np.float64) - pov.distance[both]) / pov.distance[both]
    na, nb = ours.normal[both].astype(np.float64), pov.normal[both].astype(np.float64)
    cos = np.einsum("ij,ij->i", na, nb) / (np.linalg.norm(na, axis=1) *
                                          np.linalg.norm(nb, axis=1))
    angle = np.arccos(np.clip(cos, -1.0, 1.0))
    diff = np.abs(np.clip(ours.beauty, 0, 1).astype(np.float64) - pov.beauty)
    per_pixel = diff.max(axis=-1)
    mse = float(np.mean(diff ** 2))
    return {
        "width": int(ids_a.shape[1]), "height": int(ids_a.shape[0]),
        "geometry_id": {"agreement": float(same.mean()), "disagreeing_pixels": int(len(bad)),
                        "off_silhouette": int(len(off_edge)),
                        "where": [[int(j), int(i)] for j, i in bad[:20]]},
        "distance_rel_error": _stats(rel),
        "normal_angle_rad": _stats(angle),
        "beauty": {"psnr_db": math.inf if mse == 0 else 10 * math.log10(1 / mse),
                   "max_abs_diff": float(per_pixel.max()),
                   "p99_9_abs_diff": float(np.quantile(per_pixel, 0.999)),
                   "within_2_of_255": float(np.mean(per_pixel <= 2 * LSB8))},
    }


def compare_scene(desc, width=None, height=None, *, dtype=np.float32, device=None,
                  timeout: float = 600.0) -> tuple[dict, object, object]:
    """Render ``desc`` with both backends and compare: (report, ours, pov)."""
    from .povray_backend import render_povray
    from .renderer import Renderer

    aovs = ("distance", "normal", "geometry_id")
    t0 = time.perf_counter()
    ours = Renderer(desc, dtype=dtype, device=device).render(width, height)
    t_ours = time.perf_counter() - t0
    t0 = time.perf_counter()
    pov = render_povray(desc, ours.stats.width, ours.stats.height, aovs=aovs, timeout=timeout)
    t_pov = time.perf_counter() - t0
    report = compare_results(ours, pov)
    report["seconds"] = {"opencl": t_ours, "povray": t_pov}
    report["dtype"] = np.dtype(dtype).name
    return report, ours, pov


def difference_image(ours, pov, gain: float | None = None) -> np.ndarray:
    """|beauty difference| scaled so the largest is 1 (or by ``gain``); pixels whose ids differ
    are magenta."""
    diff = np.abs(np.clip(ours.beauty, 0, 1) - pov.beauty)
    top = float(diff.max())
    img = diff * (gain if gain is not None else (1 / top if top > 0 else 1.0))
    img[ours.geometry_id != pov.geometry_id] = (1, 0, 1)
    return np.clip(img, 0, 1).astype(np.float32)


def format_report(report: dict, scene_name: str = "") -> str:
    g, d, nn, b = (report["geometry_id"], report["distance_rel_error"],
                   report["normal_angle_rad"], report["beauty"])
    s = report["seconds"]
    rows = [
        f"pyrt compare {scene_name} {report['width']}x{report['height']} "
        f"({report['dtype']} kernels vs POV-Ray 3.7)",
        f"  geometry_id agreement   {g['agreement'] * 100:.4f} % ({g['disagreeing_pixels']} "
        f"pixels differ, {g['off_silhouette']} off a silhouette)",
        f"  distance rel. error     median {d['median']:.2e}  99.9% {d['p99_9']:.2e}  "
        f"max {d['max']:.2e}",
        f"  normal angle (rad)      median {nn['median']:.2e}  99.9% {nn['p99_9']:.2e}  "
        f"max {nn['max']:.2e}",
        f"  beauty                  PSNR {b['psnr_db']:.1f} dB  max |diff| {b['max_abs_diff']:.2e}"
        f"  99.9% {b['p99_9_abs_diff']:.2e}  within 2/255: {b['within_2_of_255'] * 100:.3f} %",
        f"  wall time               opencl {s['opencl']:.2f} s, povray {s['povray']:.2f} s",
    ]
    if g["where"]:
        rows.append("  first differing pixels (row, column): " +
                    ", ".join(f"({j}, {i})" for j, i in g["where"][:8]))
    return "\n".join(rows)
