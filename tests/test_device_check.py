"""benchmarks.device_check, the script a session with a GPU machine runs there. No GPU here:
its target is the CPU device running the one-ray-per-work-item build GPUs get (a second
context, whose queries.lanes is patched to 1), its reference the CPU's packet build, two
different code paths whose answers must agree exactly."""

from __future__ import annotations

import json

import numpy as np
import pyopencl as cl

from benchmarks import device_check
from pyrt import queries
from pyrt.device import get_device


def test_the_one_lane_build_against_the_packet_build_agrees_exactly(monkeypatch):
    reference = get_device("cpu")
    target = get_device(cl.Context([reference.device]))  # another ComputeDevice, same chip
    packet_lanes = queries.lanes
    monkeypatch.setattr(queries, "lanes", lambda cd, precision="float32": (
        1 if cd is target else packet_lanes(cd, precision)))
    assert queries.lanes(target) == 1 < queries.lanes(reference)
    report = device_check.check(target, reference, 1 << 10)
    names = {(row["workload"], row["precision"]) for row in report["workloads"]}
    assert {"primitives", "sphere", "torus", "mesh"} == {name for name, _ in names}
    for row in report["workloads"]:
        assert row["agrees"], row
        assert row["hit_miss_differ"] == row["geometry_differs"] == 0, row
        assert row["t_rel_max"] == 0.0, row
        assert row["hits"] > 0, row  # every workload's rays meet its scene
        assert row["target_mrays_s"] > 0, row
    assert report["all_agree"]


def test_compare_counts_what_differs():
    ref = {"hit": np.array([True, True, False, True]), "geometry_ids": np.array([0, 1, -1, 2]),
           "t_hit": np.array([1.0, 2.0, np.inf, 4.0])}
    got = {"hit": np.array([True, False, False, True]),
           "geometry_ids": np.array([0, -1, -1, 3]),
           "t_hit": np.array([1.0 + 1e-6, np.inf, np.inf, 4.0])}
    out = device_check.compare(got, ref, "float32")
    assert out["hit_miss_differ"] == 1
    assert out["geometry_differs"] == 1
    assert np.isclose(out["t_rel_max"], 1e-6)
    assert not out["agrees"]  # one flipped ray of four is far above 1 in 10^4


def test_main_writes_the_report_and_names_a_bad_device(tmp_path, capsys):
    path = tmp_path / "report.json"
    assert device_check.main(["--device", "cpu", "--rays", "256", "--json", str(path)]) == 0
    report = json.loads(path.read_text())
    assert report["all_agree"]
    assert report["rays"] == 256
    assert device_check.main(["--device", "nosuchdevice"]) == 2
    assert "nosuchdevice" in capsys.readouterr().err
