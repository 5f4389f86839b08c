"""`edl mc` end to end, small: a handful of dispersed cases of `deploy_short` (22 s from
just before deploy: mortar fire, line stretch, heatshield jettison) on a Dask LocalCluster
of two single-threaded worker processes, shared by the tests of this file.

What it holds the machinery to: the same seed gives the same table (whatever worker flew
which case); a case flown again alone (with its full bag) gives its row exactly, and its
bag says which case it is; a run killed midway (SIGKILL, nothing flushed) and resumed gives
the same table as an uninterrupted one; a case made to fail (a draw the vehicle file
refuses) is recorded with its error and traceback and the others finish; the results table
and the report hold what they should."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
import yaml

from edl_bench import mc
from edl_bench.dispersions import DEFAULT_DISPERSIONS, load_dispersions
from edl_bench.metrics import PAPER_TABLE3

SCENARIO = "deploy_short"
SEED = 3
CASES = 6
EDL = Path(sys.executable).parent / "edl"


@pytest.fixture(scope="module")
def cluster():
    with mc.dask_client(2, None) as client:
        yield client.scheduler.address


def campaign(out: Path, address: str, **kw) -> dict:
    args = dict(
        scenario=SCENARIO,
        seed=SEED,
        cases=CASES,
        scheduler=address,
        progress=False,
        report=False,
        log=lambda *a: None,
    )
    args.update(kw)
    return mc.run_campaign(out, **args)


def table(out: Path) -> dict:
    """results.parquet as {column: list}, without the columns that say where and how fast a
    case ran (mc.RUN_ONLY)."""
    t = pq.read_table(out / "results.parquet").to_pydict()
    return {k: v for k, v in t.items() if k not in mc.RUN_ONLY}


@pytest.fixture(scope="module")
def first(cluster, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("mc") / "a"
    res = campaign(out, cluster)
    assert res["failed"] == 0 and res["missing"] == 0, res
    return out


def test_the_campaign_flies_a_frozen_copy_of_its_inputs(first):
    """Every file a case reads is in DIR/inputs/config, copied at the start: an edit of
    config/ while the campaign runs (or between resumes) changes none of its cases."""
    from edl_bench.mc_store import changed_files

    man = json.loads((first / "mc.json").read_text())
    frozen = (first / "inputs" / "config").resolve()
    named = [man["scenario"], man["dispersions"], man["constraints"], *man["files"].values()]
    assert all(Path(p).resolve().is_relative_to(frozen) for p in named), named
    assert changed_files(man) == []
    # the dispersions' own references (the wind profiles) resolve inside the copy too
    assert (frozen / "winds" / "tke.yaml").is_file()


def test_the_table_has_a_row_per_case_with_inputs_figures_and_constraints(first):
    t = pq.read_table(first / "results.parquet").to_pydict()
    assert t["case"] == list(range(CASES))
    # the short run ends before touchdown: every case incomplete, none failed
    assert set(t["status"]) == {"incomplete"} and not any(t["error"])
    disp = load_dispersions()
    for r in disp.rows:
        assert f"in_{r.name}" in t and f"applied_{r.name}" in t
    assert all(t["applied_mortar_parachute_pitch_deg"])  # at line stretch, about the confluence
    assert not any(t["applied_entry_speed_mps"])  # the short start has no entry interface
    assert all(t["applied_mortar_velocity_mps"])
    # the Table 3 quantities up to heatshield separation are there, lander separation not
    for key in PAPER_TABLE3:
        vals = np.array(t[key], dtype=float)
        reached = "lander_separation" not in key
        assert np.all(np.isfinite(vals)) == reached, key
    for name in ("deploy_total_aoa", "deploy_dynamic_pressure"):
        assert set(t[f"status_{name}"]) <= {"ok", "violated"}
        assert all(np.isfinite(t[f"margin_{name}"]))
    assert set(t["status_touchdown_vertical_speed"]) == {"n/a"}
    # the applied edits are in the row: the mortar velocity edit is the drawn one
    e = json.loads(t["edits_json"][0])
    assert e["vehicle"]["mortar.velocity"]["value"] == t["in_mortar_velocity_mps"][0]
    # the draws depend only on (seed, case)
    d = disp.sample(SEED, 4)
    assert t["in_parachute_aero_band"][4] == d["parachute_aero_band"]


def test_the_same_seed_gives_the_same_table(first, cluster, tmp_path):
    campaign(tmp_path / "b", cluster)
    assert table(tmp_path / "b") == table(first)


def test_a_case_flown_again_alone_equals_its_row(first):
    cmp = mc.rerun_case(first, 2, "inprocess")
    assert cmp["same"], cmp["differences"]
    assert cmp["events"] >= 3  # mortar fire, line stretch, heatshield jettison
    bag = Path(cmp["bag"])
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    custom = info["custom_data"]
    row = json.loads(mc.case_file(first, 2).read_text())
    assert custom["edl_mc.case"] == "2" and custom["edl_mc.campaign_seed"] == str(SEED)
    assert custom["edl_mc.run_seed"] == str(row["run_seed"])
    applied = json.loads(custom["edl_mc.applied"])
    assert applied["edits"] == json.loads(row["edits_json"])
    assert applied["draws"]["mortar_velocity_mps"] == row["in_mortar_velocity_mps"]


def test_a_run_killed_midway_and_resumed_gives_the_same_table(first, cluster, tmp_path):
    out = tmp_path / "c"
    cmd = [
        str(EDL),
        "mc",
        "--cases",
        str(CASES),
        "--seed",
        str(SEED),
        "--scenario",
        SCENARIO,
        "--out",
        str(out),
        "--scheduler",
        cluster,
        "--no-progress",
    ]
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 300.0
    try:
        while len(list((out / "cases").glob("case_*.json"))) < 2:
            assert p.poll() is None, "edl mc ended before it was killed"
            assert time.monotonic() < deadline, "no case finished in time"
            time.sleep(0.05)
        os.kill(p.pid, signal.SIGKILL)
    finally:
        p.wait(timeout=60)
    done = len(list((out / "cases").glob("case_*.json")))
    assert 2 <= done < CASES, done
    assert not (out / "results.parquet").exists()  # killed: nothing after the rows
    res = campaign(out, cluster, resume=True, seed=None, cases=None, scenario=None)
    assert res["missing"] == 0
    assert table(out) == table(first)
    # a finished campaign is not started again over itself
    with pytest.raises(mc.CampaignError, match="--resume"):
        campaign(out, cluster)


def test_a_case_that_raises_is_recorded_and_the_others_finish(cluster, tmp_path):
    """A dispersion file whose mortar velocity can be drawn below zero: the vehicle file's
    loader refuses such a case (naming the file and the key); the campaign goes on."""
    doc = yaml.safe_load(DEFAULT_DISPERSIONS.read_text())
    row = next(r for r in doc["rows"] if r["name"] == "mortar_velocity_mps")
    row["mean"]["value"], row["three_sigma"]["value"] = 10.0, 30.0  # P(< 0) about 16 %
    doc["rows"] = [row]
    path = tmp_path / "bad_mortar.yaml"
    path.write_text(yaml.safe_dump(doc))
    disp = load_dispersions(path)
    n = 4
    seed = next(
        s
        for s in range(1000)
        if 1 <= sum(disp.sample(s, i)["mortar_velocity_mps"] <= 0 for i in range(n)) < n
    )
    bad = {i for i in range(n) if disp.sample(seed, i)["mortar_velocity_mps"] <= 0}
    out = tmp_path / "d"
    res = campaign(out, cluster, seed=seed, cases=n, dispersions=path, report=True)
    assert res["failed"] == len(bad) and res["missing"] == 0
    t = pq.read_table(out / "results.parquet").to_pydict()
    for i in range(n):
        if i in bad:
            assert t["status"][i] == "failed"
            assert "mortar.velocity" in t["error"][i] and "phoenix.yaml" in t["error"][i]
            assert "Traceback" in t["traceback"][i]
            assert t["in_mortar_velocity_mps"][i] <= 0  # the draw is recorded all the same
        else:
            assert t["status"][i] == "incomplete" and t["error"][i] is None
            assert np.isfinite(t["total_aoa_at_heatshield_deg"][i])
    page = (out / "report" / "report.md").read_text()
    for i in bad:
        assert f"`edl mc case {out} {i}`" in page


def test_the_report(first):
    from edl_bench.mc_report import write_report

    page = write_report(first).read_text()
    assert "## Table 3" in page and "Total AoA at Heatshield sep (deg)" in page
    assert "1st / 99th percentiles" in page
    assert "dispersions not applied" in page and "`entry_speed_mps`" in page
    assert "## Constraint violations" in page and "Spearman" in page
    # every Table 3 figure more than 30 % from the paper's is listed with a reason
    assert "### Figures more than 30 % from the paper's, and why" in page
    assert "not explained yet" not in page
    for png in ("mc_histograms.png", "mc_convergence.png"):
        assert (first / "report" / png).stat().st_size > 10_000
