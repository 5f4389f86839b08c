"""A starved recorder loses nothing in lock-step: the recorder process is stopped (SIGSTOP,
its DDS threads too) for seconds in the middle of a bench run. A lock-step runs as fast as
its nodes answer, so meanwhile the sim publishes more than the streams' writer history of
1000 cycles unless it waits on the recorder's progress (sim_node.node, `recorder_lag`),
and reliable keep_last writers drop what a reader has not taken (without the wait, a
6 s stop lost 2301 of the scripted run's 19892 truth messages, and this test's 4 s stop
391 of the drop's 1150). Every cycle must be in the bag, and the run's bytes are those of
a run whose recorder was never stopped.

The recorder stopped again and again, for longer than a second each time, is the harder
case. While the sim waited on its truth/state progress alone, a recorder on rclpy's
EventsExecutor lost whole runs of messages of the streams it was not waited on for (a
hundred imu increments, or radar measurements to the end of the run), though every node
of the loop had them: the second test failed in 2 of 3 runs. Now the sim waits on the
recorder's slowest every-cycle stream (edl_ros.recorder); even so, the second test failed
in 2 of 12 runs with EDL_RECORDER_EXECUTOR=events and once on the wait-set executor, each
time lacking the last cycles of one stream (42 radar measurements; those from cycle 1172
on): held back at the end, the run over before its writer repaired it. Since the sim also
waits at the end for the recorder's last messages (sim_node.node), both passed every run."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import pytest

from edl_bench.compare import first_difference
from edl_bench.launcher import BenchError, bench_nodes, check_recording, run_bench
from edl_bench.scenario import load_scenario
from edl_ros.bag import read_messages

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from _recorder_stop import stop_once_recording, stop_repeatedly  # noqa: E402

TOPICS = [
    f"/edl/{t}"
    for t in ("truth/state", "fsw/command", "imu/increment", "fsw/nav", "radar/measurement")
] + ["/edl/sensors/discrete", "/clock", "/tf"]


def _missing(bag: Path, n: int) -> dict[str, tuple]:
    """Per per-cycle stream whose cycles 0..n are not all in the bag: how many are missing,
    the first three and the last (empty when every stream is whole)."""
    seen: dict[str, set[int]] = {t: set() for t in TOPICS if t not in ("/clock", "/tf")}
    for m in read_messages(bag, list(seen)):
        seen[m.topic].add(int(m.msg.cycle))
    gone = {t: sorted(set(range(n + 1)) - s) for t, s in seen.items()}
    return {t: (len(c), c[:3], c[-1:]) for t, c in gone.items() if c}


def test_a_recorder_stopped_mid_run_loses_no_cycle(drop_inprocess, tmp_path):
    out = tmp_path / "bench"
    stopped = stop_once_recording(out, 4.0, min_bytes=200_000)
    t0 = time.monotonic()
    res = run_bench(load_scenario("drop"), 0, out)
    elapsed = time.monotonic() - t0
    assert stopped, "the recorder was never seen recording"
    # the sim held the run for it (a 4 s stop is some 1500 cycles: more than the lag)
    assert res["recorder_holds"] >= 1 and res["recorder_wait_s"] > 1.0, res
    # each process's CPU time, read from /proc: some for each, none beyond two full cores
    # through the whole run (a unit slip, ticks for seconds, would be 100 times off)
    cpu = res["cpu_s"]
    assert set(cpu) == {"recorder", "sim_node", "radar_node", "fsw_node"}, cpu
    assert all(0.1 < c < 2 * elapsed for c in cpu.values()), (cpu, elapsed)
    assert _missing(out, int(res["cycles"])) == {}
    assert first_difference(out, drop_inprocess, TOPICS) is None


def test_a_recorder_starved_again_and_again_loses_nothing(drop_inprocess, tmp_path):
    """Twelve stops of 1.5 s, 0.1 s apart, from the first cycles on: every stream whole (the
    count, first and last cycles missing per topic, if any, in the message), the bytes
    those of the in-process run."""
    out = tmp_path / "bench"
    stopped = stop_repeatedly(out, 1.5, 0.1, 12)
    res = run_bench(load_scenario("drop"), 0, out)
    assert len(stopped) >= 6, f"the recorder was stopped {len(stopped)} times, not 6 or more"
    assert _missing(out, int(res["cycles"])) == {}
    assert first_difference(out, drop_inprocess, TOPICS) is None


def _copy(src: Path, dst: Path, skip=lambda m: False) -> Path:
    """The bag at `src` written again to `dst`, without the messages `skip` picks."""
    from edl_ros.bag import BagWriter, topics

    w = BagWriter(dst)
    for name, info in topics(src).items():
        w.add_topic(name, info.msg_type)
    for m in read_messages(src, None, decode=False):
        if not skip(m):
            w.write(m.topic, m.data, m.log_time_ns)
    w.close()
    return dst


def test_a_short_recording_is_an_error_naming_the_stream(drop_inprocess, tmp_path):
    """After a lock-step run the launcher counts every per-cycle stream of the bag against
    truth/state (edl_bench.launcher.check_recording): the in-process drop passes, and the
    same bag without two imu increments (what CI once recorded) fails, naming the stream
    and both counts; the bag is left as it is."""
    nodes = bench_nodes(load_scenario("drop"))
    check_recording(_copy(drop_inprocess, tmp_path / "whole"), nodes)
    imu = [m.log_time_ns for m in read_messages(drop_inprocess, ["/edl/imu/increment"])]
    lost = set(imu[174:176])  # cycles 174 and 175, as CI lost them
    short = _copy(
        drop_inprocess,
        tmp_path / "short",
        lambda m: m.topic == "/edl/imu/increment" and m.log_time_ns in lost,
    )
    with pytest.raises(BenchError, match=r"truth/state has 1540 messages, but /edl/imu/incr"):
        check_recording(short, nodes)
    with pytest.raises(BenchError, match=r"/edl/imu/increment 1538 \("):
        check_recording(short, nodes)
    assert sum(1 for _ in read_messages(short, ["/edl/imu/increment"])) == 1538


def test_a_recording_short_on_every_stream_is_an_error_by_the_sims_count(drop_inprocess, tmp_path):
    """A bag whose every stream ends early passes the per-stream count, so the launcher
    also holds truth/state to the count the sim published (its result's `published`): the
    drop without its last three cycles passes without it and fails with it, naming both."""
    nodes = bench_nodes(load_scenario("drop"))
    times = sorted({m.log_time_ns for m in read_messages(drop_inprocess, TOPICS[:1])})
    cut = times[-3]
    short = _copy(drop_inprocess, tmp_path / "short", lambda m: m.log_time_ns >= cut)
    check_recording(short, nodes)
    check_recording(short, nodes, published=1537)
    with pytest.raises(BenchError, match=r"sim_node published 1540 /edl/truth/state messages"):
        check_recording(short, nodes, published=1540)
    with pytest.raises(BenchError, match=r"the bag has 1537 \("):
        check_recording(short, nodes, published=1540)
