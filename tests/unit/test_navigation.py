"""Onboard navigation (fsw_node/navigation.py) against independent truth functions."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from edl_core.contract import RadarOut
from edl_core.rotation import dcm_from_quat as dcm
from edl_core.rotation import quat_from_rotvec, quat_mul
from fsw_node.config import Uplink, load_edl_config
from fsw_node.navigation import Navigator, gravity

REPO = Path(__file__).resolve().parents[2]
CFG = load_edl_config(REPO / "config" / "fsw" / "phoenix_fsw.yaml")
P = CFG.nav
DT = 0.05  # [s]
R0 = P.ground_radius + 5000.0  # [m] a vehicle 5 km above the onboard ground


def _nav(r, v, q=(0.0, 0.0, 0.0, 1.0), **over) -> Navigator:
    return Navigator(
        replace(P, **over),
        Uplink(0.0, np.asarray(r, float), np.asarray(v, float), np.asarray(q, float)),
    )


def _potential_gradient(r: np.ndarray) -> np.ndarray:
    """-grad U by central differences of U = -mu/r (1 - J2 (R/r)^2 P2(z/r))."""

    def U(x):
        rn = np.linalg.norm(x)
        s = x[2] / rn
        return -P.gm / rn * (1 - P.j2 * (P.req / rn) ** 2 * 0.5 * (3 * s * s - 1))

    h = 1.0  # [m]
    return np.array([-(U(r + h * e) - U(r - h * e)) / (2 * h) for e in np.eye(3)])


@pytest.mark.parametrize("lat", [0.0, 35.0, 68.2, 90.0])
def test_gravity_is_the_gradient_of_the_j2_potential(lat):
    la = math.radians(lat)
    r = 3.5e6 * np.array([math.cos(la) * 0.6, math.cos(la) * 0.8, math.sin(la)])
    g = gravity(r, P.gm, P.req, P.j2)
    # central differences of a smooth potential with h = 1 m: relative error ~1e-9
    assert g == pytest.approx(_potential_gradient(r), rel=1e-7, abs=1e-9)


def test_free_fall_propagation_follows_the_gravity_field():
    """Zero increments (a coasting vehicle): 600 s of strapdown at 20 Hz against a fine
    RK4 integration of the same field; the trapezoid's error is well below a metre."""
    r0 = np.array([3.6e6, -1.0e6, 1.9e6])
    v0 = np.array([1500.0, 3200.0, 1800.0])
    nav = _nav(r0, v0)
    n = int(600.0 / DT)
    for k in range(1, n + 1):
        nav.propagate(np.zeros(3), np.zeros(3), k * DT, DT)
    h, y = 0.01, np.concatenate([r0, v0])

    def f(y):
        return np.concatenate([y[3:], gravity(y[:3], P.gm, P.req, P.j2)])

    for _ in range(int(600.0 / h)):
        k1 = f(y)
        k2 = f(y + 0.5 * h * k1)
        k3 = f(y + 0.5 * h * k2)
        k4 = f(y + h * k3)
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert np.linalg.norm(nav.r - y[:3]) < 0.5  # [m] over ~2000 km of arc
    assert np.linalg.norm(nav.v - y[3:]) < 2e-3  # [m/s]


def test_coning_motion_attitude_stays_exact():
    """A body spinning about x while its spin axis cones: increments of the exact motion,
    attitude compared with the analytic one after 20 s (error << the 0.05 deg uplink
    error the filter budgets)."""
    spin, cone = 0.5, 0.2  # [rad/s]
    axis0 = np.array([1.0, 0.0, 0.0])

    def q_true(t):  # q = exp(cone t z) (x) exp(spin t x): body rate w = spin x + cone z_b
        return quat_mul(
            quat_from_rotvec(cone * t * np.array([0, 0, 1.0])), quat_from_rotvec(spin * t * axis0)
        )

    nav = _nav([R0, 0, 0], [0, 0, 0], gm=0.0)
    sub = 50
    for k in range(1, int(20.0 / DT) + 1):
        dth = np.zeros(3)
        for j in range(sub):  # integrate the body rate over the cycle finely
            t = (k - 1) * DT + (j + 0.5) * DT / sub
            w_body = dcm(q_true(t)).T @ (cone * np.array([0, 0, 1.0])) + spin * axis0
            dth += w_body * DT / sub
        nav.propagate(dth, np.zeros(3), k * DT, DT)
    err = dcm(nav.q) @ dcm(q_true(20.0)).T
    angle = math.acos(np.clip(0.5 * (np.trace(err) - 1), -1, 1))
    assert math.degrees(angle) < 0.005


def test_specific_force_in_a_rotating_body_integrates_to_the_inertial_velocity():
    """Constant inertial specific force seen by a body spinning at 20 deg/s: the rotation
    compensation keeps the velocity error small (no gravity)."""
    f_n = np.array([2.0, -1.0, 3.5])  # [m/s^2] inertial
    w = np.radians([0.0, 20.0, 5.0])  # [rad/s] body rate
    nav = _nav([R0, 0, 0], [0, 0, 0], gm=0.0)
    sub, T = 50, 10.0
    for k in range(1, int(T / DT) + 1):
        dv = np.zeros(3)
        for j in range(sub):
            t = (k - 1) * DT + (j + 0.5) * DT / sub
            dv += dcm(quat_from_rotvec(w * t)).T @ f_n * DT / sub
        nav.propagate(w * DT, dv, k * DT, DT)
    assert np.linalg.norm(nav.v - f_n * T) < 0.01  # [m/s] of 41 m/s
    assert np.linalg.norm(nav.r - (np.array([R0, 0, 0]) + 0.5 * f_n * T**2)) < 0.1


def _radar(k, alt, vel=None, sigma=0.5, vsigma=0.1):
    return RadarOut(
        k,
        k * DT,
        True,
        "tracking",
        [],
        alt,
        sigma,
        alt is not None,
        np.full(3, math.nan) if vel is None else np.asarray(vel, float),
        vsigma,
        vel is not None,
    )


def _hanging(alt_err=0.0, vel_err=0.0):
    """A vehicle descending vertically at 60 m/s relative to the ground, body x down;
    the navigator starts with the given altitude and vertical-velocity errors."""
    r = np.array([R0, 0.0, 0.0])
    spin = np.array([0.0, 0.0, P.omega])
    v = np.cross(spin, r) + np.array([-60.0, 0.0, 0.0])
    q = quat_from_rotvec(np.array([0.0, 0.0, math.pi]))  # body x along -MCI x (down)
    nav = _nav(r + np.array([alt_err, 0, 0]), v + np.array([-vel_err, 0, 0]), q)
    return nav, r, v, q


def test_radar_altitude_and_velocity_updates_remove_the_navigation_error():
    nav, r, v, q = _hanging(alt_err=300.0, vel_err=3.0)
    lever = P.radar_position - P.imu_position  # the antenna is 0.2 m below the IMU
    for k in range(1, 101):
        t = k * DT
        r_true = r + np.array([-60.0, 0, 0]) * t  # no gravity in the truth either: gm = 0
        nav.p = replace(nav.p, gm=0.0)
        nav.propagate(np.zeros(3), np.zeros(3), t, DT)
        h_ant = (
            np.linalg.norm(r_true)
            - P.ground_radius
            + float((r_true / np.linalg.norm(r_true)) @ (dcm(q) @ lever))
        )
        v_ant = dcm(q).T @ (v - np.cross([0, 0, P.omega], r_true))
        upd = nav.update_radar(_radar(k, h_ant, v_ant))
        # the first altitudes qualify the radar (they fall at the navigated speed), unused
        qualifying = k < P.radar_qualify_cycles
        assert upd.altitude_accepted is not qualifying and not upd.altitude_rejected
        assert upd.velocity_accepted
    assert abs(nav.altitude() - (np.linalg.norm(r_true) - P.ground_radius)) < 0.2  # [m]
    v_rel_err = nav.v_rel() - (v - np.cross([0, 0, P.omega], r_true))
    assert np.linalg.norm(v_rel_err) < 0.05  # [m/s]
    s = nav.state(100)
    assert s.altitude_sigma < 0.5 and s.radar_age == 0.0
    # x points down; the filter may trade a little attitude for the velocity innovation
    # that its position error causes (-W x dr): bounded by its 0.2 deg attitude budget
    tilt = math.degrees(math.acos(np.clip(-s.up_body[0], -1.0, 1.0)))
    assert tilt < math.degrees(P.att_vel_sigma)
    # truth in ENU at r_true on the MCI x axis: east = MCI y, up = MCI x
    v_rel_true = v - np.cross([0, 0, P.omega], r_true)
    assert s.v_enu == pytest.approx([v_rel_true[1], v_rel_true[2], v_rel_true[0]], abs=0.05)


def test_a_persistent_outlier_after_lock_stays_rejected():
    """A lock on the falling heatshield (radar altitude 400 m short) for longer than
    max_rejections, once navigation is radar-aided: every reading rejected, the state
    untouched by them; the first good reading afterwards is accepted again."""
    nav, r, v, q = _hanging()
    nav.p = replace(nav.p, gm=0.0)
    h0 = np.linalg.norm(r) - P.ground_radius  # IMU height; the antenna reads 0.2 m less

    def reading(k, bias=0.0):
        return _radar(k, h0 - 60.0 * k * DT - 0.2 + bias)

    for k in range(1, 41):  # converge on good data (after the radar qualifies)
        nav.propagate(np.zeros(3), np.zeros(3), k * DT, DT)
        assert nav.update_radar(reading(k)).altitude_accepted is (k >= P.radar_qualify_cycles)
    for k in range(41, 41 + 2 * P.max_rejections):
        nav.propagate(np.zeros(3), np.zeros(3), k * DT, DT)
        upd = nav.update_radar(reading(k, bias=-400.0))
        assert upd.altitude_rejected and not upd.reopened
        assert abs(nav.altitude() - (h0 - 60.0 * k * DT)) < 0.5  # coasting on the IMU
    k = 41 + 2 * P.max_rejections
    nav.propagate(np.zeros(3), np.zeros(3), k * DT, DT)
    assert nav.update_radar(reading(k)).altitude_accepted


def test_the_filter_reopens_if_the_first_readings_keep_failing_the_gate():
    """Acquisition with an IMU-only altitude error far beyond the covariance (5 km against
    a filter that believes 10 m): after max_rejections the covariance reopens and the
    radar is taken."""
    nav, r, v, q = _hanging(alt_err=5000.0)
    nav.p = replace(nav.p, gm=0.0)
    nav.P[:6, :6] = np.eye(6) * 10.0**2
    h0 = np.linalg.norm(r) - P.ground_radius
    reopened = None
    n = P.radar_qualify_cycles  # the first n - 1 qualify the radar (ground: they do)
    for k in range(1, n + P.max_rejections + 5):
        nav.propagate(np.zeros(3), np.zeros(3), k * DT, DT)
        upd = nav.update_radar(_radar(k, h0 - 60.0 * k * DT - 0.2))
        if upd.reopened:
            reopened = k
            break
        assert upd.altitude_rejected is (k >= n)
    # the max_rejections-th rejection in a row after qualification
    assert reopened == n - 1 + P.max_rejections
    assert upd.altitude_accepted
    assert abs(nav.altitude() - (h0 - 60.0 * reopened * DT)) < 100.0  # [m] of 5000 off


def test_missing_cycles_are_dead_reckoned_with_the_last_rate_and_force():
    f_b, w_b = np.array([-3.7, 0.1, 0.0]), np.radians([0.5, 0.0, 1.0])
    a, b = _nav([R0, 0, 0], [0, 0, 0], gm=0.0), _nav([R0, 0, 0], [0, 0, 0], gm=0.0)
    for k in range(1, 41):
        a.propagate(w_b * DT, f_b * DT, k * DT, DT)
        if k in (20, 21, 22):
            b.propagate(None, None, k * DT, 0.0)  # no sample: dead-reckon to t
        else:
            b.propagate(w_b * DT, f_b * DT, k * DT, DT)
    assert b.t == pytest.approx(a.t)
    assert np.linalg.norm(b.v - a.v) < 1e-6 and np.linalg.norm(b.r - a.r) < 1e-5


def _rocking(nav: Navigator, t0: float, t1: float, gap=None) -> Navigator:
    """Fly `nav` over [t0, t1] on a capsule rocking on its bridles: pitch 10 deg sin(2 pi
    t / 3 s), specific force 3.7 m/s^2 along body -x (the drag); no IMU inside `gap`."""
    A, om, f = math.radians(10.0), 2 * math.pi / 3.0, np.array([-3.7, 0.0, 0.0])
    for k in range(round(t0 / DT) + 1, round(t1 / DT) + 1):
        t = k * DT
        if gap is not None and gap[0] < t <= gap[1] + 1e-9:
            nav.propagate(None, None, t, 0.0)
            continue
        dth = np.array([0.0, A * (math.sin(om * t) - math.sin(om * (t - DT))), 0.0])
        nav.propagate(dth, f * DT, t, DT)
    return nav


def test_a_long_gap_holds_the_attitude_and_its_error_stays_inside_the_covariance():
    """A 4 s gap in the IMU data on a rocking capsule (a warm restart of the flight
    computer): the last rate is extrapolated for dr_rate_span only, then the attitude is
    held, and the covariance grown over the gap covers the error it leaves (against the
    same flight with every IMU interval: the truth here)."""
    gap = (2.0, 6.0)  # [s] the gap starts at the rocking's largest rate (t = 0, 3, 6 s)
    full = _rocking(_nav([R0, 0, 0], [0, 0, 0], gm=0.0), 0.0, 6.0)
    held = _rocking(_nav([R0, 0, 0], [0, 0, 0], gm=0.0), 0.0, 6.0, gap)
    old = _rocking(_nav([R0, 0, 0], [0, 0, 0], gm=0.0, dr_rate_span=1e9), 0.0, 6.0, gap)
    assert np.all(held.w_body == 0.0)

    def att_err(n):  # [deg] the angle between the two attitudes
        d = quat_mul(full.q * np.array([-1, -1, -1, 1]), n.q)
        return math.degrees(2 * math.acos(min(1.0, abs(d[3]))))

    # held, the attitude is off by at most the rocking's amplitude; the old rule (the
    # last rate for the whole gap) turns it far further
    assert att_err(held) < 20.0 < att_err(old)
    dv = held.v - full.v
    sig_v = np.sqrt(np.diag(held.P)[3:6])
    assert np.all(np.abs(dv) < 3.0 * sig_v), (dv, sig_v)
    sig_psi = math.degrees(math.sqrt(held.P[7, 7]))
    assert att_err(held) < 3.0 * sig_psi
    # the growth itself: P_vv by sa^2 T^2 and P_psi by sw^2 T^2 at least over the gap
    T = gap[1] - gap[0]
    assert held.P[6, 6] >= P.dr_rate_sigma**2 * T**2
    assert held.P[3, 3] - full.P[3, 3] >= P.dr_accel_sigma**2 * T**2


def test_a_gap_covered_at_once_or_cycle_by_cycle_gives_the_same_state():
    """The held rate and the growth follow the gap's own clock, not the calls."""
    a = _rocking(_nav([R0, 0, 0], [0, 0, 0], gm=0.0), 0.0, 1.0)
    b = _rocking(_nav([R0, 0, 0], [0, 0, 0], gm=0.0), 0.0, 1.0)
    a.propagate(None, None, 3.0, 0.0)
    for k in range(21, 61):
        b.propagate(None, None, k * DT, 0.0)
    assert b.t == pytest.approx(a.t)
    assert np.allclose(a.P, b.P, rtol=1e-9, atol=1e-12)
    assert np.allclose(a.q, b.q, atol=1e-12) and np.allclose(a.v, b.v, atol=1e-9)


def test_the_uplink_is_the_nominal_truth_plus_the_documented_error():
    """config/fsw/phoenix_uplink.yaml must follow the nominal scenario's initial state:
    regenerate it with scripts/make_uplink.py when the entry state changes."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "make_uplink", REPO / "scripts" / "make_uplink.py"
    )
    mk = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mk)
    want = mk.uplink_state()
    up = CFG.uplink
    # the file stores 10 significant digits: ~1 mm at 3.5e6 m, 1e-6 m/s at 3.5e3 m/s
    assert np.linalg.norm(up.r_mci - want["r"]) < 0.01, "stale: run scripts/make_uplink.py"
    assert np.linalg.norm(up.v_mci - want["v"]) < 1e-5
    assert np.linalg.norm(up.q_body_mci - want["q"]) < 1e-8


def test_the_mass_estimate_follows_the_events_and_the_commanded_burn():
    from fsw_node.mass import MassEstimate

    m = MassEstimate(CFG.mass)
    assert m.mass == CFG.mass["entry_mass"]
    m.event("heatshield_jettison")
    assert m.mass == pytest.approx(CFG.mass["entry_mass"] - CFG.mass["heatshield_mass"])
    m.event("lander_separation")
    assert m.mass == CFG.mass["lander_mass"]
    for _ in range(20):  # 12 engines at full duty for 1 s
        m.burn([1.0] * 12, DT)
    flow = 12 * CFG.mass["engine_thrust"] / (CFG.mass["engine_isp"] * 9.80665)  # [kg/s]
    assert m.mass == pytest.approx(CFG.mass["lander_mass"] - flow * 1.0, rel=1e-12)


def test_a_lock_on_the_falling_heatshield_does_not_qualify_the_radar():
    """IMU-only navigation 600 m high at radar power-on; the radar locks on the heatshield
    below (its range held near 900 m while the lander falls at 60 m/s): never used, each
    full window rejected with its rate; then the ground comes into range and falls at the
    navigated speed: qualified after radar_qualify_cycles, and the altitude corrected."""
    nav, r, v, q = _hanging(alt_err=600.0)
    nav.p = replace(nav.p, gm=0.0)
    h0 = np.linalg.norm(r) - P.ground_radius  # true IMU height
    n = P.radar_qualify_cycles
    rng = np.random.default_rng(3)
    k = 0
    for _ in range(3 * n):  # the heatshield: range ~900 m, 3 m noise, slowly opening
        k += 1
        nav.propagate(np.zeros(3), np.zeros(3), k * DT, DT)
        upd = nav.update_radar(_radar(k, 900.0 + 5.0 * k * DT + rng.normal(0, 3.0)))
        assert not upd.altitude_accepted
        assert upd.altitude_rejected is (k >= n), k
        if upd.altitude_rejected:
            assert "not qualified" in upd.detail
    assert not nav.radar_qualified
    assert nav.altitude() - (h0 - 60.0 * k * DT) == pytest.approx(600.0, abs=1.0)
    k += 1  # a cycle without a valid altitude (the lock lost: no update), then the ground
    nav.propagate(np.zeros(3), np.zeros(3), k * DT, DT)
    for i in range(n):
        k += 1
        nav.propagate(np.zeros(3), np.zeros(3), k * DT, DT)
        upd = nav.update_radar(_radar(k, h0 - 60.0 * k * DT - 0.2 + rng.normal(0, 3.0)))
        assert upd.altitude_accepted is (i == n - 1) and not upd.altitude_rejected
    assert nav.radar_qualified
    assert abs(nav.altitude() - (h0 - 60.0 * k * DT)) < 15.0  # [m] from 600 m off


def test_a_wrong_velocity_before_the_altitude_qualifies_never_reopens_the_filter():
    """The radar's velocity 240 m/s off, consistently, while its altitude holds its range
    (not the ground: the falling heatshield) for far more than max_rejections cycles: the
    velocity stays rejected and the navigation untouched (reopening on it moved a Monte
    Carlo case's velocity by 245 m/s, and it never separated); then the ground, with the
    true velocity: qualified, and the velocity taken."""
    nav, r, v, q = _hanging()
    nav.p = replace(nav.p, gm=0.0)
    v_rel = np.array([-60.0, 0.0, 0.0])  # ground-relative, MCI (the vehicle hangs still)
    to_ant = P.C_body_ant.T @ dcm(q).T

    def vel(off):
        return to_ant @ (v_rel + np.asarray(off, float))

    h0 = np.linalg.norm(r) - P.ground_radius
    k = 0
    for _ in range(P.max_rejections + 40):
        k += 1
        nav.propagate(np.zeros(3), np.zeros(3), k * DT, DT)
        upd = nav.update_radar(_radar(k, 900.0 + 5.0 * k * DT, vel([0.0, 240.0, 0.0])))
        assert not upd.velocity_accepted and not upd.reopened, k
    assert not nav.radar_qualified
    assert np.linalg.norm(nav.v_rel() - v_rel) < 1.0  # not moved by the 240 m/s
    n = P.radar_qualify_cycles
    for i in range(n + 5):
        k += 1
        nav.propagate(np.zeros(3), np.zeros(3), k * DT, DT)
        upd = nav.update_radar(_radar(k, h0 - 60.0 * k * DT - 0.2, vel([0.0, 0.0, 0.0])))
        assert upd.velocity_accepted and not upd.reopened, i
    assert nav.radar_qualified
    assert np.linalg.norm(nav.v_rel() - v_rel) < 0.5


def _apply_as_before(nav: Navigator, H, y, Rm):
    """The measurement update as numpy's wrappers and the rotation module's chain formed
    it before edl_core.linalg and edl_core.rotation.rotated_by (the reference of the next test)."""
    from edl_core.rotation import normalized

    P = nav.P
    S = H @ P @ H.T + Rm
    K = P @ H.T @ np.linalg.inv(S)
    x = K @ y
    IKH = np.eye(9) - K @ H
    P1 = IKH @ P @ IKH.T + K @ Rm @ K.T
    return P1, nav.r + x[0:3], nav.v + x[3:6], normalized(quat_mul(quat_from_rotvec(x[6:9]), nav.q))


@pytest.mark.parametrize("scale", [1.0, 1e-9, 1e-12])  # the last two: the small-angle series
def test_the_measurement_update_is_the_numpy_form_bit_for_bit(scale):
    rng = np.random.default_rng(7)
    for _ in range(200):
        nav = _nav([R0, 0.0, 0.0], [0.0, -50.0, 0.0], q=rng.standard_normal(4))
        A = rng.standard_normal((9, 9))
        nav.P = A @ A.T * scale + np.eye(9) * 1e-3 * scale
        m = int(rng.integers(1, 4))
        H = rng.standard_normal((m, 9))
        y = rng.standard_normal(m) * scale
        Rm = np.eye(m) * rng.uniform(0.1, 10.0) * scale
        want = _apply_as_before(nav, H, y, Rm)
        nav._apply(H, y, Rm, H @ nav.P @ H.T + Rm)
        for got, ref in zip((nav.P, nav.r, nav.v, nav.q), want, strict=True):
            assert got.tobytes() == ref.tobytes()


def test_rotated_by_is_the_rotation_chain_bit_for_bit():
    """edl_core.rotation.rotated_by against normalized(quat_mul(quat_from_rotvec(.), .)):
    large and series-small angles, results with w < 0 turned to w >= 0."""
    from edl_core.rotation import normalized, rotated_by

    rng = np.random.default_rng(3)
    flipped = 0
    for scale in (3.0, 1e-3, 1e-9, 0.0):
        for _ in range(500):
            phi = rng.standard_normal(3) * scale
            q = normalized(rng.standard_normal(4))
            want = normalized(quat_mul(quat_from_rotvec(phi), q))
            got = rotated_by(phi, q)
            assert got.tobytes() == want.tobytes()
            flipped += float(quat_mul(quat_from_rotvec(phi), q)[3]) < 0.0
    assert flipped > 0  # the sign branch was taken
