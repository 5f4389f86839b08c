"""The parachute on its lines after its anchor has landed: case 1848 of the Monte Carlo's
seed 1 (a light parachute, inertia multiplier 0.93). With the backshell on the ground and
the 25 ms step the parachute's state diverged (positions to 1e107 m, the junction NaN)
in the last seconds before the lander's touchdown; the truth now takes fine steps while a
line joins a grounded body to an airborne one (sim_node.core.TruthSim._anchored). The
same flight without that rule diverges: the test can fail."""

from __future__ import annotations

import numpy as np
import pytest

from edl_bench import cores
from edl_bench.dispersions import load_dispersions
from edl_core.seeds import case_seed
from sim_node.core import TruthSim

pytestmark = pytest.mark.slow

SEED, CASE = 1, 1848
# bounds on a sane parachute after its deploy near 10 km: its distance from Mars's centre
# within 50 km of 3390 km (the site is 4.1 km below the datum, the planet oblate), and its
# speed in the inertial frame below 1 km/s (the planet turns at ~240 m/s at the equator)
R_MARS, R_BOUND, V_BOUND = 3.39e6, 5.0e4, 1.0e3


def _fly() -> tuple[TruthSim, float, float]:
    spec = cores.validate("nominal", 0)
    disp = load_dispersions()
    applied = disp.apply(spec, disp.sample(SEED, CASE), label=f"case {CASE} of seed {SEED}")
    s = case_seed(SEED, CASE)
    sim, radar = cores.make_sim(applied.spec, s), cores.make_radar(applied.spec, s)
    fsw = cores.make_fsw(applied.spec, s)
    worst_r, worst_v = 0.0, 0.0
    while not sim.finished:
        truth = sim.truth() if sim.radar_power else None
        r = radar.measure(truth) if truth is not None else radar.off(sim.cycle, sim.t)
        out = fsw.step(sim.imu(), r, sim.discrete())
        sim.apply(out.command)
        sim.take_events()
        sim.advance()
        names = [b.name for b in sim.train.bodies]
        if "parachute" in names:
            o = int(sim.model.b_off[names.index("parachute")])
            rr = float(np.linalg.norm(sim.y[o : o + 3]))
            vv = float(np.linalg.norm(sim.y[o + 3 : o + 6]))
            worst_r = max(worst_r, abs(rr - R_MARS) if np.isfinite(rr) else np.inf)
            worst_v = max(worst_v, vv if np.isfinite(vv) else np.inf)
    return sim, worst_r, worst_v


def test_the_parachute_stays_bounded_after_the_backshell_lands():
    sim, worst_r, worst_v = _fly()
    assert sim.finish_reason == "touchdown"
    assert "backshell" in sim.train.grounded  # the anchor did land before the end
    assert worst_r < R_BOUND and worst_v < V_BOUND, (worst_r, worst_v)
    assert 1.4 < sim.touchdown.vertical_speed < 3.0


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # the diverged state's snapshot
def test_without_fine_steps_on_an_anchored_train_it_diverges(monkeypatch):
    monkeypatch.setattr(TruthSim, "_anchored", lambda self: False)
    _, worst_r, worst_v = _fly()
    assert not (worst_r < R_BOUND and worst_v < V_BOUND), (worst_r, worst_v)
