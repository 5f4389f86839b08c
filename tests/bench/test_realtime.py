"""Real-time pacing on the bench (edl run --pacing realtime): the cycles follow the wall
clock at the asked rate, the timing statistics are on /diagnostics and in summary.json,
and the events keep the lock-step run's within the stated tolerance; a deadline policy of
'fail' ends the run at the first late command."""

from __future__ import annotations

import pytest
from _bench import run_edl, summary

pytestmark = pytest.mark.realtime  # timing on a quiet machine (Makefile)

RATE = 2.0
# A command that misses its cycle acts one cycle late; the drop's one trigger (separation
# at 940 m of radar altitude) then moves by the cycles lost around it. Tolerances stated
# in the README: 5 cycles for the separation, 0.5 s for touchdown.
SEPARATION_CYCLES = 5
TOUCHDOWN_S = 0.5


@pytest.fixture(scope="module")
def realtime_drop(tmp_path_factory):
    out = tmp_path_factory.mktemp("realtime") / "run"
    args = ["run", "--scenario", "drop", "--out", str(out), "--no-report"]
    res = run_edl([*args, "--pacing", "realtime", "--rate", str(RATE)])
    assert res.returncode == 0, res.stdout + res.stderr
    assert "edl run: real time x2: cycle period" in res.stdout
    return out


@pytest.mark.slow
def test_realtime_timing_statistics_are_present_and_sane(realtime_drop):
    t = summary(realtime_drop)["timing"]
    sim, fsw = t["sim_node"], t["fsw_node"]
    budget = 50.0 / RATE  # [ms] a 50 ms cycle at x2
    assert sim["rate"] == RATE and sim["cycle_budget_ms"] == pytest.approx(budget)
    assert sim["period_p50_ms"] == pytest.approx(budget, rel=0.05)
    assert sim["period_max_ms"] >= sim["period_p99_ms"] >= sim["period_p50_ms"]
    assert 0.0 < sim["sensor_to_command_p50_ms"] < budget
    assert sim["cycles"] > 1500 and sim["period_n"] > 1500
    for k in ("late_commands", "overruns", "missing_commands"):
        assert 0 <= sim[k] < sim["cycles"] / 2, (k, sim[k])
    assert 0.0 < fsw["compute_p50_ms"] < budget and fsw["compute_n"] > 1500
    # fsw_node on its own clock, slaved to the IMU's samples: most frames have a new one
    # (under load a few do not: measured 5 % here beside a Monte Carlo)
    assert fsw["frame_period_ms"] == pytest.approx(budget)
    assert fsw["frames"] > 1500 and fsw["frames_without_new_imu"] < 0.25 * fsw["frames"]


@pytest.mark.slow
def test_the_report_plots_and_tables_the_timing(realtime_drop, drop_inprocess, tmp_path):
    """The report of a real-time run has its timing section: each node's last statistics
    as in summary.json, and their history plotted; a lock-step report has none."""
    from edl_bench.report import timing_section, write_report

    page = write_report(realtime_drop, tmp_path / "rep").read_text()
    t = summary(realtime_drop)["timing"]
    assert "## Timing (real-time pacing, /diagnostics)" in page
    line = next(x for x in page.splitlines() if "`period_p50_ms`" in x)
    assert float(line.split("|")[3]) == pytest.approx(t["sim_node"]["period_p50_ms"], rel=1e-5)
    assert (tmp_path / "rep" / "timing.png").stat().st_size > 5_000
    assert timing_section(drop_inprocess, tmp_path) == []  # lock-step: no /diagnostics


@pytest.mark.slow
def test_realtime_events_keep_the_lockstep_run_within_tolerance(realtime_drop, drop_inprocess):
    rt, ls = summary(realtime_drop), summary(drop_inprocess)
    assert rt["figures"]["separation_cycle"] == pytest.approx(
        ls["figures"]["separation_cycle"], abs=SEPARATION_CYCLES
    )
    assert rt["figures"]["touchdown_time_s"] == pytest.approx(
        ls["figures"]["touchdown_time_s"], abs=TOUCHDOWN_S
    )


def test_deadline_policy_fail_ends_the_run_at_the_first_late_command(tmp_path):
    # 50 ms of sim time in 50 us of wall time: no flight software answers in that
    out = tmp_path / "run"
    res = run_edl(
        ["run", "--scenario", "drop", "--out", str(out), "--no-report", "--pacing", "realtime",
         "--rate", "1000", "--deadline-policy", "fail"]
    )  # fmt: skip
    assert res.returncode == 1, res.stdout + res.stderr
    assert "bench failed: deadline missed: no fsw/command for cycle" in res.stderr
    log = (out / "logs" / "sim_node.log").read_text()
    assert "deadline missed: no fsw/command for cycle" in log


def test_realtime_is_refused_in_process(tmp_path):
    res = run_edl(
        ["run", "--scenario", "drop", "--mode", "inprocess", "--pacing", "realtime",
         "--out", str(tmp_path / "run")]
    )  # fmt: skip
    assert res.returncode == 2 and "--pacing realtime: on the bench only" in res.stderr
