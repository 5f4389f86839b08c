"""Process faults (fault_node.process_node, the harness): radar_node's process killed
mid-descent and started again, on the bench in real time. fsw_node, on its own clock,
flies on without it and reports the missing radar; the restarted radar measures again
and the separation still comes at a valid radar altitude. The fault is in the bag with
its times. A process fault in lock-step or in process is refused before anything runs."""

from __future__ import annotations

import json

import pytest
from _bench import run_edl, summary

from edl_bench.checkpoints import Writer
from edl_bench.cores import validate
from edl_bench.faults import fault_records
from edl_bench.inprocess import run_inprocess
from edl_ros import convert
from edl_ros.bag import read_messages
from edl_ros.topics import by_name

pytestmark = pytest.mark.realtime  # timing on a quiet machine (Makefile)

RATE = 3.0  # sim s per wall s: a restart's start-up (2-4 s of wall time) then costs 6-12 s
PLAN = "drop_radar_node_restart"
KILL_T, DOWN_S, DT = 40.0, 5.0, 0.05  # the plan's onset and duration [s], the cycle
KILL_LAG_S = 0.1  # [s] wall time from the onset's cycle to the radar's death (6 cycles at x3)


def _cycles(bag, name: str) -> list[int]:
    t = by_name(name)
    msgs = read_messages(bag, [t.full], decode=False)
    return [int(convert.decode(t.type, m.data).cycle) for m in msgs]


@pytest.fixture(scope="module")
def restarted(tmp_path_factory):
    out = tmp_path_factory.mktemp("proc") / "run"
    res = run_edl(["run", "--scenario", "drop", "--faults", PLAN, "--pacing", "realtime",
                   "--rate", str(RATE), "--out", str(out), "--no-report"])  # fmt: skip
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    return out


@pytest.mark.slow
def test_the_plan_s_expectations_hold_and_the_fault_is_recorded(restarted):
    f = summary(restarted)["faults"]
    assert f["passed"], json.dumps(f["expectations"], indent=1)
    recs = {r.name: r for r in fault_records(restarted)}
    assert recs["radar_kill:on"].t == pytest.approx(KILL_T, abs=DT / 2)
    assert recs["radar_kill:off"].t == pytest.approx(KILL_T + DOWN_S, abs=DT / 2)
    body = json.loads(recs["radar_kill:on"].reason)
    assert body["kind"] == "process_kill" and body["params"] == {"node": "radar_node"}


@pytest.mark.slow
def test_the_radar_is_gone_while_killed_and_measures_again(restarted):
    ks = _cycles(restarted, "radar/measurement")
    gaps = [(a, b) for a, b in zip(ks, ks[1:], strict=False) if b - a > 5]
    assert len(gaps) == 1, gaps
    first_missing, back = gaps[0][0] + 1, gaps[0][1]
    onset = round(KILL_T / DT)
    # not before the onset (the watcher acts on the onset's own cycle; one cycle of slack
    # for a radar a cycle behind its input); after it, within KILL_LAG_S of wall time: the
    # watcher's DDS hop and file line, the harness's 5 ms round (harness.WATCH_FAULT_S) and
    # the kill on a loaded 2-core machine. Measured: 800-801, also with both cores busy.
    assert onset - 1 <= first_missing <= onset + KILL_LAG_S * RATE / DT, first_missing
    assert back - first_missing >= DOWN_S / DT  # down for the plan's duration at least
    assert (restarted / "logs/radar_node.restart1.log").read_text().count("running") >= 1


@pytest.mark.slow
def test_the_flight_software_flies_on_through_the_outage(restarted):
    """On its own clock fsw_node keeps commanding while no radar output comes."""
    ks = set(_cycles(restarted, "fsw/command"))
    gap = range(int(KILL_T / DT) + 5, int((KILL_T + DOWN_S) / DT))
    assert sum(1 for k in gap if k in ks) >= 0.8 * len(gap)
    t = summary(restarted)["timing"]["fsw_node"]
    assert t["frames"] >= 0.9 * t["cycles"] and t["frames"] > 1400


@pytest.mark.parametrize("how", [["--mode", "inprocess"], ["--mode", "bench"]])
def test_a_process_fault_in_lockstep_or_in_process_is_refused(tmp_path, how):
    res = run_edl(
        ["run", "--scenario", "drop", "--faults", PLAN, "--out", str(tmp_path / "o"), *how]
    )
    assert res.returncode == 2
    assert "process faults fly on the bench in real time" in res.stderr
    assert not (tmp_path / "o").exists()


# fsw_node killed on the parachute and restarted warm (config/faults/nominal_fsw_node_restart:
# the nominal from a checkpoint after the radar's lock)
FSW_PLAN, FSW_KILL_T, FSW_DOWN_S = "nominal_fsw_node_restart", 915.0, 2.0


@pytest.fixture(scope="module")
def fsw_restarted(tmp_path_factory):
    """The nominal flown in process (no bag) to a checkpoint after the radar's lock, then
    the plan on the bench from it."""
    base = tmp_path_factory.mktemp("fswkill")
    spec = validate("nominal", 0)
    writer = Writer(base, ["radar_lock"], spec, 0)
    run_inprocess(spec, 0, None, checkpoints=writer)
    out = base / "run"
    res = run_edl(["run", "--from", str(writer.written["radar_lock"]), "--faults", FSW_PLAN,
                   "--pacing", "realtime", "--rate", str(RATE), "--out", str(out),
                   "--no-report"])  # fmt: skip
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    return out


@pytest.mark.slow
def test_a_killed_flight_computer_restarts_warm_and_lands(fsw_restarted):
    """The plan's expectations: fault_warm_restart after the kill, no exception, the
    separation near 940 m and a touchdown inside the paper's limits."""
    f = summary(fsw_restarted)["faults"]
    assert f["passed"], json.dumps(f["expectations"], indent=1)
    recs = {r.name: r for r in fault_records(fsw_restarted)}
    assert recs["fsw_kill:on"].t == pytest.approx(FSW_KILL_T, abs=DT / 2)
    log = (fsw_restarted / "logs/fsw_node.restart1.log").read_text()
    assert "warm restart from" in log and "running on its own clock" in log


@pytest.mark.slow
def test_no_command_comes_while_the_flight_computer_is_down(fsw_restarted):
    ks = _cycles(fsw_restarted, "fsw/command")
    # one outage at least as long as the kill (a loaded machine may skip a few frames
    # elsewhere: fsw_node skips the frames it was a whole period late for)
    gaps = [(a, b) for a, b in zip(ks, ks[1:], strict=False) if b - a >= FSW_DOWN_S / DT]
    assert len(gaps) == 1, gaps
    first_missing, back = gaps[0][0] + 1, gaps[0][1]
    onset = round(FSW_KILL_T / DT)  # the same budget as the radar's kill's
    assert onset - 1 <= first_missing <= onset + KILL_LAG_S * RATE / DT, first_missing
    assert back - first_missing >= FSW_DOWN_S / DT
    # the restarted core's first frame names the record it resumed from and the gap
    t = by_name("fsw/events")
    warm = [
        e
        for m in read_messages(fsw_restarted, [t.full], decode=False)
        if (e := convert.decode(t.type, m.data)).name == "fault_warm_restart"
    ]
    assert len(warm) == 1 and warm[0].cycle == back
    # the record is rewritten after each frame's command goes out: a kill between the two
    # leaves it one frame behind the last command (the restarted core flies from what it
    # stored, and says so)
    named = [f"cycles {k}-{back - 1} not flown" for k in (first_missing, first_missing - 1)]
    assert any(n in warm[0].reason for n in named), warm[0].reason
