"""Entry attitude control with the RCS, from E-10 min until parachute deploy.

Law: a phase-plane deadband controller per body axis (pulse on-times inside the 50 ms
cycle), tuned for few firings (the paper: "tuned to minimize thruster firings prior to
the deployment of the parachute"):
- outside the attitude deadband, pulse once to a small drift rate back toward the centre
  (and again only if the vehicle stops returning or returns faster than the rate limit);
- inside it, pulse only when the rate exceeds the rate deadband, nulling the rate;
- a pulse train, once started, runs on (full cycles) until the rate is at its target
  within one minimum impulse bit: one firing per correction, not one per cycle at the
  deadband edge.

Target attitude:
- coast (sensed specific force below `drag_threshold`): hold the inertial attitude the
  vehicle had at the first call. At E-10 min that is the uplinked entry attitude (aligned
  with the interface air-relative velocity), so holding it arrives at the interface at
  near-zero angle of attack with no firings in the absence of disturbances; following
  the navigated velocity instead would chase a vector that turns ~15 deg over the coast
  and cost continuous firings.
- atmosphere (drag sensed, latched): body +x toward the navigated air-relative velocity
  (MCI velocity minus the rotating atmosphere), roll left free (rate damping only), with a
  wide deadband. The 70 deg sphere-cone is statically stable and trims itself within a
  few degrees of that direction; an inertial hold would fight aerodynamic moments of
  order 1e3 N m with 4 N m thrusters. The RCS only adds damping of larger oscillations.

Frames: body axes as in control_model.py; attitude errors are rotation vectors [rad] in
body axes (positive = the vehicle must turn positively about that axis).
"""

from __future__ import annotations

import math

import numpy as np

from edl_core.params import inertia_tensor
from edl_core.rotation import cross, norm, rotation_vector

from .control_model import (
    axis_groups,
    body_dcm,
    pointing_error,
    rcs_on_times,
    rcs_set,
)
from .nav_state import NavState


def axis_rate_change(theta: float, w: float, att_db: float, rate_db: float, drift: float) -> float:
    """Phase-plane switching for one axis: the rate change [rad/s] to command, 0 for none.

    theta [rad] attitude error (positive: turn positively), w [rad/s] body rate about the
    axis, att_db [rad] and rate_db [rad/s] the deadbands, drift [rad/s] the return rate.
    """
    for sign in (1.0, -1.0):
        if sign * theta > att_db:
            ws = sign * w  # rate toward the centre
            if ws < 0.5 * drift or ws > rate_db:
                return sign * drift - w
            return 0.0
    if abs(w) > rate_db:
        return -w
    return 0.0


class EntryAttitudeControl:
    """RCS attitude control of the entry vehicle (heatshield + backshell + lander +
    packed parachute) about its CG. ``update`` returns 8 on-times [s] per cycle."""

    def __init__(self, params: dict):
        ec, ve = params["entry_control"], params["vehicle"]["entry"]
        self.J = inertia_tensor(ve["moments"], ve["products"])
        rcs = rcs_set(params["rcs"])
        self.n = rcs.n
        self.groups = axis_groups(
            rcs.wrench_matrix(ve["cg_station"])[3:], params["rcs"]["group_purity"]
        )
        self.min_on = float(params["rcs"]["min_on_time"])
        self.db_vac = float(ec["vacuum_attitude_deadband"])
        self.rate_db_vac = float(ec["vacuum_rate_deadband"])
        self.db_atm = float(ec["atmosphere_attitude_deadband"])
        self.rate_db_atm = float(ec["atmosphere_rate_deadband"])
        self.drift = float(ec["drift_rate"])
        self.drag_threshold = float(ec["drag_threshold"])
        self.omega_mars = np.array([0.0, 0.0, params["planet"]["rotation_rate"]])
        self.R_hold: np.ndarray | None = None
        self.in_atmosphere = False
        self.pulses = 0  # thruster-cycles with a non-zero on-time, so far
        self.firings = 0  # firings so far: pulse trains (consecutive cycles) per thruster
        self.on_time_total = 0.0  # [s] summed over thrusters
        self._was_on = np.zeros(self.n, dtype=bool)
        self._target = np.full(3, np.nan)  # [rad/s] rate target of a running pulse train
        # [rad/s] rate change of the shortest pulse, per axis (the weaker sign's group)
        self._resolution = (
            np.array([min(g[0].torque, g[1].torque) for g in self.groups])
            * self.min_on
            / np.diag(self.J)
        )
        self._J_diag = np.diag(self.J).copy()
        self.last: dict = {}

    def attitude_error(self, nav: NavState) -> np.ndarray:
        """Rotation vector [rad, body axes] from the current attitude to the target."""
        R = body_dcm(nav.q_body_mci)
        if not self.in_atmosphere:
            return rotation_vector(R.T @ self.R_hold)
        v_air = np.asarray(nav.v_mci) - cross(self.omega_mars, nav.r_mci)
        return pointing_error(R.T @ v_air)

    def update(self, nav: NavState, dt: float) -> list[float]:
        """One cycle: 8 RCS on-times [s] in 0..dt from the navigation state."""
        if self.R_hold is None:
            self.R_hold = body_dcm(nav.q_body_mci)
        if not self.in_atmosphere and norm(nav.f_body) > self.drag_threshold:
            self.in_atmosphere = True
        theta = self.attitude_error(nav)
        w = np.asarray(nav.w_body, float)
        if self.in_atmosphere:
            db, rate_db = self.db_atm, self.rate_db_atm
        else:
            db, rate_db = self.db_vac, self.rate_db_vac
        # per axis on plain floats (the same IEEE arithmetic as on array elements)
        ths, ws, res = theta.tolist(), w.tolist(), self._resolution.tolist()
        target = self._target.tolist()
        dw = [0.0, 0.0, 0.0]
        for i in range(3):
            if not math.isnan(target[i]):  # a pulse train runs until its target rate
                dw[i] = target[i] - ws[i]
                if abs(dw[i]) <= res[i]:
                    dw[i], target[i] = 0.0, math.nan
            if math.isnan(target[i]):
                dw[i] = axis_rate_change(ths[i], ws[i], db, rate_db, self.drift)
                if abs(dw[i]) > res[i]:
                    target[i] = ws[i] + dw[i]
        self._target = np.array(target)
        impulse = self._J_diag * np.array(dw)  # [N m s] per axis
        on = rcs_on_times(impulse, self.groups, self.n, dt, self.min_on)
        now_on = on > 0.0
        n_on = int(np.count_nonzero(now_on))
        self.pulses += n_on
        self.firings += int(np.count_nonzero(now_on & ~self._was_on))
        self._was_on = now_on
        self.on_time_total += float(on.sum())
        self.last = {
            "mode": "atmosphere" if self.in_atmosphere else "coast_hold",
            "attitude_error": theta,
            "rate": w,
            "pulses": n_on,
        }
        return [float(x) for x in on]
