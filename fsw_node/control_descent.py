"""Terminal-descent control with the 12 pulse-modulated descent engines.

Phases (chosen by the sequencer, passed in each cycle):
- ``separated``: free fall after lander separation, engines off;
- ``powered_descent``: a tip-up for `tip_up_duration` (thrust axis tilted `tip_up_tilt`
  from the vertical, pushing against the horizontal drift: away from the backshell,
  which keeps drifting, and cancelling the drift; low throttle), then a gravity turn:
  thrust against the ground-relative velocity, its magnitude tracking the speed profile
  V_ref(h)^2 = V_gate^2 + 2 a_ref (h - h_gate), a_ref planned once at the start of the
  turn from the speed and height then (bounded), so the turn reaches the gate speed at
  the gate altitude;
- ``constant_velocity``: hold `gate_speed` down, null the horizontal velocity; thrust
  axis within `max_constant_velocity_tilt` of the vertical;
- ``landed``: everything off.

Thrust magnitude from the acceleration needed, m (g_local - a_cmd), divided by a thrust
efficiency estimated from the sensed specific force (engine thrust and mass errors alike
would otherwise leave a speed error of about their size over the gain): gravity turn
a_T = s (g + a_ref V / V_ref) + k_V (V - V_ref) with s = descent rate / speed, projected
on the actual thrust axis (cos of the pointing error); constant velocity m (g + a_z) /
cos(tilt of the thrust axis). Attitude (pitch/yaw): rate-limited PD on the pointing
error, torque = J alpha + w x J w, realised by differential duty (pseudo-inverse of the
engines' pitch/yaw moment matrix: zero-sum over the engines, so it does not change the
total thrust); when saturated, attitude has priority over throttle. Roll: the canted
engines have no roll authority (forces lie in planes through the x axis), so roll is
left free; the RCS roll pairs (still on the lander) damp roll rates above a deadband,
returned as ``diag["rcs_on_time"]`` for the caller to put into Command.rcs_on_time.

Frames: body (structural, +x toward the ground; the engines push along -x), local ENU;
`nav.altitude` is the navigated height of the vehicle above ground [m].
"""

from __future__ import annotations

import math

import numpy as np

from edl_core.names import FswPhase
from edl_core.params import inertia_tensor
from edl_core.rotation import cross, norm

from . import descent_kernel as dk
from .control_model import (
    axis_groups,
    body_dcm,
    engine_set,
    enu_in_body,
    gravity_magnitude,
    pointing_error,
    rcs_on_times,
    rcs_set,
)
from .nav_state import NavState

PHASES = (FswPhase.SEPARATED, FswPhase.POWERED_DESCENT, FswPhase.CONSTANT_VELOCITY, FswPhase.LANDED)
UP = np.array([0.0, 0.0, 1.0])


def allocate_engines(
    u_req: float, moment_yz: np.ndarray, P: np.ndarray, max_duty: float
) -> tuple[np.ndarray, dict]:
    """Duties d = u 1 + s P m: `u_req` the common duty for the thrust, `moment_yz` [N m]
    the pitch/yaw moment, P [n, 2] the pseudo-inverse of the moment matrix.

    Attitude first: the differential part is scaled down (s < 1) only if its spread
    alone exceeds `max_duty`; the common duty u is then moved as little as possible into
    [-min(dP), max_duty - max(dP)], so no engine leaves 0..max_duty."""
    delta = P @ np.asarray(moment_yz, float)
    span = float(delta.max() - delta.min())
    scale = 1.0 if span <= max_duty else max_duty / span
    delta = delta * scale
    u = min(max(u_req, -float(delta.min())), max_duty - float(delta.max()))
    duty = np.clip(u + delta, 0.0, max_duty)
    return duty, {"moment_scale": scale, "throttle": u, "throttle_limited": abs(u - u_req) > 1e-9}


def limit_tilt(vec_enu: np.ndarray, max_tilt: float) -> np.ndarray:
    """Unit vector along `vec_enu` with its angle from the local up limited to max_tilt."""
    v = np.asarray(vec_enu, float)
    h = norm(v[:2])
    tilt = math.atan2(h, v[2])
    if tilt <= max_tilt:
        return v / norm(v)
    hd = v[:2] / h
    return np.array([hd[0] * math.sin(max_tilt), hd[1] * math.sin(max_tilt), math.cos(max_tilt)])


class DescentControl:
    """Engine duties for terminal descent; ``update(nav, phase, dt)`` each cycle."""

    def __init__(self, params: dict):
        dc, lan = params["descent_control"], params["vehicle"]["lander"]
        eng = engine_set(params["engines"])
        self.B = eng.wrench_matrix(lan["cg_station"])  # [6, 12] per unit duty
        self.P = np.linalg.pinv(self.B[4:6])
        self.n = eng.n
        self.axial_per_duty = float(-self.B[0].sum())  # [N] along -x, all at duty 1
        self.max_duty = float(params["engines"]["max_duty"])
        pl = params["planet"]
        self.flow_per_duty = eng.thrust / (params["engines"]["isp"] * pl["standard_gravity"])
        self.gm = float(pl["gm"])
        self.m_sep = float(lan["mass_at_separation"])
        self.J_sep = inertia_tensor(lan["moments"], lan["products"])
        rcs = rcs_set(params["rcs"])
        self.n_rcs = rcs.n
        self.rcs_groups = axis_groups(
            rcs.wrench_matrix(lan["cg_station"])[3:], params["rcs"]["group_purity"]
        )
        self.min_on = float(params["rcs"]["min_on_time"])
        wn, zeta = dc["attitude_frequency"], dc["attitude_damping"]
        self.kp, self.kd = wn * wn, 2.0 * zeta * wn
        self.p = dict(dc)  # SI (angles in rad) from the loader
        self.phase: str | None = None
        self.t_phase = 0.0
        self.burned = 0.0  # [kg] propellant used by the commanded duties (own estimate)
        # what outlives a cycle, as the compiled cycle reads and writes it (descent_kernel):
        # the tip-up's push direction and the planned deceleration (each with its "set"
        # flag: None until then), the thrust efficiency estimate (sensed / modelled axial
        # acceleration) and the modelled axial thrust [N] of the last cycle's duties
        self._st = np.zeros(dk.N_ST)
        self._st[dk.ST_ETA] = 1.0
        self._par = self._kernel_params()
        self._neg_b0 = np.ascontiguousarray(-self.B[0])
        self._P = np.ascontiguousarray(self.P, dtype=float)
        self._out = np.zeros(dk.N_OUT)

    def _kernel_params(self) -> np.ndarray:
        """descent_kernel's parameter vector: the file's values, and those the numpy form
        derives with Python's math in each cycle (the same values)."""
        p, par = self.p, np.zeros(dk.N_PAR)
        par[dk.P_KP_OVER_KD], par[dk.P_KD] = self.kp / self.kd, self.kd
        par[dk.P_MAX_SLEW] = p["max_slew_rate"]
        par[dk.P_HGAIN], par[dk.P_VGAIN] = p["horizontal_gain"], p["vertical_gain"]
        par[dk.P_GATE_SPEED], par[dk.P_GATE_ALT] = p["gate_speed"], p["gate_altitude"]
        par[dk.P_TAN_CV_TILT] = math.tan(p["max_constant_velocity_tilt"])
        par[dk.P_MIN_DEC], par[dk.P_MAX_DEC] = p["min_deceleration"], p["max_deceleration"]
        par[dk.P_SPEED_GAIN], par[dk.P_MIN_DIR_SPEED] = p["speed_gain"], p["min_direction_speed"]
        gt = p["max_gravity_turn_tilt"]
        par[dk.P_GT_TILT], par[dk.P_SIN_GT_TILT], par[dk.P_COS_GT_TILT] = (
            gt,
            math.sin(gt),
            math.cos(gt),
        )
        par[dk.P_TIP_MIN_HSPEED] = p["tip_up_min_horizontal_speed"]
        par[dk.P_SIN_TIP] = math.sin(p["tip_up_tilt"])
        par[dk.P_COS_TIP] = math.cos(p["tip_up_tilt"])
        par[dk.P_TIP_THROTTLE] = p["tip_up_throttle"]
        par[dk.P_TE_MIN_FRACTION] = p["thrust_estimate_min_fraction"]
        par[dk.P_AXIAL_PER_DUTY] = self.axial_per_duty
        par[dk.P_TE_MIN], par[dk.P_TE_MAX] = p["thrust_estimate_min"], p["thrust_estimate_max"]
        par[dk.P_TE_TC] = p["thrust_estimate_time_constant"]
        par[dk.P_MIN_COS_TILT], par[dk.P_MAX_DUTY] = p["min_cos_tilt"], self.max_duty
        par[dk.P_GM] = self.gm
        return par

    @property
    def eta(self) -> float:
        """Thrust efficiency estimate: sensed / modelled axial acceleration."""
        return float(self._st[dk.ST_ETA])

    @eta.setter
    def eta(self, value: float) -> None:
        self._st[dk.ST_ETA] = value

    @property
    def a_ref(self) -> float | None:
        """[m/s^2] the gravity turn's planned deceleration (None until planned)."""
        return float(self._st[dk.ST_A_REF]) if self._st[dk.ST_A_REF_SET] else None

    @property
    def push_enu(self) -> np.ndarray | None:
        """The tip-up's horizontal push direction (unit, east and north; None until set)."""
        st = self._st
        return st[[dk.ST_PUSH_E, dk.ST_PUSH_N]].copy() if st[dk.ST_PUSH_SET] else None

    @a_ref.setter
    def a_ref(self, value: float | None) -> None:
        self._st[dk.ST_A_REF_SET] = value is not None
        self._st[dk.ST_A_REF] = 0.0 if value is None else value

    @push_enu.setter
    def push_enu(self, value: np.ndarray | None) -> None:
        self._st[dk.ST_PUSH_SET] = value is not None
        if value is not None:
            self._st[dk.ST_PUSH_E], self._st[dk.ST_PUSH_N] = value[0], value[1]

    @property
    def _axial_prev(self) -> float:
        return float(self._st[dk.ST_AXIAL_PREV])

    @_axial_prev.setter
    def _axial_prev(self, value: float) -> None:
        self._st[dk.ST_AXIAL_PREV] = value

    # ------------------------------------------------------------------ guidance
    def gate_reached(self, nav: NavState) -> bool:
        """The constant-velocity gate: navigated altitude at or below `gate_altitude`."""
        return bool(nav.altitude <= self.p["gate_altitude"])

    def _tip_up(self, nav: NavState, E: np.ndarray) -> tuple[np.ndarray, float]:
        """Thrust direction (ENU) and common duty of the tip-up."""
        if self.push_enu is None:
            vh = np.asarray(nav.v_enu[:2], float)
            if norm(vh) > self.p["tip_up_min_horizontal_speed"]:
                push = -vh
            else:  # no drift: tilt further the way the thrust axis already leans
                push = (E.T @ np.array([-1.0, 0.0, 0.0]))[:2]
                if norm(push) < 1e-6:
                    push = np.array([1.0, 0.0])
            self.push_enu = push / norm(push)
        a = self.p["tip_up_tilt"]
        t_des = np.array([*(self.push_enu * math.sin(a)), math.cos(a)])
        return t_des, self.p["tip_up_throttle"]

    def _gravity_turn(self, nav: NavState, g: float) -> tuple[np.ndarray, float, dict]:
        """Thrust direction (ENU) and thrust acceleration [m/s^2] along it."""
        p = self.p
        v = np.asarray(nav.v_enu, float)
        V, h = float(norm(v)), float(nav.altitude)
        hg, vg = p["gate_altitude"], p["gate_speed"]
        if self.a_ref is None:  # planned once; at or below the gate: the hardest allowed
            a = (V * V - vg * vg) / (2.0 * (h - hg)) if h > hg else math.inf
            self.a_ref = float(np.clip(a, p["min_deceleration"], p["max_deceleration"]))
        above = h > hg
        v_ref = math.sqrt(vg * vg + 2.0 * self.a_ref * max(h - hg, 0.0))
        s = max(-v[2], 0.0) / V if V > 0.0 else 0.0
        ff = self.a_ref * V / v_ref if above else 0.0
        a_t = s * (g + ff) + p["speed_gain"] * (V - v_ref)
        if V > p["min_direction_speed"]:
            t_des = limit_tilt(-v, p["max_gravity_turn_tilt"])
        else:
            t_des = UP.copy()
        return t_des, a_t, {"v_ref": v_ref, "a_ref": self.a_ref}

    def _constant_velocity(self, nav: NavState, g: float) -> tuple[np.ndarray, float]:
        """Thrust direction (ENU) and the vertical thrust acceleration [m/s^2] needed."""
        p = self.p
        v = np.asarray(nav.v_enu, float)
        a_h = -p["horizontal_gain"] * v[:2]
        vert = max(g + p["vertical_gain"] * (-p["gate_speed"] - v[2]), 0.0)
        h_max = vert * math.tan(p["max_constant_velocity_tilt"])
        nh = float(norm(a_h))
        if nh > h_max:
            a_h = a_h * (h_max / nh)
        vec = np.array([a_h[0], a_h[1], vert])
        t_des = vec / norm(vec) if vert > 0 else UP.copy()
        return t_des, vert

    # ------------------------------------------------------------------ attitude
    def _attitude(
        self, t_des_b: np.ndarray, w: np.ndarray, J: np.ndarray
    ) -> tuple[np.ndarray, float]:
        """Pitch/yaw moment [N m] turning the thrust axis (-x) onto t_des_b, and the
        pointing error [rad]."""
        phi = pointing_error(-t_des_b)
        w_cmd = (self.kp / self.kd) * phi
        nw = float(norm(w_cmd))
        if nw > self.p["max_slew_rate"]:
            w_cmd *= self.p["max_slew_rate"] / nw
        alpha = self.kd * (w_cmd - w)
        alpha[0] = 0.0  # roll left free
        torque = J @ alpha + cross(w, J @ w)
        return torque[1:3], float(norm(phi))

    def _roll_damping(self, w: np.ndarray, J: np.ndarray, dt: float) -> np.ndarray:
        """RCS on-times [s] nulling the roll rate when it exceeds the deadband."""
        if abs(w[0]) <= self.p["roll_rate_deadband"]:
            return np.zeros(self.n_rcs)
        return rcs_on_times(
            np.array([-J[0, 0] * w[0], 0.0, 0.0]), self.rcs_groups, self.n_rcs, dt, self.min_on
        )

    def _estimate_thrust(self, nav: NavState, m: float, dt: float) -> None:
        """Update the thrust efficiency from the sensed specific force along -x over the
        last cycle against the thrust its duties should have given (first-order filter).
        It absorbs engine thrust and mass errors alike (f = T / m)."""
        p = self.p
        f = np.asarray(nav.f_body, float)
        enough = self._axial_prev >= p["thrust_estimate_min_fraction"] * self.axial_per_duty
        if not enough or not np.all(np.isfinite(f)):
            return
        ratio = -f[0] * m / self._axial_prev
        meas = float(np.clip(ratio, p["thrust_estimate_min"], p["thrust_estimate_max"]))
        self.eta += min(dt / p["thrust_estimate_time_constant"], 1.0) * (meas - self.eta)

    # ------------------------------------------------------------------ cycle
    def update(self, nav: NavState, phase: str, dt: float) -> tuple[list[float], dict]:
        """One cycle: 12 engine duties (0..max_duty) and a diagnostics dict. The powered
        and constant-velocity laws run as one compiled call (descent_kernel.descent_cycle:
        the numpy form's operations, in its order); `update_numpy` is that form."""
        if phase not in PHASES:
            raise ValueError(f"unknown descent phase {phase!r} (known: {PHASES})")
        if phase != self.phase:
            self.phase, self.t_phase = phase, float(nav.t)
            self._st[[dk.ST_A_REF, dk.ST_A_REF_SET, dk.ST_PUSH_SET]] = 0.0  # a_ref, push_enu: None
        m = float(nav.mass) if math.isfinite(nav.mass) else self.m_sep - self.burned
        J = self.J_sep * (m / self.m_sep)  # propellant spread like the dry mass (E)
        w = _f64(nav.w_body)
        duty = np.zeros(self.n)
        rcs = np.zeros(self.n_rcs)
        diag: dict = {"phase": phase, "mode": phase, "mass": m}
        if phase in (FswPhase.POWERED_DESCENT, FswPhase.CONSTANT_VELOCITY):
            cv = phase == FswPhase.CONSTANT_VELOCITY
            tip = not cv and nav.t - self.t_phase < self.p["tip_up_duration"] - 1e-9
            o = self._out
            law = dk.descent_cycle(
                cv, tip, _f64(nav.q_body_mci), _f64(nav.r_mci), _f64(nav.up_body),
                _f64(nav.v_enu), float(nav.altitude), _f64(nav.f_body), w, m, J, dt,
                self._P, self._neg_b0, self._par, self._st, duty, o,
            )  # fmt: skip
            o = o.tolist()
            diag["mode"] = _LAW_MODE[law]
            if law == dk.LAW_GRAVITY_TURN:
                diag.update(v_ref=o[dk.O_V_REF], a_ref=o[dk.O_A_REF])
            diag.update(
                moment_scale=o[dk.O_MOMENT_SCALE],
                throttle=o[dk.O_THROTTLE],
                throttle_limited=o[dk.O_THROTTLE_LIMITED] != 0.0,
                thrust_request=o[dk.O_THRUST_REQUEST],
                moment_request=np.array(o[dk.O_MOMENT_Y : dk.O_MOMENT_Z + 1]),
                thrust_efficiency=o[dk.O_ETA],
                thrust_direction_enu=np.array(o[dk.O_DIR_E : dk.O_DIR_U + 1]),
                pointing_error=o[dk.O_POINTING_ERROR],
                tilt=o[dk.O_TILT],
            )
        if phase != "landed":
            rcs = self._roll_damping(w, J, dt)
        axial, total = dk.after_duties(self._neg_b0, duty)
        self._st[dk.ST_AXIAL_PREV] = axial
        self.burned += total * self.flow_per_duty * dt
        diag["rcs_on_time"] = rcs.tolist()
        diag["propellant_used"] = self.burned
        return duty.tolist(), diag

    def update_numpy(self, nav: NavState, phase: str, dt: float) -> tuple[list[float], dict]:
        """update's numpy form: the reference the compiled cycle is held to, bit for bit
        (tests/unit/test_descent_kernel.py). It carries the same state."""
        if phase not in PHASES:
            raise ValueError(f"unknown descent phase {phase!r} (known: {PHASES})")
        if phase != self.phase:
            self.phase, self.t_phase = phase, float(nav.t)
            self.push_enu, self.a_ref = None, None
        m = float(nav.mass) if math.isfinite(nav.mass) else self.m_sep - self.burned
        J = self.J_sep * (m / self.m_sep)  # propellant spread like the dry mass (E)
        w = np.asarray(nav.w_body, float)
        duty = np.zeros(self.n)
        rcs = np.zeros(self.n_rcs)
        diag: dict = {"phase": phase, "mode": phase, "mass": m}
        if phase in (FswPhase.POWERED_DESCENT, FswPhase.CONSTANT_VELOCITY):
            R = body_dcm(nav.q_body_mci)
            E = enu_in_body(np.asarray(nav.r_mci, float), R, nav.up_body)
            g = gravity_magnitude(np.asarray(nav.r_mci, float), self.gm)
            t_enu, rule, val = None, "", 0.0
            if phase == FswPhase.CONSTANT_VELOCITY:
                t_enu, val = self._constant_velocity(nav, g)
                rule, diag["mode"] = "vertical", "constant_velocity"
            elif nav.t - self.t_phase < self.p["tip_up_duration"] - 1e-9:
                t_enu, val = self._tip_up(nav, E)
                rule, diag["mode"] = "duty", "tip_up"
            else:
                t_enu, val, extra = self._gravity_turn(nav, g)
                rule, diag["mode"] = "along", "gravity_turn"
                diag.update(extra)
            t_b = E @ t_enu
            cos_err = -float(t_b[0])  # thrust axis (-x) against the desired direction
            cos_tilt = -float(E[0, 2])  # thrust axis against the local up
            self._estimate_thrust(nav, m, dt)
            full = self.axial_per_duty * self.eta  # [N] expected thrust at duty 1
            if rule == "duty":
                u_req = val
            elif rule == "along":
                u_req = m * val * max(cos_err, 0.0) / full
            else:
                u_req = m * val / max(cos_tilt, self.p["min_cos_tilt"]) / full
            moment, err = self._attitude(t_b, w, J)
            duty, info = allocate_engines(u_req, moment, self.P, self.max_duty)
            diag.update(
                info,
                thrust_request=u_req * full,
                moment_request=moment,
                thrust_efficiency=self.eta,
                thrust_direction_enu=t_enu,
                pointing_error=err,
                tilt=math.acos(np.clip(cos_tilt, -1.0, 1.0)),
            )
        if phase != "landed":
            rcs = self._roll_damping(w, J, dt)
        self._axial_prev = float(-self.B[0] @ duty)
        self.burned += float(duty.sum()) * self.flow_per_duty * dt
        diag["rcs_on_time"] = [float(x) for x in rcs]
        diag["propellant_used"] = self.burned
        return [float(x) for x in duty], diag


_LAW_MODE = {
    dk.LAW_CONSTANT_VELOCITY: "constant_velocity",
    dk.LAW_TIP_UP: "tip_up",
    dk.LAW_GRAVITY_TURN: "gravity_turn",
}


def _f64(a) -> np.ndarray:
    """A contiguous float64 vector (as given when it already is one)."""
    if type(a) is np.ndarray and a.dtype == np.float64 and a.flags.c_contiguous:
        return a
    return np.ascontiguousarray(a, dtype=float)
