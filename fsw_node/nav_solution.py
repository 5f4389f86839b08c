"""The navigation solution the flight software publishes every cycle (fsw/nav): its
navigation state (nav_state.NavState), the filter covariance and what the radar did to the
filter this cycle, as the contract's NavSolution (edl_msgs/NavSolution).

The point described is the IMU's mounting point; the attitude is nav_body -> MCI, nav_body
having the capsule structural axes (docs/frames.md). Without navigation (the
separation-only mode) the solution is marked invalid, its numbers NaN, and the radar flags
say whether the radar altitude was accepted by that mode's own check."""

from __future__ import annotations

import math

import numpy as np

from edl_core.contract import NavSolution
from edl_core.names import Frame

from .nav_state import NavState
from .navigation import Navigator, RadarUpdate


def solution(nav: Navigator, state: NavState, upd: RadarUpdate) -> NavSolution:
    """The NavSolution of a navigator's current state (`state` = nav.state(cycle))."""
    # NavSolution(cycle=..., ...) without the constructor's call, every field in its order
    out = object.__new__(NavSolution)
    out.__dict__.update(
        cycle=int(state.cycle),
        t=float(state.t),
        valid=bool(state.valid),
        child_frame_id=Frame.NAV_BODY,
        position=state.r_mci,
        velocity=state.v_mci,
        orientation=state.q_body_mci,
        angular_velocity=state.w_body,
        specific_force=state.f_body,
        covariance=np.ascontiguousarray(nav.P, dtype=float).reshape(81).copy(),
        velocity_enu=state.v_enu,
        altitude=float(state.altitude),
        altitude_sigma=float(state.altitude_sigma),
        velocity_sigma=float(state.velocity_sigma),
        radar_age=float(state.radar_age),
        radar_altitude_accepted=upd.altitude_accepted,
        radar_altitude_rejected=upd.altitude_rejected,
        radar_velocity_accepted=upd.velocity_accepted,
        radar_velocity_rejected=upd.velocity_rejected,
        radar_reopened=upd.reopened,
        mass=float(state.mass),
    )
    return out


def current_solution(
    nav: Navigator, cycle: int, upd: RadarUpdate, buf: np.ndarray | None = None
) -> NavSolution:
    """solution(nav, nav.state(cycle, outputs_current=True), upd), made in fewer calls:
    the state's outputs as the last Navigator.cycle_outputs left them, and the arrays
    views into one new buffer that holds a copy of each (none is the navigator's own):
    `buf` when given (quiet.quiet_interval fills it), else made here.
    tests/unit/test_fsw_fastpaths.py holds the two equal."""
    o = nav._out
    if buf is None:
        buf = np.concatenate((nav.r, nav.v, nav.q, nav.w_body, nav.f_body, o[0:3], nav.P.ravel()))
    o6, o7, o8 = o[6:9].tolist()
    out = object.__new__(NavSolution)
    out.__dict__.update(
        cycle=int(cycle),
        t=float(nav.t),
        valid=True,
        child_frame_id=Frame.NAV_BODY,
        position=buf[0:3],
        velocity=buf[3:6],
        orientation=buf[6:10],
        angular_velocity=buf[10:13],
        specific_force=buf[13:16],
        covariance=buf[19:100],
        velocity_enu=buf[16:19],
        altitude=float(o8 - nav.p.ground_radius),
        altitude_sigma=float(math.sqrt(max(o6, 0.0))),
        velocity_sigma=float(math.sqrt(max(o7, 0.0))),
        radar_age=float(math.inf if nav.t_radar is None else nav.t - nav.t_radar),
        radar_altitude_accepted=upd.altitude_accepted,
        radar_altitude_rejected=upd.altitude_rejected,
        radar_velocity_accepted=upd.velocity_accepted,
        radar_velocity_rejected=upd.velocity_rejected,
        radar_reopened=upd.reopened,
        mass=float(nav.mass),
    )
    return out


def no_solution(cycle: int, t: float, radar_accepted: bool) -> NavSolution:
    """The solution of a flight software without navigation (invalid, NaN)."""
    return NavSolution(
        cycle=int(cycle),
        t=float(t),
        valid=False,
        child_frame_id=Frame.NAV_BODY,
        radar_age=math.inf,
        radar_altitude_accepted=bool(radar_accepted),
    )
