"""`edl run --record summary`: in process, the run's summary without a bag. Its events and
figures equal those of the same run recorded in full (the figures come from the cores'
outputs either way), nothing else is written, and the bench refuses it by name.
`--record none`: the same flight with nothing written at all (the result line only)."""

from __future__ import annotations

from _bench import REPO, run_edl, summary

# wall-clock figures differ from run to run
WALL = {"wall_time_s", "run_wall_time_s", "sim_to_wall_ratio"}


def test_summary_only_equals_the_recorded_runs_summary(drop_inprocess, tmp_path):
    out = tmp_path / "s"
    res = run_edl(
        ["run", "--scenario", "drop", "--mode", "inprocess", "--record", "summary",
         "--out", str(out)]
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    assert "bag     none" in res.stdout and "report  none" in res.stdout
    assert sorted(p.name for p in out.iterdir()) == ["summary.json"]
    got, want = summary(out), summary(drop_inprocess)
    assert got["bag"] is None
    assert got["events"] == want["events"]
    figs = {k: v for k, v in got["figures"].items() if k not in WALL}
    assert figs == {k: v for k, v in want["figures"].items() if k not in WALL}
    assert figs["touchdown_vertical_speed_mps"] > 0.0  # the touchdown's figures are there


def test_the_bench_refuses_summary_only(tmp_path):
    out = tmp_path / "b"
    res = run_edl(["run", "--scenario", "drop", "--record", "summary", "--out", str(out)])
    assert res.returncode == 2
    assert "--record summary: in process only" in res.stderr
    assert not out.exists()


def test_record_none_flies_the_same_run_and_writes_nothing(drop_inprocess):
    bags = REPO / "bags"
    before = set(bags.iterdir()) if bags.exists() else set()
    res = run_edl(["run", "--scenario", "drop", "--mode", "inprocess", "--record", "none"])
    assert res.returncode == 0, res.stderr
    assert "nothing recorded (--record none)" in res.stdout
    want = summary(drop_inprocess)["figures"]["sim_time_s"]
    assert f"finished: touchdown, {want:.2f} s sim" in res.stdout
    after = set(bags.iterdir()) if bags.exists() else set()
    assert not {p for p in after - before if p.name.startswith("drop_inprocess")}


def test_record_none_refuses_what_would_write(tmp_path):
    out = tmp_path / "n"
    res = run_edl(["run", "--scenario", "drop", "--record", "none"])
    assert res.returncode == 2 and "--record none: in process only" in res.stderr
    res = run_edl(
        ["run", "--scenario", "drop", "--mode", "inprocess", "--record", "none", "--out", str(out)]
    )
    assert res.returncode == 2 and "--record none writes nothing" in res.stderr
    assert not out.exists()
