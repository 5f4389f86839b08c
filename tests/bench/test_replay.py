"""Replay: a recorded bag's sensor streams drive a fresh fsw_node over DDS (and the core in
process); replaying a closed-loop run reproduces its events at the same cycles and its
commands, value for value. Bags are read back with the independent MCAP reader."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import pytest

from edl_bench.replay import (
    add_parser,
    cmd_replay,
    load_inputs,
    run_replay,
    write_inputs_bag,
)
from edl_bench.scenario import load_scenario
from edl_ros.bag import read_messages

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from _recorder_stop import stop_once_recording  # noqa: E402


def _events(bag) -> list[tuple]:
    return [
        (m.msg.name, m.msg.source, int(m.msg.cycle), m.msg.t, m.msg.reason)
        for m in read_messages(bag, ["/edl/fsw/events"])
    ]


def _phases(bag) -> list[tuple]:
    return [(m.msg.phase, int(m.msg.cycle)) for m in read_messages(bag, ["/edl/fsw/phase"])]


def _commands(bag) -> dict[int, tuple]:
    """Decoded field values (CDR bytes may differ in padding between serialisers)."""
    return {
        int(m.msg.cycle): (
            m.msg.t,
            tuple(m.msg.pyro),
            bool(m.msg.radar_power),
            tuple(m.msg.rcs_on_time),
            tuple(m.msg.engine_duty),
        )
        for m in read_messages(bag, ["/edl/fsw/command"])
    }


def test_bench_replay_of_the_closed_loop_nominal_reproduces_it(nominal_inprocess, tmp_path):
    out = tmp_path / "replay"
    res = run_replay(nominal_inprocess, "fsw", out)
    assert res["complete"] and not res["stalled"]
    assert _events(out) == _events(nominal_inprocess)
    assert _phases(out) == _phases(nominal_inprocess)
    ref = _commands(nominal_inprocess)
    got = _commands(out)
    assert len(got) == len(ref) == res["cycles_in_bag"]
    assert got == ref
    assert json.loads((out / "replay.json").read_text())["node"] == "fsw"


def test_strict_lock_step_replay_of_the_drop(drop_inprocess, tmp_path):
    out = tmp_path / "replay"
    res = run_replay(drop_inprocess, "fsw", out, window=1)
    assert res["complete"]
    assert _events(out) == _events(drop_inprocess)
    assert _commands(out) == _commands(drop_inprocess)
    # the regression check: commands, events, phases and navigation byte for byte
    from edl_bench.replay_check import divergence

    assert divergence(drop_inprocess, out) is None


def test_missing_imu_messages_are_reported_and_every_cycle_is_commanded(
    nominal_inprocess, tmp_path
):
    """The first 1500 cycles (cruise) with the IMU messages of cycles 1000-1002 removed:
    the node runs those cycles without IMU (the core reports it and dead-reckons) and
    keeps going."""
    inputs = load_inputs(nominal_inprocess)[:1500]
    for ci in inputs[1000:1003]:
        ci.data["imu"] = None
    bag = write_inputs_bag(inputs, tmp_path / "crafted")
    out = tmp_path / "replay"
    res = run_replay(bag, "fsw", out, scenario="nominal", seed=0)
    assert res["commands"] == 1500 and res["last_command_cycle"] == 1499
    assert sorted(_commands(out)) == list(range(1500))
    faults = [(n, k) for n, _, k, _, _ in _events(out) if n.startswith("fault_")]
    assert faults == [("fault_imu_missing", 1000)]


def test_replay_subcommand_registration(tmp_path):
    ap = argparse.ArgumentParser(prog="edl")
    sub = ap.add_subparsers(dest="cmd", required=True)
    add_parser(sub)
    args = ap.parse_args(["replay", "bags/run1", "--node", "fsw", "--out", str(tmp_path)])
    assert args.func is cmd_replay and args.node == "fsw" and args.window == 50
    assert args.scenario is None and args.seed is None
    with pytest.raises(SystemExit):
        ap.parse_args(["replay", "bags/run1", "--node", "radar", "--out", str(tmp_path)])


def test_bench_replay_of_a_drop_with_an_invalid_radar_does_not_separate(drop_inprocess, tmp_path):
    """Through DDS into a real fsw_node: the drop bag's radar altitude readings at or
    below 1500 m flagged invalid: the separation-only FSW never separates."""
    from edl_ros import convert

    typ, epoch = "edl_msgs/msg/RadarMeasurement", load_scenario("drop").clock_epoch
    inputs = load_inputs(drop_inprocess)
    n_crafted = 0
    for ci in inputs:
        m = convert.decode(typ, ci.data["radar"])
        if m.altitude_valid and m.altitude <= 1500.0:
            m.altitude_valid = False
            ci.data["radar"] = convert.encode(typ, m, epoch)
            n_crafted += 1
    assert n_crafted > 100
    bag = write_inputs_bag(inputs, tmp_path / "crafted")
    res = run_replay(bag, "fsw", tmp_path / "out", scenario="drop", seed=0)
    assert res["complete"] and res["commands"] == len(inputs)
    from edl_ros.bag import read_messages

    names = [m.msg.name for m in read_messages(tmp_path / "out", ["/edl/fsw/events"])]
    pyros = [p for m in read_messages(tmp_path / "out", ["/edl/fsw/command"]) for p in m.msg.pyro]
    assert "lander_separation" not in names and pyros == []


def test_a_recorder_stopped_for_seconds_loses_no_command(nominal_inprocess, tmp_path):
    """The player runs as fast as the node answers. The recorder process is stopped
    (SIGSTOP: its DDS threads too, as a starved process on a loaded machine) for 3 s once
    messages flow: far more than the writers' history of 1000 cycles goes out meanwhile
    unless the player waits on the recorder's progress, and a reliable keep_last writer
    drops what its reader has not taken (without that wait this lost ~5600 of the
    nominal's commands). Every command must be in the bag."""
    inputs = load_inputs(nominal_inprocess)[:6000]
    bag = write_inputs_bag(inputs, tmp_path / "crafted")
    out = tmp_path / "replay"
    stopped = stop_once_recording(out, 3.0)
    res = run_replay(bag, "fsw", out, scenario="nominal", seed=0)
    assert stopped, "the recorder was never seen recording"
    assert res["complete"] and res["commands"] == 6000
    assert sorted(_commands(out)) == list(range(6000))
