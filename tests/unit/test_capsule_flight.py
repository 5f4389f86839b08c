"""A short flight of the rigid entry capsule, J2 and wind on, integrated by the project's
RK4 and, independently, by scipy's solve_ivp on a right-hand side written here from the
equations, with the numbers read here from the same YAML files with plain `yaml` (see
test_config_model.py for the packed model itself)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from _config_files import (
    composite,
    ground_radius,
    raw,
    scenario_copy,
    scenario_files,
    si,
    table,
)
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from edl_bench.cores import make_sim
from edl_bench.scenario import load_scenario

# ------------------------------------------------------------------ a short flight
FLIGHT_S = 3.0  # [s] of flight compared
# Where the capsule flies: near the parachute deploy (Mach ~1.9, ~9 km above the ground),
# in the TKE wind profile (10-20 m/s at that height), 5 deg off the air-relative velocity,
# turning; the model arrays are the rig's, only the state is placed by hand.
START_AGL = 9000.0  # [m]
START_SPEED = 430.0  # [m/s] ground-relative
START_GAMMA = math.radians(-25.0)  # flight-path angle
START_HEADING = math.radians(20.0)  # from north toward east
START_OFFSET = math.radians(5.0)  # body x from the air-relative velocity
START_RATES = np.array([0.05, 0.12, -0.08])  # [rad/s] body frame


def _bilinear(x: float, y: float, xs: np.ndarray, ys: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Bilinear interpolation of z[i, j, :] on the grid (xs, ys), inputs clamped to it."""
    x = min(max(x, xs[0]), xs[-1])
    y = min(max(y, ys[0]), ys[-1])
    i = min(int(np.searchsorted(xs, x, side="right")) - 1, len(xs) - 2)
    j = min(int(np.searchsorted(ys, y, side="right")) - 1, len(ys) - 2)
    u = (x - xs[i]) / (xs[i + 1] - xs[i])
    s = (y - ys[j]) / (ys[j + 1] - ys[j])
    return (
        (1 - u) * (1 - s) * z[i, j]
        + (1 - u) * s * z[i, j + 1]
        + u * (1 - s) * z[i + 1, j]
        + u * s * z[i + 1, j + 1]
    )


class CapsuleEquations:
    """The rigid entry capsule's equations of motion, from the YAML files alone (MCI, SI):
    - gravity: the gradient of U = GM/r (1 - J2 (Re/r)^2 (3 sin^2(lat) - 1) / 2), by
      complex-step differentiation (exact to rounding, no formula shared with the model);
    - air: log-linear density and linear temperature between the profile's knots, speed of
      sound sqrt(gamma R T), at the height above the datum ellipsoid along the radius;
    - wind: the profile's east/north at the height above the ground sphere, in the local
      east/north at the capsule; the air co-rotates with Mars;
    - aerodynamics: CA, CN, Cm (from CD, CL) bilinear in Mach and total angle of attack;
      axial force -qS CA along body x, normal force qS CN against the air velocity's
      lateral component, moment qSL Cm about u x e_x (positive Cm raises the angle of
      attack) at the reference station, pitch damping qSL (L / 2V) Cmq on the transverse
      rates; moved to the CG;
    - rotation: Euler's equations about the CG, dq/dt = q (x) (w, 0) / 2, scalar last."""

    def __init__(self, files: dict[str, Path], j2=True, wind=True, damping=True):
        mars, site = raw(files["mars"]), raw(files["site"])
        veh, aero = raw(files["vehicle"]), raw(files["aero"])
        self.gm, self.re = si(mars["gm"]), si(mars["equatorial_radius"])
        self.j2 = si(mars["j2"]) if j2 else 0.0
        self.rp = si(mars["polar_radius"])
        self.omega = np.array([0.0, 0.0, si(mars["rotation_rate"])])
        self.gR = si(mars["gamma"]) * si(mars["gas_constant"])
        self.r_ground = ground_radius(mars, site)
        prof = table(raw(files["atmosphere"])["profile"])
        self.atm_h, self.atm_T = prof["altitude"], prof["temperature"]
        self.atm_lr = np.log(prof["density"] * si(raw(files["atmosphere"])["density_scale"]))
        w = table(raw(files["winds"])["profile"])
        k = si(raw(files["winds"])["speed_scale"])
        self.w_h, self.w_e, self.w_n = w["altitude_agl"], k * w["east"], k * w["north"]
        self.wind = wind
        parts = ("heatshield", "backshell", "lander", "parachute_pack")
        self.m, cg, self.J = composite(veh, parts)
        self.Jinv = np.linalg.inv(self.J)
        c = aero["capsule"]
        t = table(c["table"])
        a_lo = si(c["alphas"])
        hi = table(c["high_alpha"])
        self.mach = t["mach"]
        self.alpha = np.concatenate([a_lo, hi["alpha"]])
        coef = np.zeros((len(self.mach), len(self.alpha), 3))
        for j, n in enumerate(("0", "2", "4", "6", "11", "16")):
            cd = t[f"cd{n}"]
            cl = t[f"cl{n}"] if n != "0" else 0.0
            a = a_lo[j]
            coef[:, j, 0] = cd * np.cos(a) - cl * np.sin(a)
            coef[:, j, 1] = cd * np.sin(a) + cl * np.cos(a)
            coef[:, j, 2] = t[f"cm{n}"] if n != "0" else 0.0
        for j in range(len(hi["alpha"])):
            coef[:, 6 + j] = [hi["ca"][j], hi["cn"][j], hi["cm"][j]]
        self.coef = coef
        pd = table(c["pitch_damping"])
        self.pd_mach, self.pd_cmq = pd["mach"], pd["cmq"] * (1.0 if damping else 0.0)
        self.D = si(c["reference_diameter"])
        self.S = math.pi * self.D**2 / 4.0
        self.ref_from_cg = np.array([si(c["moment_reference_station"]), 0.0, 0.0]) - cg

    def potential(self, r):
        rr = np.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
        s2 = (r[2] / rr) ** 2
        return self.gm / rr * (1.0 - self.j2 * (self.re / rr) ** 2 * (3.0 * s2 - 1.0) / 2.0)

    def gravity(self, r: np.ndarray) -> np.ndarray:
        h = 1e-20 * np.linalg.norm(r)
        return np.array([self.potential(r + 1j * h * e).imag / h for e in np.eye(3)])

    def rhs(self, t: float, s: np.ndarray) -> np.ndarray:
        r, v, q, w = s[0:3], s[3:6], s[6:10], s[10:13]
        R = Rotation.from_quat(q).as_matrix()  # body -> MCI
        rn = np.linalg.norm(r)
        up = r / rn
        lat = math.asin(up[2])
        datum = self.re * self.rp / math.hypot(self.rp * math.cos(lat), self.re * math.sin(lat))
        h = rn - datum
        rho = math.exp(np.interp(h, self.atm_h, self.atm_lr))
        a = math.sqrt(self.gR * np.interp(h, self.atm_h, self.atm_T))
        v_air = v - np.cross(self.omega, r)
        if self.wind:
            east = np.cross([0.0, 0.0, 1.0], up)
            east /= np.linalg.norm(east)
            north = np.cross(up, east)
            agl = rn - self.r_ground
            v_air = v_air - np.interp(agl, self.w_h, self.w_e) * east
            v_air = v_air - np.interp(agl, self.w_h, self.w_n) * north
        u = R.T @ v_air
        V = np.linalg.norm(u)
        lat_u = math.hypot(u[1], u[2])
        alpha = math.atan2(lat_u, u[0])
        mach = V / a
        ca, cn, cm = _bilinear(mach, alpha, self.mach, self.alpha, self.coef)
        cmq = np.interp(mach, self.pd_mach, self.pd_cmq)
        qS = 0.5 * rho * V * V * self.S
        n_lat = np.array([0.0, u[1], u[2]]) / lat_u
        F = -qS * (ca * np.array([1.0, 0.0, 0.0]) + cn * n_lat)
        axis = np.cross(u, [1.0, 0.0, 0.0])
        M_ref = qS * self.D * cm * axis / np.linalg.norm(axis)
        M_ref += qS * self.D * self.D / (2.0 * V) * cmq * np.array([0.0, w[1], w[2]])
        M = M_ref + np.cross(self.ref_from_cg, F)
        wdot = self.Jinv @ (M - np.cross(w, self.J @ w))
        qx, qy, qz, qw = q
        qdot = 0.5 * np.array(
            [
                qw * w[0] + qy * w[2] - qz * w[1],
                qw * w[1] + qz * w[0] - qx * w[2],
                qw * w[2] + qx * w[1] - qy * w[0],
                -(qx * w[0] + qy * w[1] + qz * w[2]),
            ]
        )
        return np.concatenate([v, self.gravity(r) + R @ F / self.m, qdot, wdot])


def start_state(eq: CapsuleEquations, files: dict[str, Path]) -> np.ndarray:
    """The capsule above the site at t = 0 (MCI = Mars-fixed then)."""
    site = raw(files["site"])
    lat, lon = si(site["latitude"]), si(site["longitude"])
    up = np.array([math.cos(lat) * math.cos(lon), math.cos(lat) * math.sin(lon), math.sin(lat)])
    east = np.array([-math.sin(lon), math.cos(lon), 0.0])
    north = np.cross(up, east)
    r = (eq.r_ground + START_AGL) * up
    horiz = math.cos(START_HEADING) * north + math.sin(START_HEADING) * east
    v_ground = START_SPEED * (math.cos(START_GAMMA) * horiz + math.sin(START_GAMMA) * up)
    v = v_ground + np.cross(eq.omega, r)
    # body x off the ground-relative velocity by START_OFFSET, in the vertical plane
    d = v_ground / np.linalg.norm(v_ground)
    p = np.cross(np.cross(d, up), d)
    p /= np.linalg.norm(p)
    x = math.cos(START_OFFSET) * d + math.sin(START_OFFSET) * p
    y = np.cross(up, x)
    y /= np.linalg.norm(y)
    z = np.cross(x, y)
    q = Rotation.from_matrix(np.column_stack([x, y, z])).as_quat()  # scalar last
    return np.concatenate([r, v, q, START_RATES])


def _attitude_error(q1: np.ndarray, q2: np.ndarray) -> float:
    """[rad] angle of the rotation between two attitudes."""
    return (Rotation.from_quat(q1).inv() * Rotation.from_quat(q2)).magnitude()


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    """The same start flown by TruthSim (the rig's model, TKE winds) and by solve_ivp."""
    tmp = tmp_path_factory.mktemp("flight")
    path = scenario_copy(tmp, "nominal", winds="winds/tke.yaml")
    sim = make_sim(load_scenario(path), 0)
    files = scenario_files(path)
    eq = CapsuleEquations(files)
    s0 = start_state(eq, files)
    sim.y[:13] = s0
    n = round(FLIGHT_S / sim.dt)
    t = sim.dt * np.arange(1, n + 1)
    truth = []
    for _ in range(n):
        sim.advance()
        truth.append(sim.y[:13].copy())
    assert sim.train.names == ["capsule"] and not sim.finished

    def ref(eqs, rtol=1e-10):
        """solve_ivp of `eqs`; atol per state: position, velocity, quaternion, rates."""
        atol = np.r_[[1e-6] * 3, [1e-9] * 3, [1e-12] * 7] * (rtol / 1e-10)
        sol = solve_ivp(eqs.rhs, (0.0, t[-1]), s0, "DOP853", t_eval=t, rtol=rtol, atol=atol)
        assert sol.success, sol.message
        return sol.y.T

    return {
        "truth": np.array(truth),
        "ref": ref(eq),
        # the flights without J2, wind or pitch damping only need to show how far they go
        "ref_no_j2": ref(CapsuleEquations(files, j2=False), rtol=1e-8),
        "ref_no_wind": ref(CapsuleEquations(files, wind=False), rtol=1e-8),
        "ref_no_damping": ref(CapsuleEquations(files, damping=False), rtol=1e-8),
        "eq": eq,
        "t": t,
    }


# Tolerances of the RK4 flight against solve_ivp (DOP853, rtol 1e-10: its own error is
# below 1e-7 m here, against rtol 1e-12). The truth steps h = 5 ms (20 Hz cycle, 10
# substeps); RK4's error, O(h^4) on smooth stretches and O(h^2) times the jump in slope at
# the kinks of the tables (the wind's 10 m knots, the aero table's Mach and alpha lines),
# stays below 3e-7 m: the difference does not change when the truth steps anywhere from
# 1.25 to 10 ms. What is left is a modelling difference: the truth tabulates the speed of
# sound on its 500 m grid and interpolates it linearly; here it is sqrt(gamma R T) with T
# linear between the 1 km knots (they differ by < 5e-4 m/s, 2e-6 in Mach). Measured over
# the 3 s: 3e-6 m, 2e-6 m/s, 3e-7 rad, 8e-7 rad/s. The tolerances are ten times that; J2,
# the wind and the pitch damping each move the flight far more (the next test).
POS_TOL = 3e-5  # [m] (the capsule flies ~1.3 km)
VEL_TOL = 3e-5  # [m/s]
ATT_TOL = 3e-6  # [rad]
RATE_TOL = 1e-5  # [rad/s]


def test_a_short_capsule_flight_matches_an_independent_integration(flight):
    truth, ref = flight["truth"], flight["ref"]
    dr = np.linalg.norm(truth[:, 0:3] - ref[:, 0:3], axis=1)
    dv = np.linalg.norm(truth[:, 3:6] - ref[:, 3:6], axis=1)
    da = np.array([_attitude_error(a[6:10], b[6:10]) for a, b in zip(truth, ref, strict=True)])
    dw = np.linalg.norm(truth[:, 10:13] - ref[:, 10:13], axis=1)
    print(f"max: {dr.max():.1e} m {dv.max():.1e} m/s {da.max():.1e} rad {dw.max():.1e} rad/s")
    assert dr.max() < POS_TOL and dv.max() < VEL_TOL
    assert da.max() < ATT_TOL and dw.max() < RATE_TOL


def test_the_flight_is_where_the_physics_is_and_the_tolerances_can_see_it(flight):
    """The comparison would fail without J2, the wind or the pitch damping: each changes
    the flight by far more than the tolerances; and the capsule flies in the air it was
    placed in (supersonic, decelerating, in the wind)."""
    ref, eq = flight["ref"], flight["eq"]
    j2 = np.linalg.norm(ref[-1, 0:3] - flight["ref_no_j2"][-1, 0:3])
    wind = np.linalg.norm(ref[-1, 3:6] - flight["ref_no_wind"][-1, 3:6])
    damp = np.abs(ref[:, 10:13] - flight["ref_no_damping"][:, 10:13]).max()
    print(f"J2 moves the capsule {j2:.3f} m, the wind changes its velocity {wind:.3f} m/s, "
          f"the pitch damping its rates {damp:.2e} rad/s")  # fmt: skip
    assert j2 > 100 * POS_TOL and wind > 100 * VEL_TOL and damp > 10 * RATE_TOL
    s = eq.rhs(0.0, ref[0])
    assert np.linalg.norm(s[3:6] - eq.gravity(ref[0, 0:3])) > 5.0  # [m/s^2] aero deceleration
