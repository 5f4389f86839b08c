"""A starved recorder loses nothing in lock-step: the recorder process is stopped (SIGSTOP,
its DDS threads too) for seconds in the middle of a bench run. A lock-step runs as fast as
its nodes answer, so meanwhile the sim publishes more than the streams' writer history of
1000 cycles unless it waits on the recorder's progress (sim_node.node, `recorder_lag`),
and reliable keep_last writers drop what a reader has not taken (without the wait, a
6 s stop lost 2301 of the scripted run's 19892 truth messages, and this test's 4 s stop
391 of the drop's 1150). Every cycle must be in the bag, and the run's bytes are those of
a run whose recorder was never stopped."""

from __future__ import annotations

import sys
from pathlib import Path

from edl_bench.compare import first_difference
from edl_bench.launcher import run_bench
from edl_bench.scenario import load_scenario
from edl_ros.bag import read_messages

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from _recorder_stop import stop_once_recording  # noqa: E402


def _cycles(bag: Path, topic: str) -> list[int]:
    return [int(m.msg.cycle) for m in read_messages(bag, [topic])]


def test_a_recorder_stopped_mid_run_loses_no_cycle(drop_inprocess, tmp_path):
    out = tmp_path / "bench"
    stopped = stop_once_recording(out, 4.0, min_bytes=200_000)
    res = run_bench(load_scenario("drop"), 0, out)
    assert stopped, "the recorder was never seen recording"
    n = int(res["cycles"])
    assert _cycles(out, "/edl/truth/state") == list(range(n + 1))
    assert _cycles(out, "/edl/fsw/command") == list(range(n + 1))
    topics = [f"/edl/{t}" for t in ("truth/state", "fsw/command", "imu/increment", "fsw/nav")]
    topics += ["/edl/radar/measurement", "/clock", "/tf"]
    assert first_difference(out, drop_inprocess, topics) is None
