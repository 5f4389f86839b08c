"""Fixed-step RK4 over dynamics.rhs, with events located inside steps.

- A line going taut (slack -> taut) puts a kink in the right-hand side (the damping term
  switches on at full strength); when `locate_taut` is set, the step is split at the
  crossing (found by bisection to `TAUT_TOL` of the step), so RK4 never steps across it.
- Stop events end the call after the step in which they happen, leaving the state at the
  start of that step in `yprev` so the caller can locate them (core.py bisects):
  STOP_GROUND: any of `stop_points` of body `sb` reaches the ground (touchdown);
  STOP_DISTANCE: point `stop_points[0]` of body `sb` and body `sb2`'s CG are `stop_dist`
  apart (line stretch of the bagged parachute).
"""

from __future__ import annotations

import numpy as np

from edl_core.jit import borrow, fma, njit

from .aero import mach_at
from .dynamics import Model, Work, rhs_ws
from .junction import spring_point
from .model import DB_QBAR, JN_MASS, JS_SLACK, N_AUX, from_flat, work_buffers, work_from
from .rotation import dcm_at

STOP_NONE = 0
STOP_GROUND = 1
STOP_DISTANCE = 2
TAUT_ITER = 24  # bisection halvings: locates a line going taut to 6e-8 of the step


@njit
def _normalise_quats(M: Model, y: np.ndarray) -> None:
    for b in range(M.b_mass.shape[0]):
        if M.b_rigid[b] == 1:
            o = M.b_off[b] + 6
            n = np.sqrt(y[o] ** 2 + y[o + 1] ** 2 + y[o + 2] ** 2 + y[o + 3] ** 2)
            for k in range(4):
                y[o + k] /= n


@njit
def rk4_step(
    t: float,
    y: np.ndarray,
    h: float,
    M: Model,
    diag_b: np.ndarray,
    diag_l: np.ndarray,
    w: np.ndarray,
    ws: Work,
) -> None:
    """One RK4 step in place; w is a (5, len(y)) work array, ws the rhs scratch.

    The four stages share one rhs call site so that the (inlined) right-hand side is
    compiled once; passing the Model tuple to a non-inlined function costs ~0.5 us."""
    m = y.shape[0]
    yt = w[4]
    for i in range(m):
        yt[i] = y[i]
    for stage in range(4):
        ts = t if stage == 0 else (t + h if stage == 3 else t + 0.5 * h)
        k = w[stage]
        rhs_ws(ts, yt, M, k, diag_b, diag_l, ws)
        if stage == 0:
            for li in range(diag_l.shape[0]):
                if diag_l[li, 0] > diag_l[li, 2]:
                    diag_l[li, 2] = diag_l[li, 0]
        if stage < 3:
            c = h if stage == 2 else 0.5 * h
            for i in range(m):
                yt[i] = y[i] + c * k[i]
    for i in range(m):
        y[i] += h / 6.0 * (w[0, i] + 2.0 * w[1, i] + 2.0 * w[2, i] + w[3, i])
    _normalise_quats(M, y)


@njit
def point_position_m(M: Model, y: np.ndarray, b: int, p: np.ndarray, out: np.ndarray) -> None:
    """MCI position [m] of point p (body frame, rel. CG) of body b."""
    _point_position(M, y, b, p, out, np.empty((1, 3, 3)))


@njit
def _point_position(
    M: Model, y: np.ndarray, b: int, p: np.ndarray, out: np.ndarray, R: np.ndarray
) -> None:
    o = M.b_off[b]
    for k in range(3):
        out[k] = y[o + k]
    if M.b_rigid[b] == 1:
        dcm_at(y, o + 6, R, 0)
        for k in range(3):
            out[k] += R[0, k, 0] * p[0] + R[0, k, 1] * p[1] + R[0, k, 2] * p[2]


@njit
def _attach_pos(
    M: Model, y: np.ndarray, b: int, P: np.ndarray, li: int, out: np.ndarray, Rs: np.ndarray
) -> None:
    """MCI position of attachment P[li] of body b (no allocation, no views; Rs scratch)."""
    o = M.b_off[b]
    if M.b_rigid[b] == 0:
        for k in range(3):
            out[k] = y[o + k]
        return
    dcm_at(y, o + 6, Rs, b)
    p0, p1, p2 = P[li, 0], P[li, 1], P[li, 2]
    for k in range(3):
        out[k] = y[o + k] + Rs[b, k, 0] * p0 + Rs[b, k, 1] * p1 + Rs[b, k, 2] * p2


@njit
def line_lengths(M: Model, y: np.ndarray, out: np.ndarray, ws: Work) -> None:
    jb = M.jn[1]
    if jb >= 0 and M.jn[0] != JN_MASS:
        _line_lengths_massless(M, y, out, ws)
        return
    pa, pb = ws.pa, ws.pb
    for li in range(M.l_kcl.shape[0]):
        _attach_pos(M, y, M.l_ab[li, 0], M.l_pa, li, pa, ws.Rs)
        _attach_pos(M, y, M.l_ab[li, 1], M.l_pb, li, pb, ws.Rs)
        out[li] = np.sqrt((pb[0] - pa[0]) ** 2 + (pb[1] - pa[1]) ** 2 + (pb[2] - pa[2]) ** 2)


@njit
def _line_lengths_massless(M: Model, y: np.ndarray, out: np.ndarray, ws: Work) -> None:
    """Line lengths with the massless junction at its spring balance (a slack train reads
    slack: its junction lines at their unstretched lengths)."""
    jb = M.jn[1]
    for b in range(M.b_mass.shape[0]):
        if M.b_rigid[b] == 1:
            dcm_at(y, M.b_off[b] + 6, ws.Rs, b)
    slack = not spring_point(y, M, ws)
    pa, pb = ws.pa, ws.pb
    for li in range(M.l_kcl.shape[0]):
        a, c = M.l_ab[li, 0], M.l_ab[li, 1]
        _attach_pos(M, y, a, M.l_pa, li, pa, ws.Rs)
        _attach_pos(M, y, c, M.l_pb, li, pb, ws.Rs)
        if a == jb:
            for k in range(3):
                pa[k] = ws.pj[k]
        if c == jb:
            for k in range(3):
                pb[k] = ws.pj[k]
        L = np.sqrt((pb[0] - pa[0]) ** 2 + (pb[1] - pa[1]) ** 2 + (pb[2] - pa[2]) ** 2)
        if slack and (a == jb or c == jb) and L > M.l_kcl[li, 2]:
            L = M.l_kcl[li, 2]
        out[li] = L


@njit
def _newly_taut(M: Model, before: np.ndarray, after: np.ndarray) -> bool:
    for li in range(before.shape[0]):
        L0 = M.l_kcl[li, 2]
        if M.l_on[li] == 1 and before[li] <= L0 and after[li] > L0:
            return True
    return False


@njit
def min_point_agl_m(M: Model, y: np.ndarray, b: int, points: np.ndarray) -> float:
    """Lowest height above the (flat) ground of the given points of body b [m]."""
    pl = M.planet
    best = 1e300
    p = np.empty(3)
    for j in range(points.shape[0]):
        point_position_m(M, y, b, points[j], p)
        agl = np.sqrt(p[0] ** 2 + p[1] ** 2 + p[2] ** 2) - pl[7]  # the ground sphere
        if agl < best:
            best = agl
    return best


@njit
def stop_value_m(
    M: Model, y: np.ndarray, mode: int, sb: int, sb2: int, pts: np.ndarray, dist: float
) -> float:
    """The stop event's function: the event happens when it falls to <= 0."""
    if mode == STOP_GROUND:
        return min_point_agl_m(M, y, sb, pts)
    if mode == STOP_DISTANCE:
        pa = np.empty(3)
        pb = np.empty(3)
        point_position_m(M, y, sb, pts[0], pa)
        point_position_m(M, y, sb2, np.zeros(3), pb)
        d = np.sqrt((pb[0] - pa[0]) ** 2 + (pb[1] - pa[1]) ** 2 + (pb[2] - pa[2]) ** 2)
        return dist - d
    return 1.0


@njit
def rk4_steps_m(
    t: float,
    y: np.ndarray,
    h: float,
    n: int,
    M: Model,
    diag_b: np.ndarray,
    diag_l: np.ndarray,
    mode: int,
    sb: int,
    sb2: int,
    pts: np.ndarray,
    dist: float,
    locate_taut: bool,
    yprev: np.ndarray,
    wf: np.ndarray,
    wi: np.ndarray,
) -> tuple[float, int, int]:
    """Advance n RK4 steps of size h in place; returns (t, steps taken, stopped).

    diag_l[:, 2] keeps the peak line tensions seen at the step starts. wf, wi: the
    scratch buffers (model.work_buffers) of this model and state, which the caller keeps."""
    m = y.shape[0]
    nl = M.l_kcl.shape[0]
    ws, w, ytry, before, after = work_from(wf, wi, M.b_mass.shape[0], m, nl)
    have_before = False  # the last step's end lengths are this step's start lengths
    for s in range(n):
        for i in range(m):
            yprev[i] = y[i]
        if locate_taut and nl > 0 and not have_before:
            line_lengths(M, y, before, ws)
        rk4_step(t, y, h, M, diag_b, diag_l, w, ws)
        if locate_taut and nl > 0:
            line_lengths(M, y, after, ws)
            split = _newly_taut(M, before, after)
            have_before = not split
            if not split:
                for li in range(nl):
                    before[li] = after[li]
            if split:
                lo, hi = 0.0, 1.0
                for _ in range(TAUT_ITER):
                    mid = 0.5 * (lo + hi)
                    for i in range(m):
                        ytry[i] = yprev[i]
                    rk4_step(t, ytry, mid * h, M, diag_b, diag_l, w, ws)
                    line_lengths(M, ytry, after, ws)
                    if _newly_taut(M, before, after):
                        hi = mid
                    else:
                        lo = mid
                # step to just before the kink, then the rest of the step beyond it
                for i in range(m):
                    y[i] = yprev[i]
                rk4_step(t, y, lo * h, M, diag_b, diag_l, w, ws)
                rk4_step(t + lo * h, y, (1.0 - lo) * h, M, diag_b, diag_l, w, ws)
        t += h
        if mode != STOP_NONE and stop_value_m(M, y, mode, sb, sb2, pts, dist) <= 0.0:
            return t, s + 1, 1
    return t, n, 0


# Entry points from Python. They hand the compiled code the Model's two flat buffers and
# its layout instead of the tuple (model.py: unboxing ~40 arrays per call costs more than
# a one-body RK4 step); the *_m functions take the tuple inside compiled code.


@njit
def _rk4_steps_flat(
    t: float,
    y: np.ndarray,
    h: float,
    n: int,
    fb: np.ndarray,
    ib: np.ndarray,
    lay: np.ndarray,
    diag_b: np.ndarray,
    diag_l: np.ndarray,
    mode: int,
    sb: int,
    sb2: int,
    pts: np.ndarray,
    dist: float,
    locate_taut: bool,
    yprev: np.ndarray,
    wf: np.ndarray,
    wi: np.ndarray,
) -> tuple[float, int, int]:
    return rk4_steps_m(
        t, borrow(y), h, n, from_flat(fb, ib, lay), borrow(diag_b), borrow(diag_l), mode, sb,
        sb2, pts, dist, locate_taut, borrow(yprev), wf, wi,
    )  # fmt: skip


# the scratch buffers of the integration calls from Python, one pair per (bodies, state
# length, lines); no two calls run at once (the kernels hold the GIL)
_SCRATCH: dict[tuple[int, int, int], tuple[np.ndarray, np.ndarray]] = {}


def _scratch(M: Model, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    key = (M.b_mass.shape[0], y.shape[0], M.l_kcl.shape[0])
    got = _SCRATCH.get(key)
    if got is None:
        if len(_SCRATCH) > 64:  # a bound for a long-lived process of many trains
            _SCRATCH.clear()
        got = _SCRATCH[key] = work_buffers(*key)
    return got


def rk4_steps(
    t: float,
    y: np.ndarray,
    h: float,
    n: int,
    M: Model,
    diag_b: np.ndarray,
    diag_l: np.ndarray,
    mode: int,
    sb: int,
    sb2: int,
    pts: np.ndarray,
    dist: float,
    locate_taut: bool,
    yprev: np.ndarray,
) -> tuple[float, int, int]:
    """Advance n RK4 steps of size h in place; returns (t, steps taken, stopped)
    (rk4_steps_m, called with the Model's buffers)."""
    wf, wi = _scratch(M, y)
    return _rk4_steps_flat(
        t, y, h, n, M.fb, M.ib, M.lay, diag_b, diag_l, mode, sb, sb2, pts, dist, locate_taut,
        yprev, wf, wi,
    )  # fmt: skip


@njit
def _rk4_cycle_flat(
    t: float,
    y: np.ndarray,
    h: float,
    n: int,
    fb: np.ndarray,
    ib: np.ndarray,
    lay: np.ndarray,
    diag_b: np.ndarray,
    diag_l: np.ndarray,
    mode: int,
    sb: int,
    sb2: int,
    pts: np.ndarray,
    dist: float,
    locate_taut: bool,
    yprev: np.ndarray,
    start: bool,
    cand: np.ndarray,
    ground_radius: float,
    pb: int,
    E: np.ndarray,
    vr: np.ndarray,
    wf: np.ndarray,
    wi: np.ndarray,
) -> tuple[float, int, int, float, int, float, bool, float, float]:
    """rk4_steps_m with what TruthSim.advance does around it in the same call (see
    rk4_cycle)."""
    y, diag_b, diag_l, yprev = borrow(y), borrow(diag_b), borrow(diag_l), borrow(yprev)
    if start:
        for i in range(y.shape[0] - N_AUX, y.shape[0]):
            y[i] = 0.0
        for i in range(diag_l.shape[0]):
            diag_l[i, 2] = 0.0
    M = from_flat(fb, ib, lay)
    t, done, stopped = rk4_steps_m(
        t, y, h, n, M, diag_b, diag_l, mode, sb, sb2, pts, dist, locate_taut, yprev, wf, wi
    )
    # the largest dynamic pressure as np.maximum.reduce gives it (a NaN anywhere wins)
    q = diag_b[0, DB_QBAR]
    for i in range(1, diag_b.shape[0]):
        v = diag_b[i, DB_QBAR]
        if v > q or v != v:
            q = v
    # |r| of body 0 and of the candidates' CGs as edl_core.rotation.norm (numpy's dot
    # product: fused, left to right)
    r0 = np.sqrt(fma(y[2], y[2], fma(y[1], y[1], y[0] * y[0])))
    below = False
    for j in range(cand.shape[0]):
        o = cand[j]
        r = np.sqrt(fma(y[o + 2], y[o + 2], fma(y[o + 1], y[o + 1], y[o] * y[o])))
        if not r - ground_radius > 0.0:  # as ground.settle skips a body (NaN: not skipped)
            below = True
    mach, agl = 0.0, np.nan
    if pb >= 0:  # dynamics.probe of body pb at the end state
        o = M.b_off[pb]
        r = np.sqrt(fma(y[o + 2], y[o + 2], fma(y[o + 1], y[o + 1], y[o] * y[o])))
        mach, agl = mach_at(y, M, pb, E, vr), r - ground_radius
    return t, done, stopped, q, M.jn_stat[JS_SLACK], r0, below, mach, agl


def rk4_cycle(
    t: float,
    y: np.ndarray,
    h: float,
    n: int,
    M: Model,
    diag_b: np.ndarray,
    diag_l: np.ndarray,
    mode: int,
    sb: int,
    sb2: int,
    pts: np.ndarray,
    dist: float,
    locate_taut: bool,
    yprev: np.ndarray,
    start: bool,
    cand: np.ndarray,
    ground_radius: float,
    pb: int = -1,
) -> tuple[float, int, int, float, int, float, bool, float, float]:
    """rk4_steps, and in the same compiled call what a lock-step cycle reads around it
    (one dispatch instead of several small numpy calls): with `start`, first the IMU
    accumulators (the last N_AUX entries of y) and the peak line tensions diag_l[:, 2]
    are zeroed; after the steps it returns (t, steps taken, stopped, the largest
    diag_b[:, DB_QBAR] (NaN if any is NaN), the junction's slack counter, |position of
    body 0| [m], whether the CG of any body whose state starts at an offset in `cand`
    is not above the ground sphere of `ground_radius`: ground.settle has work to do,
    and, for pb >= 0, dynamics.probe(M, y, pb, ground_radius) at the end state: body pb's
    Mach number and CG height, else (0, NaN)).
    Each value is the one the numpy form gives, to the last bit."""
    wf, wi = _scratch(M, y)
    return _rk4_cycle_flat(
        t, y, h, n, M.fb, M.ib, M.lay, diag_b, diag_l, mode, sb, sb2, pts, dist, locate_taut,
        yprev, start, cand, ground_radius, pb, _PROBE_E, _PROBE_VR, wf, wi,
    )  # fmt: skip


# the probe's scratch (mach_at writes both before it reads them; nothing keeps them)
_PROBE_E = np.empty((3, 3))
_PROBE_VR = np.empty(3)


@njit
def _stop_value_flat(fb, ib, lay, y, mode, sb, sb2, pts, dist) -> float:
    return stop_value_m(from_flat(fb, ib, lay), y, mode, sb, sb2, pts, dist)


def stop_value(
    M: Model, y: np.ndarray, mode: int, sb: int, sb2: int, pts: np.ndarray, dist: float
) -> float:
    """The stop event's function (stop_value_m): the event happens when it falls to <= 0."""
    return _stop_value_flat(M.fb, M.ib, M.lay, y, mode, sb, sb2, pts, dist)


@njit
def _point_position_flat(fb, ib, lay, y, b, p, out) -> None:
    point_position_m(from_flat(fb, ib, lay), y, b, p, out)


@njit
def _points_below_flat(fb, ib, lay, y, b, pts, ground_radius, out) -> None:
    M = from_flat(fb, ib, lay)
    p = np.empty(3)
    for j in range(pts.shape[0]):
        point_position_m(M, y, b, pts[j], p)
        # |p| as edl_core.rotation.norm (numpy's dot product: fused, left to right)
        r = np.sqrt(fma(p[2], p[2], fma(p[1], p[1], p[0] * p[0])))
        out[j] = r - ground_radius <= 0.0


def points_below(
    M: Model, y: np.ndarray, b: int, pts: np.ndarray, ground_radius: float, out: np.ndarray
) -> None:
    """out[j] = point pts[j] (body frame, rel. CG) of body b is on or below the ground
    sphere of `ground_radius` [m] (out: bool, one per point). One compiled call."""
    _points_below_flat(M.fb, M.ib, M.lay, y, b, pts, ground_radius, out)


def point_position(M: Model, y: np.ndarray, b: int, p: np.ndarray, out: np.ndarray) -> None:
    """MCI position of point p (body frame, rel. CG) of body b into out (point_position_m)."""
    _point_position_flat(M.fb, M.ib, M.lay, y, b, p, out)


@njit
def _min_point_agl_flat(fb, ib, lay, y, b, points) -> float:
    return min_point_agl_m(from_flat(fb, ib, lay), y, b, points)


def min_point_agl(M: Model, y: np.ndarray, b: int, points: np.ndarray) -> float:
    """Lowest height above the (flat) ground of the given points of body b [m]."""
    return _min_point_agl_flat(M.fb, M.ib, M.lay, y, b, points)
