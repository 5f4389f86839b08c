"""The lock-step cycle's compiled entry point (sim_node.integrator.rk4_cycle): the figures
it returns beside the steps are those the numpy forms give, to the last bit (the
dynamic-pressure maximum with numpy's NaN rule, the junction's slack counter, |r| of body
0 as edl_core.rotation.norm, whether ground.settle has a body to put down, and the
carrier's probe for the next cycle as dynamics.probe gives it), and it
steps exactly as rk4_steps after the same zeroing. Over a drop run (the parachute, its
junction and lines) and a body pushed below the ground."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _fma_premise import bitwise

from edl_bench import cores
from edl_bench.scenario import load_scenario
from edl_core.contract import Command
from edl_core.rotation import norm
from sim_node import dynamics as dyn
from sim_node.integrator import STOP_NONE, rk4_cycle, rk4_steps


def _args(sim):
    return (sim.model, sim.diag_b, sim.diag_l, STOP_NONE, -1, -1, np.zeros((1, 3)), 0.0)


def _both(sim, cand, ground, h=1e-3, n=5, pb=-1):
    """(rk4_cycle's return and state, rk4_steps's after the numpy zeroing) from sim."""
    y1, y2 = sim.y.copy(), sim.y.copy()
    db1, db2 = sim.diag_b.copy(), sim.diag_b.copy()
    dl1, dl2 = sim.diag_l.copy(), sim.diag_l.copy()
    dl1[:, 2] = dl2[:, 2] = 7.0  # the peak tensions of an earlier cycle
    y1[-dyn.N_AUX :] = y2[-dyn.N_AUX :] = 3.0  # the IMU accumulators of one
    M = sim.model
    stat = M.jn_stat.copy()
    a = (STOP_NONE, -1, -1, np.zeros((1, 3)), 0.0, True)
    r1 = rk4_cycle(0.0, y1, h, n, M, db1, dl1, *a, np.zeros_like(y1), True, cand, ground, pb)
    got_stat = M.jn_stat.copy()
    M.jn_stat[:] = stat
    y2[-dyn.N_AUX :] = 0.0
    dl2[:, 2] = 0.0
    r2 = rk4_steps(0.0, y2, h, n, M, db2, dl2, *a, np.zeros_like(y2))
    assert np.array_equal(M.jn_stat, got_stat)
    return r1, (y1, db1, dl1), r2, (y2, db2, dl2)


@bitwise
def test_rk4_cycle_steps_as_rk4_steps_and_returns_the_numpy_figures():
    sim = cores.make_sim(load_scenario("drop"), 0)
    for _ in range(60):  # into the parachute's inflation: tensions, junction solves
        sim.apply(Command(sim.cycle, sim.t))
        sim.advance()
    ground = sim.env.ground_radius
    cand = np.array([int(o) for o in sim.model.b_off], dtype=np.int64)
    pb = sim.train.carrier_of("lander")
    r1, s1, r2, s2 = _both(sim, cand, ground, pb=pb)
    t, done, stopped, q, slack, r0, below, mach, agl = r1
    assert (t, done, stopped) == r2
    for a, b in zip(s1, s2, strict=True):
        assert a.tobytes() == b.tobytes()
    y, db, _ = s1
    qs = db[:, dyn.DB_QBAR]
    assert q == float(np.maximum.reduce(qs)) and q > 0.0
    assert slack == int(sim.model.jn_stat[dyn.JS_SLACK])
    assert r0 == norm(y[0:3])
    assert below is False  # a drop at altitude: nothing is on the ground
    # the probe ahead: dynamics.probe of the carrier at the end state, to the last bit
    assert (mach, agl) == dyn.probe(sim.model, y, pb, ground) and mach > 0.0
    assert _both(sim, cand, ground)[0][7:] == (0.0, pytest.approx(math.nan, nan_ok=True))
    # one body's CG exactly on the ground sphere counts (ground.settle does not skip it)
    o = int(cand[-1])
    scale = ground / norm(y[o : o + 3])
    sim.y[o : o + 3] = y[o : o + 3] * scale
    below = _both(sim, cand[-1:], norm(sim.y[o : o + 3]) + 50.0)[0][6]
    assert below is True
    below = _both(sim, np.zeros(0, dtype=np.int64), 0.0)[0][6]
    assert below is False


def test_the_dynamic_pressure_maximum_keeps_numpy_s_nan_rule():
    sim = cores.make_sim(load_scenario("drop"), 0)
    sim.apply(Command(sim.cycle, sim.t))
    sim.advance()
    y = sim.y.copy()
    y[int(sim.model.b_off[0]) + 3] = math.nan  # a NaN velocity: its qbar is NaN
    db, dl = sim.diag_b.copy(), sim.diag_l.copy()
    a = (STOP_NONE, -1, -1, np.zeros((1, 3)), 0.0, True)
    empty = np.zeros(0, dtype=np.int64)
    q = rk4_cycle(0.0, y, 1e-4, 1, sim.model, db, dl, *a, np.zeros_like(y), True, empty, 0.0)[3]
    assert math.isnan(q) and math.isnan(float(np.maximum.reduce(db[:, dyn.DB_QBAR])))
