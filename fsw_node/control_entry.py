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

import numpy as np

from edl_core.params import inertia_tensor

from . import entry_kernel as K
from .control_model import axis_groups, rcs_set
from .entry_kernel import axis_rate_change
from .nav_state import NavState

__all__ = ["EntryAttitudeControl", "axis_rate_change"]


class EntryAttitudeControl:
    """RCS attitude control of the entry vehicle (heatshield + backshell + lander +
    packed parachute) about its CG. ``update`` returns 8 on-times [s] per cycle; the
    cycle runs as one compiled call (entry_kernel.py, the same arithmetic)."""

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
        self.pulses = 0  # thruster-cycles with a non-zero on-time, so far
        self.firings = 0  # firings so far: pulse trains (consecutive cycles) per thruster
        self.on_time_total = 0.0  # [s] summed over thrusters
        self._was_on = np.zeros(self.n, dtype=bool)
        # [rad/s] rate change of the shortest pulse, per axis (the weaker sign's group)
        resolution = (
            np.array([min(g[0].torque, g[1].torque) for g in self.groups])
            * self.min_on
            / np.diag(self.J)
        )
        par = np.zeros(K.N_PAR)
        par[K.P_DB_VAC], par[K.P_RATE_DB_VAC] = self.db_vac, self.rate_db_vac
        par[K.P_DB_ATM], par[K.P_RATE_DB_ATM] = self.db_atm, self.rate_db_atm
        par[K.P_DRIFT], par[K.P_DRAG], par[K.P_MIN_ON] = (
            self.drift,
            self.drag_threshold,
            self.min_on,
        )
        par[K.P_RES : K.P_RES + 3] = resolution
        par[K.P_JDIAG : K.P_JDIAG + 3] = np.diag(self.J)
        self._par = par
        width = max(len(g.indices) for pair in self.groups for g in pair)
        self._gidx = np.full((3, 2, width), -1, dtype=np.int64)
        self._gtq = np.zeros((3, 2))
        for ax, pair in enumerate(self.groups):
            for s, g in enumerate(pair):
                self._gidx[ax, s, : len(g.indices)] = g.indices
                self._gtq[ax, s] = g.torque
        # carried state: hold set, drag sensed, the running pulse trains' rate targets
        self._st = np.zeros(K.N_ST)
        self._st[K.ST_TARGET :] = np.nan
        self._R_hold = np.zeros((3, 3))
        self._R = np.zeros((3, 3))  # scratch
        self.last: dict = {}

    @property
    def R_hold(self) -> np.ndarray | None:
        """The held inertial attitude (body -> MCI), None before the first cycle."""
        return self._R_hold if self._st[K.ST_HOLD] else None

    @R_hold.setter
    def R_hold(self, R: np.ndarray | None) -> None:
        if R is None:
            self._st[K.ST_HOLD] = 0.0
        else:
            self._R_hold[:] = R
            self._st[K.ST_HOLD] = 1.0

    @property
    def in_atmosphere(self) -> bool:
        """Drag has been sensed (latched): the target follows the air-relative velocity."""
        return bool(self._st[K.ST_ATM])

    @in_atmosphere.setter
    def in_atmosphere(self, value: bool) -> None:
        self._st[K.ST_ATM] = 1.0 if value else 0.0

    def attitude_error(self, nav: NavState) -> np.ndarray:
        """Rotation vector [rad, body axes] from the current attitude to the target."""
        out = np.zeros(3)
        K.attitude_error_into(
            _f64(nav.q_body_mci),
            _f64(nav.v_mci),
            _f64(nav.r_mci),
            self.omega_mars,
            self.in_atmosphere,
            self._R_hold,
            self._R,
            out,
        )
        return out

    def update(self, nav: NavState, dt: float) -> list[float]:
        """One cycle: 8 RCS on-times [s] in 0..dt from the navigation state."""
        return self.update_from(nav.q_body_mci, nav.v_mci, nav.r_mci, nav.f_body, nav.w_body, dt)

    def update_from(self, q, v, r, f, w, dt: float) -> list[float]:
        """update() from the state's arrays themselves (attitude body -> MCI, velocity,
        position, specific force, body rate: NavState's fields), which it only reads (the
        rate is kept in `last`: give a copy if yours changes in place)."""
        return self.update_arrays(_f64(q), _f64(v), _f64(r), _f64(f), _f64(w), dt)

    def update_arrays(self, q, v, r, f, w, dt: float) -> list[float]:
        """update_from() of arrays that are already contiguous float64 vectors."""
        theta, on = np.empty(3), np.empty(self.n)
        n_on, new, total = K.entry_cycle(
            q,
            v,
            r,
            f,
            w,
            self.omega_mars,
            float(dt),
            self._par,
            self._st,
            self._R_hold,
            self._gidx,
            self._gtq,
            self._was_on,
            self._R,
            theta,
            on,
        )
        self.pulses += n_on
        self.firings += new
        self.on_time_total += total
        self.last = {
            "mode": "atmosphere" if self._st[K.ST_ATM] else "coast_hold",
            "attitude_error": theta,
            "rate": w,
            "pulses": n_on,
        }
        return on.tolist()


def _f64(a) -> np.ndarray:
    """A contiguous float64 array of a vector (as given when it already is one)."""
    if type(a) is np.ndarray and a.dtype == np.float64 and a.flags.c_contiguous:
        return a
    return np.ascontiguousarray(a, dtype=float)
