"""Checkpoints on the bench: every node process starts from its own part of a checkpoint
written in process; in lock-step the bench's tail equals the in-process run's to the last
bit, and in real time it flies the tail paced, within the real-time tolerances."""

from __future__ import annotations

import pytest
from _bench import run_edl, summary
from _tails import assert_tail_equal

from edl_bench.checkpoints import tail_difference

RATE = 4.0
TOUCHDOWN_S = 0.5  # as tests/bench/test_realtime.py: a late command acts a cycle late


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    out = tmp_path_factory.mktemp("ckpt_bench") / "run"
    res = run_edl(["run", "--scenario", "drop", "--mode", "inprocess", "--out", str(out),
                   "--no-report", "--checkpoint-at", "lander_separation"])  # fmt: skip
    assert res.returncode == 0, res.stderr
    return out


def _bench_from(written, out, *more):
    ck = written / "checkpoints/lander_separation"
    res = run_edl(["run", "--from", str(ck), "--out", str(out), "--no-report", *more])
    assert res.returncode == 0, res.stdout + res.stderr
    return out


def test_the_bench_from_a_checkpoint_equals_the_in_process_tail(written, tmp_path):
    out = _bench_from(written, tmp_path / "bench")
    assert_tail_equal(written, out)
    assert tail_difference(written, out) is None
    log = (out / "logs/fsw_node.log").read_text()
    assert "from checkpoint" in log and "fsw at cycle 1290" in log


@pytest.mark.realtime
def test_the_bench_from_a_checkpoint_in_real_time(written, tmp_path):
    out = _bench_from(written, tmp_path / "rt", "--pacing", "realtime", "--rate", str(RATE))
    rt, ls = summary(out), summary(written)
    assert rt["figures"]["touchdown_time_s"] == pytest.approx(
        ls["figures"]["touchdown_time_s"], abs=TOUCHDOWN_S
    )
    sim = rt["timing"]["sim_node"]
    assert sim["rate"] == RATE and sim["period_n"] > 200  # 12.5 s of sim time: 250 cycles
    # the ratio counts the flown tail only, from the checkpoint's 64.5 s
    assert rt["figures"]["sim_to_wall_ratio"] < 2 * RATE
