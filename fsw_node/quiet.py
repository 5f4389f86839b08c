"""The flight software's quiet cycles: a good IMU sample right after the last one, the
radar off and no other input out of order, in a phase before the radar is powered. Nearly
every cycle before the radar comes on is one (16 of the nominal's 20 thousand).

Such a cycle runs through the same calls as any other (fsw_node.core.FlightSoftware.step),
minus the checks' and the navigation state's objects it does not need: the IMU check's
tests without a fault list; its figures, the strapdown interval, the cycle's outputs and
the copies the navigation solution carries in one compiled call (quiet_interval: the
navigation's own kernels, in the same order); the entry control from the navigator's own
arrays; the solution as views into that one copy. The sequencer, the fault reporter and
the command are the general path's own code (the core's methods). Any other cycle is
declined before anything changes. tests/integration/test_fsw_quiet.py holds every output
and the whole core's state equal to the general path's, cycle by cycle, through the
nominal and through odd inputs.
"""

from __future__ import annotations

import math

import numpy as np

from edl_core.jit import njit
from edl_core.names import Ev
from edl_core.names import FswPhase as FP

from .faults import MAX_IMU_INTERVAL_CYCLES, _switch, _vec3
from .kernels import cycle_outputs, imu_figures, imu_interval
from .nav_solution import current_solution, solution
from .navigation import no_update
from .sequencer import seq_inputs

# the phases whose control is the entry control (FlightSoftware._control)
ENTRY_PHASES = (FP.CRUISE, FP.ENTRY)
# the phases whose cycles can be quiet: the radar still off
QUIET_PHASES = (FP.CRUISE, FP.ENTRY, FP.PARACHUTE, FP.DESCENT_ON_CHUTE)


def quiet_step(fsw, imu, radar, disc):
    """FlightSoftware.step(imu, radar, disc) of a quiet cycle (an FswOutput), or None,
    having changed nothing, for any other (the general path then runs it)."""
    seq = fsw.seq
    if (
        fsw.radar_power
        or not fsw.edl
        or seq.phase not in QUIET_PHASES
        or len(fsw.last_duty) != 0  # (no engine duty: the mass burn does nothing)
        or imu is None
        or not imu.valid
    ):
        return None
    dv, da, dt, ti = imu.delta_v, imu.delta_angle, imu.dt, imu.t
    if not (
        _vec3(dv)
        and _vec3(da)
        and dv.flags.c_contiguous
        and da.flags.c_contiguous
        and type(dt) is float
        and type(ti) is float
        and math.isfinite(ti)  # the cycle's time is the IMU's (step)
    ):
        return None
    # check_imu_force's tests, in the order that makes each cheapest
    p = fsw.p.nav
    c, last, ran = imu.cycle, fsw.last_imu_cycle, fsw.last_step
    if last is None or c <= last or not 0.0 < dt <= MAX_IMU_INTERVAL_CYCLES * p.cycle:
        return None
    ran = last if ran is None else max(ran, last or -1)
    if c - max(1, round(dt / p.cycle)) + 1 > ran + 1:  # a gap
        return None
    k = int(c)
    # the radar off (check_radar: no fault, nothing for the filter; _radar_faults:
    # nothing lost before the lock)
    if radar is not None and (
        radar.cycle != k
        or radar.altitude_valid
        or radar.velocity_valid
        or not _vec3(radar.velocity)
    ):
        return None
    legs = None
    if disc is not None:
        if disc.cycle != k:
            return None
        legs = list(disc.leg_contact)
        if len(legs) != 3 or not (_switch(legs[0]) and _switch(legs[1]) and _switch(legs[2])):
            return None
    if seq.fired(Ev.RADAR_LOCK):
        return None  # a lock to lose
    # the IMU's figures and limits, no span to dead-reckon first; if the cycle is
    # quiet, Navigator.propagate's interval and cycle_outputs() in the same call
    nav = fsw.nav
    w_body, f_body, buf = np.empty(3), np.empty(3), np.empty(100)
    ok, f = quiet_interval(
        nav._C, da, dv, dt, ti, nav.t, p.cycle_tolerance, p.max_specific_force, p.max_rate,
        nav.q, nav.r, nav.v, nav.dth_prev, p.gm, p.req, p.j2, nav.P,
        nav._process_noise(dt), nav._work, w_body, f_body, p.omega, p.rpol, nav._out, buf,
    )  # fmt: skip
    if not ok:
        return None
    # the cycle is quiet: from here on as step() and _inputs() run it
    t = float(ti)
    fsw.cycle, fsw.t = k, t
    nav.mass = fsw.mass.mass
    fsw.last_imu_cycle = c
    nav.w_body, nav.f_body, nav.t, nav._gap = w_body, f_body, ti, 0.0
    fsw.radar_update = upd = no_update()
    o = nav._out  # as nav.cycle_outputs() returns them
    h, h_datum, speed = o[9] - p.ground_radius, o[10], o[11]
    a = fsw.sound(h_datum)
    faults = fsw._leg_faults(legs, h)
    inp = seq_inputs(t, f, h, speed, a, math.nan, False, legs)
    events = fsw.faults.cycle(faults, k, t)
    cmd = fsw._sequence(inp, k, t, events)
    update = getattr(fsw.entry_ctl, "update_arrays", None)
    if seq.phase in ENTRY_PHASES and update is not None:  # _control's entry branch
        # the navigator's arrays: contiguous float64 (the kernel's own arrays)
        on = update(nav.q, nav.v, nav.r, f_body, w_body.copy(), fsw.dt)
        cmd.rcs_on_time = [float(x) for x in on]
        fsw.last_duty = cmd.engine_duty
        sol = current_solution(nav, k, upd, buf)
    else:
        state = nav.state(k, outputs_current=True)
        fsw._control(cmd, state)
        sol = solution(nav, state, upd)
    return fsw._finish(cmd, events, sol)


@njit
def quiet_interval(
    C: np.ndarray,
    dth_imu: np.ndarray,
    dv_imu: np.ndarray,
    dt: float,
    t: float,
    nav_t: float,
    tol: float,
    max_f: float,
    max_w: float,
    q: np.ndarray,
    r: np.ndarray,
    v: np.ndarray,
    dth_prev: np.ndarray,
    gm: float,
    req: float,
    j2: float,
    P: np.ndarray,
    Q: np.ndarray,
    w: np.ndarray,
    w_body: np.ndarray,
    f_body: np.ndarray,
    omega: float,
    rpol: float,
    out: np.ndarray,
    buf: np.ndarray,
) -> tuple[bool, float]:
    """A quiet cycle's navigation (quiet_step) in one call:
    the IMU check's figures and limits (imu_figures; dt > 0 checked by the caller) and
    no span to dead-reckon before the sample (Navigator.propagate's test); if they pass,
    the interval (imu_interval), cycle_outputs into `out`, and a copy of what the
    navigation solution carries into `buf` (100: r, v, q, w_body, f_body, out[0:3], P by
    rows). Returns (passed, |dv| / dt); having changed nothing when it did not pass."""
    fw = np.empty(2)
    if not imu_figures(dv_imu, dth_imu, dt, t, fw):
        return False, 0.0
    f = fw[0]
    if f > max_f or fw[1] > max_w or t - dt - nav_t > tol:
        return False, 0.0
    imu_interval(C, dth_imu, dv_imu, dt, q, r, v, dth_prev, gm, req, j2, P, Q, w, w_body, f_body)
    cycle_outputs(q, r, v, P, omega, req, rpol, out)
    for i in range(3):
        buf[i] = r[i]
        buf[3 + i] = v[i]
        buf[10 + i] = w_body[i]
        buf[13 + i] = f_body[i]
        buf[16 + i] = out[i]
    for i in range(4):
        buf[6 + i] = q[i]
    for i in range(9):
        for j in range(9):
            buf[19 + 9 * i + j] = P[i, j]
    return True, f


def warm_up() -> None:
    """Compile (or load from the cache) quiet_interval now, on throwaway arrays (only
    their types matter; as fsw_node.kernels.warm_up)."""
    z3, Q, w = np.zeros(3), np.zeros((9, 9)), np.zeros((9, 9))
    q, r, v, P = np.array([0.0, 0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]), np.zeros(3), np.eye(9)
    quiet_interval(
        np.eye(3), z3.copy(), z3.copy(), 1.0, 1.0, 0.0, 1.0, 1.0, 1.0, q, r, v, z3.copy(), 1.0,
        1.0, 0.0, P, Q, w, z3.copy(), z3.copy(), 0.0, 1.0, np.zeros(12), np.zeros(100),
    )  # fmt: skip
