"""A warm restart of the flight computer, in process and deterministic: the nominal EDL
from a checkpoint after the radar's lock, the flight software gone for 10 s on the
parachute (no frames, no commands, its inputs lost) and then restored from its
warm-restart record (edl_core.checkpoint.write_warm/read_warm, as fsw_node does). It
reports the restart and the gap, dead-reckons over it, requalifies the radar and lands
inside the paper's touchdown limits. The same outage with the old rules (the last rate
extrapolated over the whole gap, the covariance not grown, the radar trusted at once)
crashes: the test can fail. The bench flies the same fault as a process kill
(tests/bench/test_process_faults.py)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from edl_bench import checkpoints as ckpts
from edl_core import checkpoint as ck
from fsw_node.navigation import Navigator

pytestmark = pytest.mark.slow

KILL, BACK = 915.0, 925.0  # [s] the outage: 60 s before the nominal separation (975.7 s)
# touchdown limits (S: sec. VI.C): vertical 1.4-3 m/s, horizontal below 1 m/s
V_MIN, V_MAX, H_MAX = 1.4, 3.0, 1.0


@pytest.fixture(scope="module")
def radar_lock(nominal_inprocess) -> Path:
    return nominal_inprocess / "checkpoints" / "radar_lock"


def _fly(ckpt: Path, record: Path, old_rules: bool = False):
    """Fly on from `ckpt` with the outage; returns (fsw events, the sim's touchdown)."""
    st = ckpts.load(ckpt)
    sim, radar, fsw = st.sim, st.radar, st.commander
    if old_rules:
        fsw.nav.p = dataclasses.replace(
            fsw.nav.p, dr_rate_span=1e9, dr_accel_sigma=0.0, dr_rate_sigma=0.0
        )
    events, down = [], False
    while not sim.finished:
        truth = sim.truth() if sim.radar_power else None
        imu, disc = sim.imu(), sim.discrete()
        r = radar.measure(truth) if truth is not None else radar.off(sim.cycle, sim.t)
        if KILL <= sim.t + 1e-9 < BACK:  # the computer is down: nothing read, nothing sent
            down = True
        else:
            if down:  # powered again: the state from its record, as fsw_node restarts
                fsw, head = ck.read_warm(record, "fsw")
                assert head["cycle"] == round(KILL / 0.05) - 1
                fsw.warm_restarted()
                down = False
            for kind, m in (("imu", imu), ("radar", r), ("discrete", disc)):
                fsw.receive(kind, m)
            out = fsw.frame(sim.cycle, sim.t)
            events += out.events
            ck.write_warm(record, "fsw", fsw, {"cycle": sim.cycle, "t": sim.t, "seed": 0})
            sim.apply(out.command)
        sim.take_events()
        sim.advance()
    return events, sim.touchdown


def test_a_warm_restart_on_the_parachute_lands_inside_the_limits(radar_lock, tmp_path):
    events, td = _fly(radar_lock, tmp_path / "fsw_node.warm")
    warm = [e for e in events if e.name == "fault_warm_restart"]
    assert len(warm) == 1 and warm[0].t == pytest.approx(BACK)
    assert "cycles 18300-18499 not flown" in warm[0].reason
    assert any(e.name == "fault_imu_gap" and e.t == pytest.approx(BACK) for e in events)
    sep = [e for e in events if e.name == "lander_separation"]
    assert len(sep) == 1 and "valid radar altitude" in sep[0].reason
    assert td is not None and V_MIN <= td.vertical_speed <= V_MAX, td
    assert td.horizontal_speed < H_MAX, td


def test_with_the_old_dead_reckoning_the_same_outage_crashes(radar_lock, tmp_path, monkeypatch):
    monkeypatch.setattr(Navigator, "requalify", lambda self: None)
    _, td = _fly(radar_lock, tmp_path / "fsw_node.warm", old_rules=True)
    assert td is not None and td.vertical_speed > V_MAX, td
