"""TruthSim.motion (the bodies' motion without the right-hand side's diagnostics, what a
run that records nothing hands a powered radar) gives truth()'s figures to the last bit
for every body but the massless junction, and the radar measures the same from it: its
outputs through the whole of the nominal's radar-on flight (the parachute, the separated
lander with the backshell and the heatshield as targets, the powered descent, touchdown)
are the outputs it gives from truth(), field by field. Reading the motion moves nothing:
the flight after it is the flight without it."""

from __future__ import annotations

import math
import pickle

import numpy as np
from test_fsw_quiet import same

from edl_bench import cores
from edl_bench.scenario import load_scenario

_KINEMATIC = (
    "name", "dof", "parts", "cg_station", "position", "velocity", "orientation",
    "angular_velocity", "position_enu", "velocity_enu", "orientation_enu", "altitude_agl",
    "mass",
)  # fmt: skip


def test_the_radar_measures_the_same_from_the_motion_as_from_the_truth():
    spec = load_scenario("nominal")
    sim = cores.make_sim(spec, 0)
    fsw = cores.make_fsw(spec, 0)
    from_truth = cores.make_radar(spec, 0)
    from_motion = cores.make_radar(spec, 0)
    measured, junction_seen = 0, False
    while True:
        if sim.radar_power:
            state = pickle.dumps((sim.y, sim.diag_b, sim.diag_l, sim.model.fb, sim.model.ib))
            motion = sim.motion()
            assert pickle.dumps((sim.y, sim.diag_b, sim.diag_l, sim.model.fb, sim.model.ib)) == (
                state
            )  # the motion reads, never writes
            truth = sim.truth()
            names = [b.name for b in truth.bodies]
            junction_seen = junction_seen or "junction" in names
            assert [b.name for b in motion.bodies] == [n for n in names if n != "junction"]
            for bm in motion.bodies:
                bt = truth.body(bm.name)
                for f in _KINEMATIC:
                    same(getattr(bm, f), getattr(bt, f), f"cycle {sim.cycle}: {bm.name}.{f}")
                assert math.isnan(bm.mach) and np.isnan(bm.aero_force).all()
            assert motion.lines == [] and math.isnan(motion.density)
            assert (motion.cycle, motion.t, motion.radar_power) == (
                truth.cycle,
                truth.t,
                truth.radar_power,
            )
            r = from_motion.measure(motion)
            same(r, from_truth.measure(truth), f"cycle {sim.cycle}: radar")
            measured += 1
        else:
            r = from_truth.off(sim.cycle, sim.t)
            from_motion.off(sim.cycle, sim.t)
        out = fsw.step(sim.imu(), r, sim.discrete())
        if sim.finished:
            break
        sim.apply(out.command)
        sim.take_events()
        sim.advance()
    assert sim.finish_reason == "touchdown"
    assert measured > 2000 and junction_seen  # 2372 cycles with the radar on
