"""Checkpoints in process (edl_bench.checkpoints, edl_core.checkpoint): writing one does
not change the run, a run from one equals the tail of the run that wrote it to the last
bit (every topic, log times and bytes, read back with the independent mcap reader), a
checkpoint whose state is not the run's gives a different tail, and a damaged or foreign
checkpoint is refused in one line before anything is recorded."""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import pytest
from _bench import run_edl, summary
from _tails import assert_tail_equal, messages

from edl_bench.checkpoints import tail_difference


@pytest.fixture(scope="module")
def written(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("ckpt") / "run"
    res = run_edl(
        ["run", "--scenario", "drop", "--mode", "inprocess", "--out", str(out), "--no-report"]
        + ["--checkpoint-at", "lander_separation,cycle:100"]
    )
    assert res.returncode == 0, res.stderr
    return out


def _from(ckpt: Path, out: Path, *more: str):
    return run_edl(["run", "--mode", "inprocess", "--from", str(ckpt), "--out", str(out),
                    "--no-report", *more])  # fmt: skip


def test_writing_checkpoints_leaves_the_run_unchanged(written, drop_inprocess):
    assert messages(written) == messages(drop_inprocess)


def test_a_checkpoint_names_its_run_cycle_and_parts(written):
    man = json.loads((written / "checkpoints/lander_separation/checkpoint.json").read_text())
    sep = summary(written)["figures"]["separation_time_s"]
    assert man["scenario"] == "drop" and man["seed"] == 0 and man["when"] == "lander_separation"
    # taken at the start of the cycle after the one in which the separation fired
    assert man["t"] == pytest.approx(sep + 0.05, abs=1e-6)
    assert set(man["parts"]) == {"sim", "radar", "fsw", "spec"}
    assert (
        json.loads((written / "checkpoints/cycle_100/checkpoint.json").read_text())["cycle"] == 100
    )


@pytest.mark.parametrize("when", ["cycle_100", "lander_separation"])
def test_a_run_from_a_checkpoint_is_the_tail_to_the_last_bit(written, tmp_path, when):
    res = _from(written / "checkpoints" / when, tmp_path / "tail")
    assert res.returncode == 0, res.stderr
    assert_tail_equal(written, tmp_path / "tail")
    assert tail_difference(written, tmp_path / "tail") is None
    fa, fb = summary(written)["figures"], summary(tmp_path / "tail")["figures"]
    for k in ("touchdown_time_s", "touchdown_vertical_speed_mps", "touchdown_horizontal_speed_mps"):
        assert fb[k] == fa[k], k


def test_a_checkpoint_with_another_flight_software_state_gives_another_tail(written, tmp_path):
    """The comparison can fail: the separation checkpoint with the flight software of
    cycle 100 (a navigation state 59 s old) flies a different descent."""
    ck = tmp_path / "mixed"
    shutil.copytree(written / "checkpoints/lander_separation", ck)
    shutil.copy2(written / "checkpoints/cycle_100/fsw.pkl", ck / "fsw.pkl")
    man = json.loads((ck / "checkpoint.json").read_text())
    man["parts"]["fsw"] = hashlib.sha256((ck / "fsw.pkl").read_bytes()).hexdigest()
    (ck / "checkpoint.json").write_text(json.dumps(man))
    res = _from(ck, tmp_path / "tail")
    assert res.returncode == 0, res.stderr
    diff = tail_difference(written, tmp_path / "tail")
    assert diff is not None and "/edl/" in diff


def test_a_damaged_checkpoint_is_refused_before_anything_runs(written, tmp_path):
    ck = tmp_path / "damaged"
    shutil.copytree(written / "checkpoints/cycle_100", ck)
    blob = bytearray((ck / "sim.pkl").read_bytes())
    blob[len(blob) // 2] ^= 0xFF
    (ck / "sim.pkl").write_bytes(bytes(blob))
    res = _from(ck, tmp_path / "out")
    assert res.returncode == 2
    assert "sim.pkl: its SHA-256 is not the manifest's (damaged)" in res.stderr
    assert "nothing was run or recorded" in res.stderr
    assert not (tmp_path / "out").exists()
    res = _from(tmp_path, tmp_path / "out2")
    assert res.returncode == 2 and "not a checkpoint" in res.stderr


def test_from_refuses_another_scenario_or_seed_and_bench_writing(written, tmp_path):
    ck = written / "checkpoints/cycle_100"
    res = _from(ck, tmp_path / "a", "--scenario", "nominal")
    assert res.returncode == 2 and "a checkpoint of drop, not of nominal" in res.stderr
    res = _from(ck, tmp_path / "b", "--seed", "3")
    assert res.returncode == 2 and "seed 0, not 3" in res.stderr
    res = run_edl(["run", "--scenario", "drop", "--out", str(tmp_path / "c"),
                   "--checkpoint-at", "entry"])  # fmt: skip
    assert res.returncode == 2 and "written in process" in res.stderr
    res = run_edl(["run", "--scenario", "drop", "--mode", "inprocess", "--out",
                   str(tmp_path / "d"), "--checkpoint-at", "chute_open"])  # fmt: skip
    assert res.returncode == 2 and "an event name" in res.stderr


@pytest.mark.slow
def test_the_nominal_from_mortar_fire_is_its_tail_to_the_last_bit(nominal_inprocess, tmp_path):
    """The interesting minutes of the whole EDL: parachute, heatshield, radar, separation,
    powered descent, touchdown, from the checkpoint the nominal wrote at mortar fire."""
    ck = nominal_inprocess / "checkpoints/mortar_fire"
    assert json.loads((ck / "checkpoint.json").read_text())["when"] == "mortar_fire"
    res = _from(ck, tmp_path / "tail")
    assert res.returncode == 0, res.stderr
    assert_tail_equal(nominal_inprocess, tmp_path / "tail")
