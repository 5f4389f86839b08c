"""The parachute on its lines after its anchor has landed: case 1848 of the Monte Carlo's
seed 1 (a light parachute, inertia multiplier 0.93). With the backshell on the ground and
the 25 ms step the parachute's state diverged (positions to 1e107 m, the junction NaN)
in the last seconds before the lander's touchdown; the truth now takes fine steps while a
line joins a grounded body to an airborne one (sim_node.core.TruthSim._anchored).

Why: with its anchor held by the ground, the light end of the train has a fast, damped
mode while the riser is taut (eigenvalues near -90 +- 90j 1/s), which one 25 ms RK4 step
amplifies instead of damping. The second test shows that on the flight's own states,
through the right-hand side's Jacobian: it can fail (a step that resolved the mode would
not amplify it). Whether a flight without the rule actually diverges depends on how long
the riser stays taut, and so on rounding: case 1848 flown so diverged on the machines of
the 2000-case campaign, and stays bounded on an AMD EPYC, whose BLAS rounds differently."""

from __future__ import annotations

import numpy as np
import pytest

from edl_bench import cores
from edl_bench.dispersions import load_dispersions
from edl_core.seeds import case_seed
from sim_node import dynamics as dyn
from sim_node.core import TruthSim
from sim_node.model import N_AUX

pytestmark = pytest.mark.slow

SEED, CASE = 1, 1848
# bounds on a sane parachute after its deploy near 10 km: its distance from Mars's centre
# within 50 km of 3390 km (the site is 4.1 km below the datum, the planet oblate), and its
# speed in the inertial frame below 1 km/s (the planet turns at ~240 m/s at the equator)
R_MARS, R_BOUND, V_BOUND = 3.39e6, 5.0e4, 1.0e3


def _rk4_gain(z: complex) -> float:
    """|R(z)| of the classical RK4 step on dy/dt = lambda y, z = lambda h."""
    return abs(1.0 + z + z * z / 2.0 + z**3 / 6.0 + z**4 / 24.0)


def _jacobian(sim: TruthSim) -> np.ndarray:
    """d(dy/dt)/dy of the truth's right-hand side at its state (central differences;
    the IMU accumulators left out)."""
    y, n = sim.y.copy(), sim.y.shape[0] - N_AUX
    db, dl = sim.diag_b.copy(), sim.diag_l.copy()

    def f(x: np.ndarray) -> np.ndarray:
        dy = np.zeros_like(x)
        dyn.rhs(sim.t, x, sim.model, dy, db, dl)
        return dy[:n]

    J = np.empty((n, n))
    for j in range(n):
        e = 1e-4 if j % 13 < 3 else 1e-7 * max(1.0, abs(y[j]))  # [m] positions, else rel.
        yp, ym = y.copy(), y.copy()
        yp[j] += e
        ym[j] -= e
        J[:, j] = (f(yp) - f(ym)) / (2.0 * e)
    return J


@pytest.fixture(scope="module")
def flight() -> dict:
    """Case 1848 flown closed loop with the rule. Along the way: the parachute's worst
    distance from R_MARS and inertial speed, and, on every state where the backshell rests
    on the ground and the riser is taut, the largest RK4 step gain |R(lambda h)| of a
    decaying mode (Re lambda < 0) of the right-hand side's Jacobian, for the 25 ms step
    and for the fine one."""
    spec = cores.validate("nominal", 0)
    disp = load_dispersions()
    applied = disp.apply(spec, disp.sample(SEED, CASE), label=f"case {CASE} of seed {SEED}")
    s = case_seed(SEED, CASE)
    sim, radar = cores.make_sim(applied.spec, s), cores.make_radar(applied.spec, s)
    fsw = cores.make_fsw(applied.spec, s)
    h_coarse, h_fine = sim.dt / sim.substeps_parachute, sim.dt / sim.substeps_fine
    out = {"worst_r": 0.0, "worst_v": 0.0, "coarse": 0.0, "fine": 0.0, "taut": 0}
    while not sim.finished:
        truth = sim.truth() if sim.radar_power else None
        r = radar.measure(truth) if truth is not None else radar.off(sim.cycle, sim.t)
        sim.apply(fsw.step(sim.imu(), r, sim.discrete()).command)
        sim.take_events()
        sim.advance()
        names = [b.name for b in sim.train.bodies]
        if "parachute" not in names:
            continue
        o = int(sim.model.b_off[names.index("parachute")])
        rr = float(np.linalg.norm(sim.y[o : o + 3]))
        vv = float(np.linalg.norm(sim.y[o + 3 : o + 6]))
        out["worst_r"] = max(out["worst_r"], abs(rr - R_MARS) if np.isfinite(rr) else np.inf)
        out["worst_v"] = max(out["worst_v"], vv if np.isfinite(vv) else np.inf)
        if "backshell" not in sim.train.grounded:
            continue
        if next(ln for ln in sim.truth().lines if ln.name == "riser").tension <= 0.0:
            continue  # slack: no line mode
        out["taut"] += 1
        lam = np.linalg.eigvals(_jacobian(sim))
        lam = lam[lam.real < 0.0]
        out["coarse"] = max(out["coarse"], max(_rk4_gain(x * h_coarse) for x in lam))
        out["fine"] = max(out["fine"], max(_rk4_gain(x * h_fine) for x in lam))
    out["sim"] = sim
    return out


def test_the_parachute_stays_bounded_after_the_backshell_lands(flight):
    sim = flight["sim"]
    assert sim.finish_reason == "touchdown"
    assert "backshell" in sim.train.grounded  # the anchor did land before the end
    assert flight["worst_r"] < R_BOUND and flight["worst_v"] < V_BOUND, flight
    assert 1.4 < sim.touchdown.vertical_speed < 3.0


def test_the_coarse_step_amplifies_the_anchored_train_the_fine_step_does_not(flight):
    """A step that resolves a decaying mode keeps its gain below 1. The 25 ms step's
    exceeds 1 (the mode grows instead of decaying); the fine step's does not."""
    assert flight["taut"] >= 3, flight  # the riser was taut on its grounded anchor
    assert flight["coarse"] > 1.5, flight  # measured: 2.06 (lambda near -92 + 89j 1/s)
    assert flight["fine"] <= 1.0, flight
