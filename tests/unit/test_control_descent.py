"""Descent-engine control: allocation against the truth's independent thruster model,
saturation and priority, phase outputs, hover thrust, and a pitch step response flown on
a rigid body driven by the truth's engine wrench.

Independent references: sim_node.actuators (the truth's own geometry code and config
file, written apart from fsw_node.control_model) and scipy's rotations.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.spatial.transform import Rotation

from edl_bench.scenario import load_scenario
from edl_core.params import ParameterError, read_yaml
from fsw_node.control import DescentControl, allocate_engines, load_control
from fsw_node.nav_state import NavState
from sim_node.vehicle import Vehicle

REPO = Path(__file__).resolve().parents[2]
CONTROL_FILE = REPO / "config" / "fsw" / "phoenix_control.yaml"
PARAMS = load_control(CONTROL_FILE)
GM = PARAMS["planet"]["gm"]
R_MARS = 3.39e6  # [m] any radius near the surface: the tests only need g = GM / r^2

# Allocation is exact linear algebra on geometry equal to the truth's; 1e-6 N / N m is
# ~1e-9 of the 3.5 kN / 1 kN m scales, far above round-off, far below any sign or
# lever-arm error (which would show at the 1-100 N m level).
ALLOC_TOL_N = 1e-6
ALLOC_TOL_NM = 1e-6


@pytest.fixture(scope="module")
def truth_engines():
    f = load_scenario("scripted").files
    v = Vehicle.from_files(f["vehicle"], f["aero"])
    lander = v.capsule_body("lander", ("lander",), "lander")
    return v.engines, lander.cg, lander.J


def nav_level(
    tilt_about_y_deg: float = 0.0,
    v_enu=(0.0, 0.0, -2.4),
    w=(0.0, 0.0, 0.0),
    mass: float = 400.0,
    altitude: float = 30.0,
) -> NavState:
    """Lander at MCI (R, 0, 0), body x along the nadir (tilted about body y if asked).
    ENU there: east = MCI y, north = MCI z, up = MCI x."""
    R0 = np.column_stack([[-1.0, 0, 0], [0, 1.0, 0], [0, 0, -1.0]])  # body axes in MCI
    R = R0 @ Rotation.from_rotvec([0.0, math.radians(tilt_about_y_deg), 0.0]).as_matrix()
    q = Rotation.from_matrix(R).as_quat()  # scalar last
    return NavState(
        t=0.0,
        r_mci=np.array([R_MARS, 0, 0]),
        q_body_mci=q,
        w_body=np.array(w, float),
        altitude=altitude,
        v_enu=np.array(v_enu, float),
        up_body=R.T @ np.array([1.0, 0, 0]),
        mass=mass,
        valid=True,
    )


def test_allocation_reproduces_force_and_moment_in_the_truth_model(truth_engines):
    eng, cg, _ = truth_engines
    ctl = DescentControl(PARAMS)
    rng = np.random.default_rng(1)
    for _ in range(200):
        u = rng.uniform(0.35, 0.65)  # with |m| <= 300 N m inside the linear range
        m = rng.uniform(-300.0, 300.0, 2)
        duty, info = allocate_engines(u, m, ctl.P, 1.0)
        assert info["moment_scale"] == 1.0 and not info["throttle_limited"]
        F, M = eng.wrench(duty, cg)
        assert -F[0] == pytest.approx(u * ctl.axial_per_duty, abs=ALLOC_TOL_N)
        assert M[1:] == pytest.approx(m, abs=ALLOC_TOL_NM)
        assert abs(M[0]) < ALLOC_TOL_NM  # no roll from the engines
        # canted engines: a differential adds a side force of at most sin(cant) per
        # unit of differential thrust
        side_bound = math.sin(math.radians(5.0)) * eng.thrust * np.abs(duty - u).sum()
        assert np.linalg.norm(F[1:]) <= side_bound + ALLOC_TOL_N


def test_engines_have_no_roll_authority(truth_engines):
    eng, cg, _ = truth_engines
    ctl = DescentControl(PARAMS)
    assert np.abs(ctl.B[3]).max() < 1e-12
    for i in range(12):
        e = np.zeros(12)
        e[i] = 1.0
        assert abs(eng.wrench(e, cg)[1][0]) < 1e-12


def test_saturation_keeps_the_moment_and_gives_up_throttle(truth_engines):
    eng, cg, _ = truth_engines
    P = DescentControl(PARAMS).P
    m = np.array([400.0, -250.0])
    # full throttle requested: the moment is delivered exactly, throttle comes down
    duty, info = allocate_engines(1.0, m, P, 1.0)
    assert info["throttle_limited"] and info["throttle"] < 1.0 and info["moment_scale"] == 1.0
    assert eng.wrench(duty, cg)[1][1:] == pytest.approx(m, abs=ALLOC_TOL_NM)
    assert duty.max() == pytest.approx(1.0)
    # zero throttle requested: throttle rises just enough to make the moment
    duty, info = allocate_engines(0.0, m, P, 1.0)
    assert info["throttle_limited"] and duty.min() == pytest.approx(0.0, abs=1e-12)
    assert eng.wrench(duty, cg)[1][1:] == pytest.approx(m, abs=ALLOC_TOL_NM)
    # a moment beyond the differential span: same direction, scaled to the span
    big = np.array([4000.0, 3000.0])
    duty, info = allocate_engines(0.5, big, P, 1.0)
    got = eng.wrench(duty, cg)[1][1:]
    assert 0.0 < info["moment_scale"] < 1.0
    assert got == pytest.approx(big * info["moment_scale"], abs=ALLOC_TOL_NM)
    assert duty.min() == pytest.approx(0.0, abs=1e-12)
    assert duty.max() == pytest.approx(1.0, abs=1e-12)


def test_duties_stay_within_limits_for_any_request():
    P = DescentControl(PARAMS).P
    rng = np.random.default_rng(7)
    for _ in range(2000):
        duty, _ = allocate_engines(rng.uniform(-0.5, 1.5), rng.normal(0, 800, 2), P, 0.9)
        assert duty.min() >= 0.0 and duty.max() <= 0.9


def test_phases_without_thrust_command_engines_off():
    ctl = DescentControl(PARAMS)
    for phase in ("separated", "landed"):
        duty, diag = ctl.update(nav_level(), phase, 0.05)
        assert duty == [0.0] * 12 and diag["phase"] == phase
    with pytest.raises(ValueError, match="unknown descent phase"):
        ctl.update(nav_level(), "hover", 0.05)


def test_constant_velocity_on_speed_and_level_asks_for_hover_thrust():
    """At 2.4 m/s down, level: thrust m g exactly (the speed error is zero), no moment,
    equal duties. Tolerance 1e-9 relative: the same arithmetic, no model difference."""
    nav = nav_level()
    duty, diag = DescentControl(PARAMS).update(nav, "constant_velocity", 0.05)
    g = GM / R_MARS**2
    assert diag["thrust_request"] == pytest.approx(nav.mass * g, rel=1e-9)
    assert np.abs(diag["moment_request"]).max() < 1e-9
    assert np.ptp(duty) < 1e-12


def test_thrust_direction_by_phase():
    ctl = DescentControl(PARAMS)
    nav = nav_level(v_enu=(10.0, 0.0, -50.0), altitude=600.0)
    ctl.update(nav, "powered_descent", 0.05)  # tip-up starts: push against the drift
    nav.t = 1.0
    _, d = ctl.update(nav, "powered_descent", 0.05)
    tilt = PARAMS["descent_control"]["tip_up_tilt"]  # rad (SI at load)
    assert d["mode"] == "tip_up"
    assert d["thrust_direction_enu"] == pytest.approx([-math.sin(tilt), 0, math.cos(tilt)])
    nav.t = 10.0
    _, d = ctl.update(nav, "powered_descent", 0.05)  # gravity turn: against the velocity
    assert d["mode"] == "gravity_turn"
    v = np.array([10.0, 0.0, -50.0])
    assert d["thrust_direction_enu"] == pytest.approx(-v / np.linalg.norm(v))
    nav.v_enu = np.array([3.0, 0.0, -2.4])  # constant velocity: tilt limited
    _, d = ctl.update(nav, "constant_velocity", 0.05)
    t = d["thrust_direction_enu"]
    lim = PARAMS["descent_control"]["max_constant_velocity_tilt"]  # rad
    assert t[0] < 0 and math.atan2(math.hypot(t[0], t[1]), t[2]) == pytest.approx(lim)


def test_pitch_step_response_on_a_rigid_body(truth_engines):
    """A 10 deg pitch error, flown on a single-axis rigid body whose moment is the truth's
    wrench of the commanded duties: settles inside 1 deg within 3 s (w_n = 3 rad/s,
    zeta 0.8: 2% settling ~1.7 s, plus the rate limit and one-cycle delay), overshoot
    below 2 deg (ideal 1.5% of 10 deg; the margin covers the discrete delay)."""
    eng, cg, J = truth_engines
    ctl = DescentControl(PARAMS)
    dt, th, w = 0.05, math.radians(10.0), 0.0
    worst_over = 0.0
    for _ in range(int(3.0 / dt)):
        nav = nav_level(math.degrees(th), w=(0.0, w, 0.0), mass=420.0)
        duty, _ = ctl.update(nav, "constant_velocity", dt)
        My = eng.wrench(np.array(duty), cg)[1][1]
        w += My / J[1, 1] * dt
        th += w * dt
        worst_over = max(worst_over, -math.degrees(th))
    assert abs(math.degrees(th)) < 1.0
    assert worst_over < 2.0


def test_mass_estimate_falls_back_to_own_bookkeeping():
    """NaN navigated mass: the controller uses the separation mass minus the propellant
    its own commanded duties burned (duty x thrust / (Isp g0) x dt)."""
    ctl = DescentControl(PARAMS)
    nav = nav_level(mass=math.nan)
    for _ in range(20):
        ctl.update(nav, "constant_velocity", 0.05)
    before = ctl.burned
    _, d = ctl.update(nav, "constant_velocity", 0.05)
    assert before > 0.0
    assert d["mass"] == pytest.approx(
        PARAMS["vehicle"]["lander"]["mass_at_separation"] - before, rel=1e-12
    )


@pytest.mark.parametrize(
    "edit, key",
    [
        (lambda r: r["rcs"]["thrust"].update(unit="lbf"), "rcs.thrust"),
        (
            lambda r: r["descent_control"]["min_deceleration"].update(value=9.0),
            "descent_control.min_deceleration",
        ),
        (
            lambda r: r["vehicle"]["lander"]["moments"].update(value=[10.0, 76.0, 100.0]),
            "vehicle.lander",
        ),
    ],
)
def test_load_control_reports_bad_values(tmp_path, edit, key):
    raw = read_yaml(CONTROL_FILE)
    edit(raw)
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(raw))
    with pytest.raises(ParameterError) as e:
        load_control(p)
    assert key in str(e.value)


def test_thrust_efficiency_learns_a_weak_engine_from_the_sensed_force():
    """Engines giving 90% of the modelled thrust: the sensed specific force along -x
    (0.9 x modelled thrust / m) drives the estimate to 0.9 (first-order filter, tau 1 s:
    within 1% after 6 s), and the hover thrust request rises by 1/0.9 in duty."""
    ctl = DescentControl(PARAMS)
    nav = nav_level()
    for _ in range(120):
        duty, d = ctl.update(nav, "constant_velocity", 0.05)
        axial = -float(ctl.B[0] @ np.array(duty))
        nav.f_body = np.array([-0.9 * axial / nav.mass, 0.0, 0.0])
    assert ctl.eta == pytest.approx(0.9, rel=0.01)
    g = GM / R_MARS**2
    assert d["throttle"] * ctl.axial_per_duty * ctl.eta == pytest.approx(nav.mass * g, rel=0.01)


def test_control_modules_import_only_fsw_side_code():
    """The control laws import numpy/scipy, the standard library, edl_core.params /
    contract and fsw_node modules: never the truth side (sim_node, radar_node)."""
    import ast

    allowed_roots = {
        "numpy",
        "scipy",
        "math",
        "dataclasses",
        "itertools",
        "pathlib",
        "__future__",
        "typing",
    }
    for path in sorted((REPO / "fsw_node").glob("control*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = ["." if node.level else node.module]
            else:
                continue
            for n in names:
                ok = n == "." or n.split(".")[0] in allowed_roots or n.split(".")[0] == "edl_core"
                assert ok, f"{path.name} imports {n}"


def test_enu_in_body_equals_its_numpy_form_bit_for_bit():
    """enu_in_body's small-vector cross products (edl_core.rotation.cross) give np.cross's
    bits, and its matrix np.column_stack's values and C order."""
    from fsw_node.control_model import enu_in_body

    rng = np.random.default_rng(7)
    for _ in range(200):
        r = rng.normal(size=3) * 3.4e6
        R = Rotation.random(random_state=rng).as_matrix()
        up = rng.normal(size=3)
        got = enu_in_body(r, R, up)
        u = up / np.linalg.norm(up)
        em = np.cross([0.0, 0.0, 1.0], r)
        e = R.T @ (em / math.sqrt(float(em @ em)))
        e = e - np.dot(e, u) * u
        e /= math.sqrt(float(e @ e))
        want = np.column_stack([e, np.cross(u, e), u])
        assert got.flags.c_contiguous
        assert got.tobytes() == want.tobytes()
