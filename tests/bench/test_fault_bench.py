"""A fault plan on the real bench (fault_node between the vehicle and the flight software,
over DDS) gives the in-process run's payloads byte for byte, fault records and the
command the vehicle got included, and the same verdicts."""

from __future__ import annotations

import pytest
from _bench import run_edl, summary

from edl_bench.compare import first_difference, payloads

PLAN = "drop_radar_altitude_nan"


def _run(tmp_path_factory, mode: str):
    out = tmp_path_factory.mktemp(f"fault_{mode}") / "run"
    res = run_edl(
        ["run", "--scenario", "drop", "--mode", mode, "--out", str(out), "--no-report",
         "--faults", PLAN]
    )  # fmt: skip
    assert res.returncode == 0, res.stdout + res.stderr
    return out


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    return _run(tmp_path_factory, "bench"), _run(tmp_path_factory, "inprocess")


def test_bench_equals_in_process_with_a_fault_plan(runs):
    bench, inproc = runs
    assert first_difference(bench, inproc) is None
    p = payloads(bench)
    assert len(p["/edl/fault/records"]) == 2
    assert len(p["/edl/fault/command"]) == len(p["/edl/fsw/command"]) > 1000
    # what fsw_node read behind the injector is recorded (a faulted run replays from it)
    assert len(p["/edl/fault/frame"]) == len(p["/edl/fault/imu/increment"]) > 1000
    assert 1000 < len(p["/edl/fault/radar/measurement"]) <= len(p["/edl/fault/frame"])
    assert (bench / "logs" / "fault_node.log").stat().st_size > 0


def test_bench_and_in_process_verdicts_agree(runs):
    bench, inproc = (summary(r)["faults"] for r in runs)
    assert bench["passed"] and inproc["passed"]
    assert bench["expectations"] == inproc["expectations"]
    assert bench["faults"] == inproc["faults"]
