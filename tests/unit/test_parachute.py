"""Parachute model against independent truths: the inflation profile, the trim angle where
Cm crosses zero, and wrist mode against the multi-body descent."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from _physics import integrate, model

from edl_bench.scenario import CONFIG_DIR, load_scenario
from edl_core.contract import Command
from edl_core.params import edited
from sim_node import dynamics as dyn
from sim_node.aero_tables import load_parachute_aero
from sim_node.core import TruthSim

PC = load_parachute_aero(CONFIG_DIR / "vehicle" / "phoenix_parachute.yaml")


@pytest.mark.parametrize("stretch", [1.0, 5.0])
def test_inflation_multiplier_follows_its_profile(stretch):
    """The multiplier at time t after mortar fire is the tabulated ratio at t / (1.2 s x
    stretch), linear between knots; 0 before mortar fire; the table's end value after.
    Exact to 1e-12 (pure interpolation); the paper's delayed case is stretch 5 (~6 s)."""
    t_m = 100.0
    pc_par = np.zeros(10)
    pc_par[dyn.PC_T_MORTAR] = t_m
    pc_par[dyn.PC_T_FULL] = PC.inflation_time * stretch
    tab = PC.inflation
    for tt in np.linspace(-1.0, 3.0 * stretch, 97):
        got = dyn._inflation(t_m + tt, pc_par, tab)
        want = 0.0 if tt < 0 else np.interp(tt / (1.2 * stretch), tab[:, 0], tab[:, 1])
        assert got == pytest.approx(want, abs=1e-12)
    # full inflation is reached after 1.2 s nominal, ~6 s stretched
    assert dyn._inflation(t_m + 1.2 * stretch, pc_par, tab) == pytest.approx(
        np.interp(1.0, tab[:, 0], tab[:, 1])
    )


def _towed_parachute(alpha0_deg: float, V: float = 60.0, rho: float = 0.015):
    """The parachute towed at constant velocity through still air by a heavy anchor on a
    short stiff line at its confluence point, no gravity: the line force passes through
    the confluence, so only the aerodynamic moment about it acts on the attitude."""
    d0 = 17.5
    a = np.radians(alpha0_deg)
    # parachute x axis at angle alpha from the flight direction (+X), in the X-Z plane
    x_axis = np.array([np.cos(a), 0.0, np.sin(a)])
    z_axis = np.array([-np.sin(a), 0.0, np.cos(a)])
    R = np.column_stack([x_axis, np.cross(z_axis, x_axis), z_axis])
    from scipy.spatial.transform import Rotation

    q = Rotation.from_matrix(R).as_quat()
    conf = np.array([0.0, 0.0, 0.0])
    cg = conf - R @ np.array([d0, 0, 0])
    par = np.zeros(7)
    par[dyn.AP_SREF] = np.pi * 11.73**2 / 4
    par[dyn.AP_LREF] = 11.73
    par[dyn.AP_RX] = d0
    par[dyn.AP_SCALE] = 1.0
    r0 = np.array([4.0e6, 0.0, 0.0])  # far from the origin (the atmosphere is uniform)
    # tow line along the body axis, pre-stretched by the drag at the start angle: at trim the
    # aerodynamic force lies along the axis (CN = 0), so that start is an exact equilibrium
    k_line = 6.0e5
    drag = np.interp(a, PC.alpha, PC.coef[:, 1]) * 0.5 * rho * V**2 * np.pi * 11.73**2 / 4
    anchor = conf + x_axis * (0.5 + drag / k_line)
    bodies = [
        dict(mass=1e9, r=r0 + anchor, v=[V, 0, 0]),
        dict(
            mass=14.0,
            J=np.diag([90.0, 510.0, 510.0]),
            r=r0 + cg,
            v=[V, 0, 0],
            q=q,
            aero=dyn.AERO_PARACHUTE,
            aero_par=par,
        ),
    ]
    lines = [dict(a=0, b=1, pb=[d0, 0, 0], k=k_line, c=2000.0, L0=0.5)]
    M, y = model(bodies, lines, rho=rho)
    M = dyn.rebuilt(
        M,
        pc_alpha=PC.alpha,
        pc_coef=np.ascontiguousarray(PC.coef),
        pc_mach=PC.mach,
        pc_mmult=PC.mach_mult,
        pc_infl=PC.inflation,
    )
    return M, y


def _alpha_history(M, y, seconds, h=5e-4, every=20):
    _, Y = integrate(M, y, h, int(seconds / h), record_every=every)
    out = []
    for yy in Y:
        db = np.zeros((2, dyn.N_DIAG_BODY))
        dyn.rhs(0.0, yy, M, np.zeros_like(yy), db, np.zeros((1, 3)))
        out.append(db[1, dyn.DB_ALPHA])
    return np.degrees(np.array(out))


def _cm_zero_deg() -> float:
    """Where the tabulated Cm(alpha) crosses from positive to negative (the stable trim)."""
    a, cm = np.degrees(PC.alpha), PC.coef[:, 2]
    for i in range(1, len(a)):
        if cm[i - 1] >= 0.0 > cm[i] and a[i - 1] > 0:
            return float(a[i - 1] - cm[i - 1] * (a[i] - a[i - 1]) / (cm[i] - cm[i - 1]))
    raise AssertionError("no stable zero crossing of Cm")


def test_parachute_in_a_steady_stream_trims_where_cm_crosses_zero():
    """Started at the zero crossing of Cm it stays there (static trim: 0.05 deg over 4 s);
    started off it on either side it oscillates about it (the mean over whole swings is
    within 0.5 deg: the model has no aerodynamic damping, so it does not settle)."""
    trim = _cm_zero_deg()
    assert trim == pytest.approx(10.0, abs=0.5)  # the estimate is shaped so (the paper)
    M, y = _towed_parachute(trim)
    hist = _alpha_history(M, y, 4.0)
    assert np.max(np.abs(hist - trim)) < 0.05
    for start in (trim + 6.0, trim - 5.0):
        M, y = _towed_parachute(start)
        hist = _alpha_history(M, y, 40.0)
        assert hist.min() < trim < hist.max()  # it swings through the trim
        # mean between the first and last crossing of the trim value
        c = np.nonzero(np.diff(np.sign(hist - trim)))[0]
        assert len(c) >= 4
        assert np.mean(hist[c[0] : c[-1]]) == pytest.approx(trim, abs=0.5)


def _descent(model_kind: str, seconds: float) -> list[tuple[float, float]]:
    spec = load_scenario("drop").with_edits(
        {"initial": {"drop.initial_rate": {"value": [0.0, 0.0, 0.0], "source": "E: test"}}}
    )
    with edited(spec.edits):
        sim = TruthSim.from_inputs(dataclasses.replace(spec.truth, parachute_model=model_kind))
    out = []
    while sim.t < seconds:
        sim.apply(Command(sim.cycle, sim.t))
        sim.advance()
        if sim.cycle % 20 == 0:
            tr = sim.truth()
            cap = tr.body("capsule")
            out.append((cap.altitude_agl, float(np.linalg.norm(cap.velocity_enu))))
    return out


def test_wrist_mode_and_multibody_agree_on_steady_descent_speed():
    """The same drop flown with the parachute as a separate body on its lines and as pure
    drag on the capsule: at equal altitudes after the start transient, speeds agree within
    0.5% (wrist mode leaves out the 1.5 kg junction, 0.3% of the mass, 0.15% of the speed;
    the multi-body parachute rides the lines with small oscillations)."""
    mb = np.array(_descent("multibody", 50.0))
    wr = np.array(_descent("wrist", 50.0))
    sel = mb[:, 0] < 3000.0  # past the release transient
    v_wr = np.interp(mb[sel, 0], wr[::-1, 0], wr[::-1, 1])
    rel = np.abs(mb[sel, 1] - v_wr) / v_wr
    assert sel.sum() > 10
    assert np.max(rel) < 0.005, np.max(rel)
