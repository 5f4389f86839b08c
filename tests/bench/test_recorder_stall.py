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
waits at the end for the recorder's last messages (sim_node.node), both passed every run.
A third test makes that end case certain rather than likely: a /clock watcher on the
bench's domain stops the recorder in the sim's last 300 cycles, so the run always ends
with it stopped (without the end wait, the bag was 126 radar measurements, or 299
clocks, short)."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import pytest

from edl_bench.compare import first_difference
from edl_bench.launcher import (
    RECORDER_LAG,
    BenchError,
    bench_nodes,
    check_recording,
    run_bench,
)
from edl_bench.scenario import load_scenario
from edl_ros.bag import read_messages

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from _recorder_stop import renewals_not_of_a_stop, stop_at_clock, stop_repeatedly  # noqa: E402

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


# The drop's cycle at which the mid-run stop comes: past the nodes' start, and far enough
# from the end (1539) that a 4 s stop must hold the run.
_MID_CYCLE = 100


def test_a_recorder_stopped_mid_run_loses_no_cycle(drop_inprocess, tmp_path):
    """... and Fast DDS keeps the stopped recorder's shared-memory ports. With its default
    port health check (1 s) the other processes took the stopped recorder for dead and
    made its ports anew under their names in most such stops (7 of 9); the recorder and
    its writers then usually found each other again, but about one run in a dozen the
    recorder was left on a port no one wrote to (this test failed with the recorder
    making no progress for 30 s after the stop). The recorder's profile sets the check of
    its own ports to 10 s (edl_bench.dds.recorder_profile), which a stop of up to about
    6 s never trips.

    The stop comes when the sim's clock reaches the drop's cycle _MID_CYCLE (of 1539), read
    by a /clock watcher: a 4 s stop is then thousands of cycles of a lock-step, more than
    the lag at which the sim holds, wherever the recorder already was. Triggered instead
    by the bag's size, the stop came so late once (a clean clone, two busy cores: at
    200 kB; again at 20 kB with the faster lock-step of 2026-12-18) that the sim never
    needed to hold the run for it (`recorder_holds` 0; the bag was whole).

    In one run in eight on the evening of 2026-12-18 the sim never held for the stop (its
    other figures held: the stop came at the cycle, the ports were kept, the bag was
    whole so far as the test got). The likely cause: the stop landed while the recorder
    held the lock of a shared-memory port the others write into, so they waited on it and
    the lock-step stood still through the stop. So the run is flown up to three times
    until the sim holds; every run's bag must be whole and equal to the in-process run's,
    its ports kept."""
    clocks = [m.log_time_ns for m in read_messages(drop_inprocess, ["/clock"], decode=False)]
    tried = []
    for attempt in range(3):
        out = tmp_path / f"bench{attempt}"
        ports: dict = {}
        got = stop_at_clock(out, clocks[_MID_CYCLE], 4.0, ports=ports)
        t0 = time.monotonic()
        res = run_bench(load_scenario("drop"), 0, out)
        elapsed = time.monotonic() - t0
        got["thread"].join(timeout=150)
        assert got.get("stopped_pid"), f"the recorder was never stopped: {got}"
        assert got["stopped_at_ns"] < clocks[-1] - RECORDER_LAG * (clocks[1] - clocks[0]), got
        assert ports["before"], "the recorder held no shared-memory port while stopped"
        assert ports["after"] == ports["before"], (
            "the stopped recorder's shared-memory ports were made anew (name: inode) "
            f"{ports['before']} -> {ports['after']}"
        )
        # nor any other process's (edl_bench.harness), but one the stop itself may cause
        # (_recorder_stop.renewals_not_of_a_stop); every one is listed in the message
        renewed = res["dds_port_renewed"]
        assert renewals_not_of_a_stop(renewed, got["windows"]) == [], res["dds_port_renewals"]
        # each process's CPU time, read from /proc: some for each, none beyond two full
        # cores through the whole run (a unit slip, ticks for seconds, would be 100 times off)
        cpu = res["cpu_s"]
        assert set(cpu) == {"recorder", "sim_node", "radar_node", "fsw_node"}, cpu
        assert all(0.1 < c < 2 * elapsed for c in cpu.values()), (cpu, elapsed)
        assert _missing(out, int(res["cycles"])) == {}
        assert first_difference(out, drop_inprocess, TOPICS) is None
        tried.append((res["recorder_holds"], round(res["recorder_wait_s"], 3)))
        if res["recorder_holds"] >= 1 and res["recorder_wait_s"] > 1.0:
            break  # the sim held the run for it; else the lock-step stood still: again
    # the sim held the run for it (a 4 s stop is some 1500 cycles: more than the lag);
    # (holds, seconds held) of each run flown
    assert res["recorder_holds"] >= 1 and res["recorder_wait_s"] > 1.0, tried


def test_a_recorder_starved_again_and_again_loses_nothing(drop_inprocess, tmp_path):
    """Twelve stops of 1.5 s, 0.1 s apart, from the first cycles on: every stream whole (the
    count, first and last cycles missing per topic, if any, in the message), the bytes
    those of the in-process run."""
    out = tmp_path / "bench"
    windows: list = []
    stopped = stop_repeatedly(out, 1.5, 0.1, 12, windows=windows)
    res = run_bench(load_scenario("drop"), 0, out)
    assert len(stopped) >= 6, f"the recorder was stopped {len(stopped)} times, not 6 or more"
    # a 1.5 s stop tripped Fast DDS's 1 s check on the recorder's ports; another process's
    # port made anew by a stop (_recorder_stop.renewals_not_of_a_stop) is not the test's
    renewed = res["dds_port_renewed"]
    assert renewals_not_of_a_stop(renewed, windows) == [], res["dds_port_renewals"]
    assert _missing(out, int(res["cycles"])) == {}
    assert first_difference(out, drop_inprocess, TOPICS) is None


# Cycles before the end at which the recorder is stopped: fewer than the launcher's
# recorder_lag (400: the sim would hold within the run instead) by more than the recorder
# may already lag when it is stopped, with room for the watcher's latency on a loaded
# machine (150 cycles are 0.2-0.5 s of a lock-step here; the watcher, reading the newest
# clock, lags by milliseconds). Two clean clones' runs failed with the faster lock-step
# of 2026-12-18: at 300 cycles the sim held once within the run (the recorder, starved on
# two busy cores, more than 100 cycles behind at the stop; the bag was whole); at 200,
# with the watcher reading a queue of 100 clocks, the stop came after the run's end.
_END_CYCLES = 150


def test_a_recorder_stopped_in_the_last_cycles_holds_the_end_of_the_run(drop_inprocess, tmp_path):
    """The recorder stopped for 3 s from the sim's last 300 cycles on (fewer than the lag
    that holds the run): the sim reaches its last cycle meanwhile and must wait there,
    before FINISHED, for the recorder's last messages (sim_node.node); without that wait
    the nodes exit while it is stopped and the messages it had not taken are lost (seen:
    the bag 126 radar measurements short). Every stream whole, the bytes those of the
    in-process run.

    Which case a run exercises depends on the recorder's lag when it is stopped, and on
    when the stop lands: a recorder starved on two busy cores was once already more than
    250 cycles behind (a clean clone of 2026-12-18: the sim held once within the run, the
    bag whole), and with the faster truth kernels of that evening the drop's last 150
    cycles took about as long as the watcher's way from the clock it read to the stop (in
    one of eight runs of the file the end waited 0.006 s: the stop most likely landed after
    the sim had finished). So the run is flown up to three times until one exercises the end
    case; every run's bag must be whole and equal to the in-process run's, whichever case
    it exercised."""
    assert _END_CYCLES < RECORDER_LAG
    clocks = [m.log_time_ns for m in read_messages(drop_inprocess, ["/clock"], decode=False)]
    at_ns = clocks[-_END_CYCLES]
    tried = []
    for attempt in range(3):
        out = tmp_path / f"bench{attempt}"
        got = stop_at_clock(out, at_ns, 3.0)
        res = run_bench(load_scenario("drop"), 0, out)
        got["thread"].join(timeout=150)
        assert got.get("stopped_pid"), f"the recorder was never stopped near the end: {got}"
        assert got["first_ns"] < at_ns, got  # the watcher saw the run before the stop's stamp
        assert got["stopped_at_ns"] <= clocks[-1], (got, clocks[-1])
        assert _missing(out, int(res["cycles"])) == {}
        assert first_difference(out, drop_inprocess, TOPICS) is None
        tried.append((res["recorder_holds"], round(res["recorder_end_wait_s"], 3)))
        if res["recorder_holds"] == 0 and res["recorder_end_wait_s"] > 1.0:
            break  # the end case; a hold within the run (the recorder lagged) or a stop
            # that landed after the end (the watcher's latency): fly again
    # (holds within the run, the end's wait [s]) of each run flown
    assert res["recorder_holds"] == 0, tried  # no hold within the run: the stop came late
    assert res["recorder_end_wait_s"] > 1.0, tried  # the end held for the stopped recorder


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
