"""Replay of a run with a fault plan: the bag holds what the flight software read behind
the injector (the faulted inputs on fault/*, each cycle's frame tick), and a fresh fsw_node
fed them over DDS (behind the player as it ran behind fault_node) does what the recording
holds, `edl replay --expect-identical` exits 0; the same frames stepped through a core in
process give the recorded commands too. Plans with drops (a random stream) and corrupt
values (NaN); a run on the bench and one in process."""

from __future__ import annotations

import pytest
from _bench import run_edl

from edl_bench import cores
from edl_bench.replay_check import divergence
from edl_bench.scenario import load_scenario
from edl_ros import convert
from edl_ros.bag import read_messages
from edl_ros.cycles import SENSORS, has_bus, load_bus_inputs


def _faulted(tmp_path, plan: str, mode: str):
    out = tmp_path / f"{plan}_{mode}"
    res = run_edl(["run", "--scenario", "drop", "--mode", mode, "--faults", plan,
                   "--out", str(out), "--no-report"])  # fmt: skip
    assert res.returncode in (0, 5), res.stdout + res.stderr  # 5: an expectation failed
    return out


@pytest.mark.parametrize(
    "plan, mode", [("drop_radar_dropouts", "inprocess"), ("drop_radar_altitude_nan", "bench")]
)
def test_a_faulted_run_replays_identically(tmp_path, plan, mode):
    bag = _faulted(tmp_path, plan, mode)
    assert has_bus(bag)
    res = run_edl(["replay", str(bag), "--out", str(tmp_path / "replay"), "--expect-identical"])
    assert res.returncode == 0, res.stdout + res.stderr
    assert "edl replay: identical" in res.stdout
    assert divergence(bag, tmp_path / "replay") is None


def test_the_frames_stepped_in_process_give_the_recorded_commands(tmp_path):
    bag = _faulted(tmp_path, "drop_radar_dropouts", "inprocess")
    spec = load_scenario("drop")
    fsw = cores.make_fsw(spec, 0)
    got = []
    for f in load_bus_inputs(bag):
        for kind in ("imu", "radar", "discrete"):
            for data in f.data[kind]:
                fsw.receive(kind, *convert.decode_framed(SENSORS[kind][1], data))
        tick = convert.decode("edl_msgs/msg/EdlEvent", f.tick)
        cmd = fsw.frame(tick.cycle, tick.t).command
        got.append(convert.encode("edl_msgs/msg/VehicleCommand", cmd, spec.clock_epoch))
    want = [m.data for m in read_messages(bag, ["/edl/fsw/command"], decode=False)]
    assert len(got) == len(want) > 1500
    assert got == want  # byte for byte
