"""`edl benchmark inprocess`'s breakdown adds up: on the drop, every cycle of the timed
loop is counted in exactly one flight-software phase, each phase's parts are the time of
its own cycles, and the phases' shares of the loop's wall time sum to at most 1 (the
rest is the loop's own glue). It measures; it does not judge a speed."""

from __future__ import annotations

import pytest

from edl_bench.benchmark import _timed_closed_loop
from edl_bench.scenario import load_scenario


def test_the_per_phase_breakdown_covers_every_cycle_once():
    r = _timed_closed_loop(load_scenario("drop"))
    ph = r["by_phase"]
    assert sum(p["cycles"] for p in ph.values()) == r["cycles"]
    assert set(ph) >= {"descent_on_chute"}
    total = sum(p["cycles"] * sum(p["per_cycle_us"].values()) * 1e-6 for p in ph.values())
    parts = r["parts_s"]
    assert total == pytest.approx(sum(v for k, v in parts.items() if k != "glue"), rel=1e-9)
    assert 0.0 < sum(p["share"] for p in ph.values()) <= 1.0


def test_the_monte_carlo_benchmark_accounts_for_its_wall_time():
    """`edl benchmark mc`'s figures on two small cases with one worker: each case's own
    time is in its row, the rate is cases over the wall time, and the campaign's overhead
    is what the cases leave of it (never negative: the cases ran inside the wall time)."""
    from edl_bench.benchmark import run_mc_bench

    r = run_mc_bench("deploy_short", cases=2, workers=(1,))["runs"][1]
    assert r["ok"] + r["violated"] + r["incomplete"] == 2 and r["failed"] == 0
    assert len(r["case_s"]) == 2 and all(0.0 < s < r["wall_s"] for s in r["case_s"])
    assert r["cases_per_hour"] == pytest.approx(3600.0 * 2 / r["wall_s"])
    assert r["overhead_s"] == pytest.approx(r["wall_s"] - sum(r["case_s"]))
    assert r["overhead_s"] > 0.0
    assert r["scaling_efficiency"] == pytest.approx(1.0)
