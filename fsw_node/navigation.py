"""Onboard navigation: strapdown propagation from the uplinked E-10 min state, corrected by
the landing radar through an error-state Kalman filter once the radar is valid.

What the state describes: the IMU's mounting point (the point the accelerometers sense);
position and velocity in MCI [m, m/s], attitude q_body_mci (body -> MCI, scalar last),
body = structural frame (IMU axes rotated by the FSW's mount model).

Strapdown, per IMU interval dt (delta-angle dth, delta-v dv, body axes):
- attitude: q <- q (x) exp(dth + dth_prev x dth / 12)   (coning-corrected rotation vector);
- velocity: v <- v + R(q0) (dv + dth x dv / 2) + g(r_mid) dt   (rotation compensation;
  onboard gravity: point mass + J2, the FSW's own constants);
- position: trapezoid, r <- r + (v0 + v1) dt / 2.
A missing or rejected IMU interval is dead-reckoned (reported by the caller as a fault):
the last good specific force held, the last good rate for the first `dr_rate_span` of the
gap and zero after it (the attitude then held: on the parachute the mean rate is near
zero, an old rate extrapolated for seconds is not). The covariance grows as for an unknown
constant error of those held values over the gap T (sigma_a on the specific force,
sigma_w on the rate): P_vv += sa^2 T^2 and P_psi += sw^2 T^2, added step by step as the
growth since the gap's previous step; the propagation carries them on into position, and
the attitude's into velocity through [f x] psi.

Filter: 9 error states x = [dr, dv, psi] (MCI; true = nav + error, and the attitude error
psi rotates the nav frame onto the truth: R_true = (I + [psi x]) R_nav). Propagation
Phi = I + F dt with dr' = dv, dv' = G dr - [f x] psi (G the gravity gradient, f the
sensed specific force in MCI), psi' = gyro noise; white accelerometer and gyro noise.
Measurements (sequential, each gated on its normalised innovation):
- radar altitude (antenna height above ground, moved to the IMU point with the mount
  lever arm): y = h - (|r| - R_ground),  H = [u^T, 0, 0]  (u the local up);
- radar velocity (ground-relative, antenna axes, rotated to MCI with the nav attitude,
  lever arm w x d removed): y = v_meas - (v - W x r),  H = [-[W x], I, [v_rel x]].
After each update the estimated errors are fed back into the state and reset to zero.
Gate: a measurement whose normalised innovation exceeds `gate_sigma` is rejected (the
radar locking on the falling heatshield, a wild reading). Before the first accepted
update, `max_rejections` rejections in a row reopen the covariance (the IMU-only error
was larger than the filter believed); after it, never (the radar is the suspect); and the
velocity's only once the radar's altitudes have qualified (it has shown it sees the
ground: before that the suspect is what it sees).
Onboard ground model: a sphere through the landing site at its a-priori elevation below the
datum ellipsoid; `altitude_above_datum` (the a-priori atmosphere's reference) is the height
above that ellipsoid along the geocentric radius.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from edl_core import linalg
from edl_core.contract import RadarOut
from edl_core.rotation import cross, norm, normalized, rotated_by

from .config import NavParams, Uplink
from .kernels import (
    altitude_measurement,
    cycle_outputs,
    gravity_into,
    imu_interval,
    kalman_apply,
    state_outputs,
    strapdown_step,
    velocity_measurement,
)
from .nav_state import NavState

_I3 = np.eye(3)


def _f64(a) -> np.ndarray:
    """A contiguous float64 array of a (itself when it is one)."""
    if type(a) is np.ndarray and a.dtype == np.float64 and a.flags.c_contiguous:
        return a
    return np.ascontiguousarray(a, dtype=float)


def gravity(r: np.ndarray, gm: float, req: float, j2: float) -> np.ndarray:
    """Gravitational acceleration [m/s^2] at MCI position r [m]: point mass + J2 (the
    FSW's own model, fsw_node.kernels.gravity_into)."""
    g = np.empty(3)
    gravity_into(float(r[0]), float(r[1]), float(r[2]), gm, req, j2, g)
    return g


@dataclass
class RadarUpdate:
    """What one radar cycle did to the filter."""

    altitude_accepted: bool = False
    altitude_rejected: bool = False  # valid, but outside the innovation gate
    velocity_accepted: bool = False
    velocity_rejected: bool = False
    reopened: bool = False  # persistent rejections: covariance reopened, then accepted
    detail: str = ""


_NO_UPDATE = dict(RadarUpdate().__dict__)


def no_update() -> RadarUpdate:
    """RadarUpdate() (nothing done) without the constructor's call."""
    u = object.__new__(RadarUpdate)
    u.__dict__.update(_NO_UPDATE)
    return u


class Navigator:
    def __init__(self, p: NavParams, uplink: Uplink):
        self.p = p
        self.t = uplink.t0
        self.r = uplink.r_mci.copy()
        self.v = uplink.v_mci.copy()
        self.q = normalized(uplink.q_body_mci)
        self.w_body = np.zeros(3)  # [rad/s] last good gyro rate
        self._gap = 0.0  # [s] dead-reckoned since the last IMU interval (dead_reckon)
        self.f_body = np.zeros(3)  # [m/s^2] last good specific force
        self.dth_prev = np.zeros(3)
        self.P = np.diag([p.sigma_r0**2] * 3 + [p.sigma_v0**2] * 3 + [p.sigma_att0**2] * 3)
        self.spin = np.array([0.0, 0.0, p.omega])
        self.lever = p.radar_position - p.imu_position  # [m] IMU -> antenna, body
        self._C = np.ascontiguousarray(p.C_body_imu, dtype=float)  # IMU -> body
        self._C_ant = np.ascontiguousarray(p.C_body_ant, dtype=float)  # antenna -> body
        self.rejections = {"altitude": 0, "velocity": 0}
        self.t_radar: float | None = None  # last accepted radar update
        # radar qualification (update_radar): the consecutive valid altitudes seen before the
        # first accepted one, as (t [s], radar altitude [m], navigated vertical speed [m/s])
        self._qual: list[tuple[float, float, float]] = []
        self.radar_qualified = False
        self._requalify = False  # after a warm restart: no radar until it qualifies again
        self.mass = math.nan
        self._q_dt, self._Q = math.nan, np.zeros((9, 9))
        self._work = np.zeros((9, 9))
        self._out = np.zeros(12)  # kernels.cycle_outputs

    # ------------------------------------------------------------------ propagation
    def propagate(
        self, dth_imu: np.ndarray | None, dv_imu: np.ndarray | None, t_end: float, dt: float
    ) -> None:
        """Advance to t_end. With increments (IMU axes) over the last `dt` of the span, any
        earlier part of the span (a gap) is dead-reckoned first; without them, all of it."""
        C = self._C
        start = t_end - dt if dth_imu is not None else t_end
        if start - self.t > self.p.cycle_tolerance:
            self.dead_reckon(start - self.t)
        if dth_imu is None:
            return
        if dt <= 0.0:
            return
        # as dth, dv = C @ dth_imu, C @ dv_imu; w_body, f_body = dth / dt, dv / dt, then
        # self._step(dth, dv, dt): one compiled call (fsw_node.kernels), numpy's bits
        p = self.p
        self.w_body, self.f_body = w, f = np.empty(3), np.empty(3)
        imu_interval(
            C, _f64(dth_imu), _f64(dv_imu), float(dt), self.q, self.r, self.v, self.dth_prev,
            p.gm, p.req, p.j2, self.P, self._process_noise(dt), self._work, w, f,
        )  # fmt: skip
        self.t = t_end
        self._gap = 0.0

    def dead_reckon(self, span: float) -> None:
        """Cover `span` [s] of a gap without IMU data, one cycle at a time (module doc)."""
        p = self.p
        n = max(1, round(span / p.cycle))
        h = span / n
        for _ in range(n):
            if self._gap + h > p.dr_rate_span + p.cycle_tolerance:
                self.w_body = np.zeros(3)  # the attitude is held from here on
            self._step(self.w_body * h, self.f_body * h, h)
            self._grow(self._gap, self._gap + h)
            self._gap += h
        self.t += span
        self.dth_prev[:] = 0.0

    def _grow(self, t0: float, t1: float) -> None:
        """The covariance's growth from t0 to t1 [s] into a gap (module doc)."""
        a2, w2 = self.p.dr_accel_sigma**2, self.p.dr_rate_sigma**2
        growth = t1**2 - t0**2
        self.P[3:6, 3:6] += _I3 * (a2 * growth)
        self.P[6:9, 6:9] += _I3 * (w2 * growth)

    def _step(self, dth: np.ndarray, dv: np.ndarray, dt: float) -> None:
        """One strapdown interval with its covariance (fsw_node.kernels, compiled)."""
        p = self.p
        Q = self._process_noise(dt)
        strapdown_step(
            self.q, self.r, self.v, self.dth_prev, np.ascontiguousarray(dth, dtype=float),
            np.ascontiguousarray(dv, dtype=float), float(dt), p.gm, p.req, p.j2, self.P, Q,
            self._work,
        )  # fmt: skip

    def _process_noise(self, dt: float) -> np.ndarray:
        """Q over dt: white accelerometer noise (integrated twice) and gyro noise."""
        if self._q_dt != dt:
            qa, qg = self.p.accel_psd, self.p.gyro_psd
            Q = np.zeros((9, 9))
            Q[0:3, 0:3] = _I3 * qa * dt**3 / 3.0
            Q[0:3, 3:6] = Q[3:6, 0:3] = _I3 * qa * dt**2 / 2.0
            Q[3:6, 3:6] = _I3 * qa * dt
            Q[6:9, 6:9] = _I3 * qg * dt
            self._q_dt, self._Q = dt, Q
        return self._Q

    # ------------------------------------------------------------------ radar
    def _apply(self, H: np.ndarray, y: np.ndarray, Rm: np.ndarray, S: np.ndarray) -> None:
        """The update of a gated measurement; S = H P H^T + Rm, as _gated formed it."""
        # K = P @ H.T @ inv(S); x = K @ y; IKH = I - K @ H; P = IKH @ P @ IKH.T + K @ Rm @
        # K.T: one compiled call with numpy's bits (fsw_node.kernels.kalman_apply)
        Pn, x = np.empty((9, 9)), np.empty(9)
        if kalman_apply(_f64(self.P), _f64(H), _f64(y), _f64(Rm), _f64(S), Pn, x):
            raise np.linalg.LinAlgError("Singular matrix")  # numpy's inv's own error
        self.P = Pn
        self.r = self.r + x[0:3]
        self.v = self.v + x[3:6]
        self.q = rotated_by(x[6:9], self.q)

    def _gated(
        self,
        kind: str,
        H: np.ndarray,
        y: np.ndarray,
        Rm: np.ndarray,
        out: RadarUpdate,
        S: np.ndarray | None = None,
        d2: float | None = None,
    ) -> bool:
        """Gate and apply one measurement. `S`, `d2`: H P H^T + Rm and y S^-1 y, formed
        already (the compiled measurement kernels); formed here with numpy otherwise."""
        if S is None:
            S = H @ self.P @ H.T + Rm
            d2 = float(y @ linalg.solve(S, y))
        if d2 > self.p.gate_sigma**2 * len(y):
            self.rejections[kind] += 1
            # Reopen only while acquiring (never radar-aided: the IMU-only error may exceed
            # the covariance). Once aided, a persistent disagreement is the radar's (a lock
            # on the falling heatshield), not navigation's: it stays rejected.
            acquiring = self.t_radar is None
            # The velocity's reopen also waits until the radar has shown that it sees the
            # ground (its altitudes qualified, _qualify): before that, a persistent
            # disagreement is as likely a return from the falling heatshield (the Monte
            # Carlo's case 783 of seed 1 took one 245 m/s off and never separated).
            may_reopen = acquiring and (kind != "velocity" or self.radar_qualified)
            if not may_reopen or self.rejections[kind] < self.p.max_rejections:
                out.detail += f"{kind} innovation {np.round(y, 2).tolist()} outside the gate; "
                return False
            self._reopen()
            S = H @ self.P @ H.T + Rm  # of the reopened covariance
            out.reopened = True
            out.detail += f"{kind} rejected {self.rejections[kind]} cycles: filter reopened; "
        self.rejections[kind] = 0
        self._apply(H, y, Rm, S)
        return True

    def _reopen(self) -> None:
        p = self.p
        keep = self.P[6:9, 6:9].copy()
        self.P = np.zeros((9, 9))
        self.P[0:3, 0:3] = _I3 * p.reopen_sigma_r**2
        self.P[3:6, 3:6] = _I3 * p.reopen_sigma_v**2
        self.P[6:9, 6:9] = keep

    def requalify(self) -> None:
        """After a warm restart of the flight computer (fsw_node): the dead-reckoned gap
        left the state far less certain than the covariance that aided it, so the radar
        is treated as at its first acquisition. Its altitudes must qualify again (their
        rate against the navigated one) before either altitude or velocity is used, and a
        persistent disagreement may reopen the filter. A heatshield return, whose velocity
        the grown covariance would otherwise let through, cannot qualify."""
        self.radar_qualified = False
        self._qual.clear()
        self._requalify = True
        self.t_radar = None
        self.rejections = {"altitude": 0, "velocity": 0}

    def _qualify(self, radar: RadarOut, u: np.ndarray) -> tuple[bool, str]:
        """Before the filter takes its first radar altitude: the last `radar_qualify_cycles`
        consecutive valid altitudes must fall at the navigated vertical speed (their
        least-squares slope within `radar_qualify_rate_tolerance`). A return from the
        ground closes at the descent speed; one from the falling heatshield, below the
        lander and falling about as fast, holds its range (a lock on it while the ground is
        out of range would otherwise move an IMU-only navigation by kilometres at once).
        A cycle without a valid altitude starts the count again."""
        p = self.p
        q = self._qual
        if q and self.t - q[-1][0] > 1.5 * p.cycle:
            q.clear()
        q.append((self.t, float(radar.altitude), float(u @ self.v_rel())))
        if len(q) > p.radar_qualify_cycles:
            del q[0]
        if len(q) < p.radar_qualify_cycles:
            return False, ""
        t = np.array([x[0] for x in q])
        h = np.array([x[1] for x in q])
        slope = float(np.polyfit(t - t[0], h, 1)[0])
        vz = float(np.mean([x[2] for x in q]))
        if abs(slope - vz) <= p.radar_qualify_rate_tolerance:
            self.radar_qualified = True
            return True, ""
        return False, (
            f"altitude not qualified: its {len(q)}-cycle rate {slope:+.1f} m/s against the "
            f"navigated {vz:+.1f} m/s; "
        )

    def update_radar(self, radar: RadarOut) -> RadarUpdate:
        """Altitude then velocity updates from a checked radar output (validity flags
        already cleared for implausible values by the caller). Each measurement's H, y,
        Rm and gate figures come from one compiled call (fsw_node.kernels, numpy's bits:
        tests/unit/test_blas.py holds them to the numpy forms they replaced)."""
        p, out = self.p, RadarUpdate()
        qualified, why = True, ""
        if radar.altitude_valid and not self.radar_qualified:
            qualified, why = self._qualify(radar, self.r / norm(self.r))
        if not qualified:  # not yet used; rejected if its rate says it is not the ground
            out.altitude_rejected, out.detail = bool(why), out.detail + why
        elif radar.altitude_valid:
            s = (
                max(radar.altitude_sigma, p.altitude_sigma_floor)
                if math.isfinite(radar.altitude_sigma)
                else p.altitude_sigma_floor
            )
            H, y, Rm, S = np.empty((1, 9)), np.empty(1), np.empty((1, 1)), np.empty((1, 1))
            d2, info = altitude_measurement(
                self.q, self.r, self.lever, float(radar.altitude), float(s),
                p.ground_radius, _f64(self.P), H, y, Rm, S,
            )  # fmt: skip
            if info:
                raise np.linalg.LinAlgError("Singular matrix")  # numpy's solve's own error
            ok = self._gated("altitude", H, y, Rm, out, S, d2)
            out.altitude_accepted, out.altitude_rejected = ok, not ok
        if self._requalify and self.radar_qualified:
            self._requalify = False
        if radar.velocity_valid and self._requalify:
            out.detail += "velocity not used: the radar has not qualified since the restart; "
        elif radar.velocity_valid:
            s = (
                max(radar.velocity_sigma, p.velocity_sigma_floor)
                if math.isfinite(radar.velocity_sigma)
                else p.velocity_sigma_floor
            )
            H, y, Rm, S = np.empty((3, 9)), np.empty(3), np.empty((3, 3)), np.empty((3, 3))
            d2, info = velocity_measurement(
                self.q, self.r, self.v, _f64(self.w_body), self.lever, p.omega,
                self._C_ant, _f64(radar.velocity), float(s), p.att_vel_sigma, _f64(self.P),
                H, y, Rm, S,
            )  # fmt: skip
            if info:
                raise np.linalg.LinAlgError("Singular matrix")  # numpy's solve's own error
            ok = self._gated("velocity", H, y, Rm, out, S, d2)
            out.velocity_accepted, out.velocity_rejected = ok, not ok
        if out.altitude_accepted or out.velocity_accepted:
            self.t_radar = self.t
        return out

    # ------------------------------------------------------------------ outputs
    def altitude(self) -> float:
        """[m] height of the IMU point above the onboard ground sphere."""
        return (norm(self.r)) - self.p.ground_radius

    def altitude_above_datum(self) -> float:
        """[m] height above the datum ellipsoid along the geocentric radius."""
        x, y, z = self.r.tolist()
        a, b = self.p.req, self.p.rpol
        r2 = x * x + y * y + z * z
        return math.sqrt(r2) - a * b / math.sqrt((b * b * (x * x + y * y) + a * a * z * z) / r2)

    def v_rel(self) -> np.ndarray:
        """[m/s] velocity relative to the rotating planet (and a still atmosphere), MCI."""
        return self.v - cross(self.spin, self.r)

    def cycle_outputs(self) -> tuple[float, float, float]:
        """(altitude(), altitude_above_datum(), |v_rel()|) in one compiled call, with what
        state() reports besides (kept for `state(cycle, outputs_current=True)` until the
        state next changes: the flight software's cycle reads both between the radar
        update and the control)."""
        o = self._out
        p = self.p
        cycle_outputs(self.q, self.r, self.v, self.P, p.omega, p.req, p.rpol, o)
        return o[9] - p.ground_radius, o[10], o[11]

    def state(self, cycle: int, outputs_current: bool = False) -> NavState:
        """The navigation state of `cycle`. `outputs_current`: cycle_outputs() was called
        on this very state (nothing propagated or updated since)."""
        o = self._out
        if not outputs_current:
            state_outputs(self.q, self.r, self.v, self.P, self.p.omega, o)
        o6, o7, o8 = o[6:9].tolist()
        # NavState(t=..., ...) without the constructor's call, fields in their order
        s = object.__new__(NavState)
        s.__dict__.update(
            t=self.t,
            r_mci=self.r.copy(),
            v_mci=self.v.copy(),
            q_body_mci=self.q.copy(),
            w_body=self.w_body.copy(),
            f_body=self.f_body.copy(),
            altitude=o8 - self.p.ground_radius,
            v_enu=o[0:3].copy(),
            up_body=o[3:6].copy(),
            mass=self.mass,
            valid=True,
            cycle=cycle,
            altitude_sigma=math.sqrt(max(o6, 0.0)),
            velocity_sigma=math.sqrt(max(o7, 0.0)),
            radar_age=math.inf if self.t_radar is None else self.t - self.t_radar,
        )
        return s
