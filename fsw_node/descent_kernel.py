"""The terminal-descent control's numbers in one compiled call (DescentControl.update's
powered and constant-velocity cycles), with the operations of its numpy form in their
order, so the same bits:

- numpy's products (|x| as sqrt of x @ x, E @ t, R.T @ x, J @ w, P @ m, the dot of the
  thrust row with the duties) are the calls numpy makes, into its own BLAS
  (edl_core.blas);
- edl_core.rotation.cross and dcm_from_quat are Python float operations, written out the
  same (edl_core.jit.dcm_of);
- Python's max(a, b) and min(a, b) keep the first argument unless the second is larger
  (smaller), and np.clip passes a NaN and a -0.0 through: both are written out so;
- the duties' sum is numpy's pairwise sum (entry_kernel.numpy_sum);
- atan2 and acos are the C library's, which numpy's scalar np.arctan2 and Python's math
  call here (tests/unit/test_descent_kernel.py checks that premise and skips where it
  fails, as the fused-multiply-add kernels' premise: the bench and in process agree
  either way).

The guidance, attitude and allocation laws are control_descent.py's (module doc there);
the state that outlives a cycle (the tip-up's push direction, the planned deceleration,
the thrust efficiency, the last cycle's modelled thrust) goes in and out through `st`.
"""

from __future__ import annotations

import math

import numpy as np

from edl_core import blas
from edl_core.jit import dcm_of, njit

from .entry_kernel import numpy_sum

# the cycle's law (the returned code; control_descent maps it to its diag's "mode")
LAW_CONSTANT_VELOCITY, LAW_TIP_UP, LAW_GRAVITY_TURN = 0, 1, 2

# st: the controller state carried between cycles
ST_ETA, ST_AXIAL_PREV, ST_A_REF, ST_A_REF_SET, ST_PUSH_E, ST_PUSH_N, ST_PUSH_SET, N_ST = range(8)

# par: parameters, in the units of the loader (SI, angles in rad), and numbers of them the
# numpy form computes with Python's math once per call (the same values each time)
(
    P_KP_OVER_KD, P_KD, P_MAX_SLEW, P_HGAIN, P_VGAIN, P_GATE_SPEED, P_TAN_CV_TILT,
    P_GATE_ALT, P_MIN_DEC, P_MAX_DEC, P_SPEED_GAIN, P_MIN_DIR_SPEED, P_SIN_GT_TILT,
    P_COS_GT_TILT, P_GT_TILT, P_TIP_MIN_HSPEED, P_SIN_TIP, P_COS_TIP, P_TIP_THROTTLE,
    P_TE_MIN_FRACTION, P_AXIAL_PER_DUTY, P_TE_MIN, P_TE_MAX, P_TE_TC, P_MIN_COS_TILT,
    P_MAX_DUTY, P_GM, N_PAR,
) = range(28)  # fmt: skip

# out: the diagnostics of the cycle
(
    O_V_REF, O_A_REF, O_MOMENT_SCALE, O_THROTTLE, O_THROTTLE_LIMITED, O_THRUST_REQUEST,
    O_MOMENT_Y, O_MOMENT_Z, O_ETA, O_DIR_E, O_DIR_N, O_DIR_U, O_POINTING_ERROR, O_TILT,
    O_AXIAL, N_OUT,
) = range(16)  # fmt: skip


@njit(error_model="numpy")
def _norm(x: np.ndarray) -> float:
    """edl_core.rotation.norm: sqrt of numpy's x @ x."""
    return math.sqrt(blas.dot(x.shape[0], x, x))


@njit
def _pymax(a: float, b: float) -> float:
    """Python's max(a, b)."""
    return b if b > a else a


@njit
def _pymin(a: float, b: float) -> float:
    """Python's min(a, b)."""
    return b if b < a else a


@njit
def _clip(x: float, lo: float, hi: float) -> float:
    """np.clip of a float (a NaN, a -0.0 pass through)."""
    if x < lo:
        x = lo
    if x > hi:
        x = hi
    return x


@njit
def _np_max_min(a: np.ndarray) -> tuple[float, float]:
    """numpy's a.max() and a.min(): a NaN wins; of equal values (0.0 and -0.0) the later."""
    hi, lo = a[0], a[0]
    for i in range(1, a.shape[0]):
        x = a[i]
        if x >= hi or x != x:
            if hi == hi:
                hi = x
        if x <= lo or x != x:
            if lo == lo:
                lo = x
    return hi, lo


@njit
def _cross(a0, a1, a2, b0, b1, b2, out: np.ndarray) -> None:
    """edl_core.rotation.cross's float operations."""
    out[0] = a1 * b2 - a2 * b1
    out[1] = a2 * b0 - a0 * b2
    out[2] = a0 * b1 - a1 * b0


@njit(error_model="numpy")  # a degenerate state divides by zero as numpy does: NaN, no raise
def enu_in_body(r: np.ndarray, R: np.ndarray, up_body: np.ndarray, E: np.ndarray) -> None:
    """control_model.enu_in_body into E (columns east, north, up, body components)."""
    n_up = _norm(up_body)
    up = np.empty(3)
    for i in range(3):
        up[i] = up_body[i] / n_up
    em = np.empty(3)
    _cross(0.0, 0.0, 1.0, r[0], r[1], r[2], em)  # the MCI spin axis cross r
    n_em = _norm(em)
    for i in range(3):
        em[i] = em[i] / n_em
    east = np.empty(3)
    blas.vecmat(em, R, east)  # R.T @ x
    d = blas.dot(3, east, up)
    for i in range(3):
        east[i] = east[i] - d * up[i]
    n_e = _norm(east)
    for i in range(3):
        east[i] /= n_e
    north = np.empty(3)
    _cross(up[0], up[1], up[2], east[0], east[1], east[2], north)
    for i in range(3):
        E[i, 0], E[i, 1], E[i, 2] = east[i], north[i], up[i]


@njit(error_model="numpy")
def descent_cycle(
    cv: bool,
    tip_up: bool,
    q: np.ndarray,
    r: np.ndarray,
    up_body: np.ndarray,
    v: np.ndarray,
    altitude: float,
    f_body: np.ndarray,
    w: np.ndarray,
    m: float,
    J: np.ndarray,
    dt: float,
    P: np.ndarray,
    neg_b0: np.ndarray,
    par: np.ndarray,
    st: np.ndarray,
    duty: np.ndarray,
    out: np.ndarray,
) -> int:
    """One powered (`tip_up`: in its tip-up) or constant-velocity (`cv`) cycle of
    DescentControl.update into `duty` and `out`, its state `st` updated; returns the law
    flown (LAW_*)."""
    # R = body_dcm(q): the quaternion renormalised first
    nq = _norm(q)
    qn = np.empty(4)
    for i in range(4):
        qn[i] = q[i] / nq
    R = dcm_of(qn)
    E = np.empty((3, 3))
    enu_in_body(r, R, up_body, E)
    g = par[P_GM] / blas.dot(3, r, r)
    t_enu = np.empty(3)
    if cv:  # _constant_velocity
        law = LAW_CONSTANT_VELOCITY
        a_h = np.empty(2)
        a_h[0], a_h[1] = -par[P_HGAIN] * v[0], -par[P_HGAIN] * v[1]
        vert = _pymax(g + par[P_VGAIN] * (-par[P_GATE_SPEED] - v[2]), 0.0)
        h_max = vert * par[P_TAN_CV_TILT]
        nh = _norm(a_h)
        if nh > h_max:
            k = h_max / nh
            a_h[0], a_h[1] = a_h[0] * k, a_h[1] * k
        if vert > 0:
            vec = np.empty(3)
            vec[0], vec[1], vec[2] = a_h[0], a_h[1], vert
            nv = _norm(vec)
            for i in range(3):
                t_enu[i] = vec[i] / nv
        else:
            t_enu[0], t_enu[1], t_enu[2] = 0.0, 0.0, 1.0
        val = vert
    elif tip_up:  # _tip_up
        law = LAW_TIP_UP
        if st[ST_PUSH_SET] == 0.0:
            push = np.empty(2)
            vh = np.empty(2)
            vh[0], vh[1] = v[0], v[1]
            if _norm(vh) > par[P_TIP_MIN_HSPEED]:
                push[0], push[1] = -vh[0], -vh[1]
            else:  # no drift: tilt further the way the thrust axis already leans
                ax = np.empty(3)
                ax[0], ax[1], ax[2] = -1.0, 0.0, 0.0
                lean = np.empty(3)
                blas.vecmat(ax, E, lean)  # E.T @ (-1, 0, 0)
                push[0], push[1] = lean[0], lean[1]
                if _norm(push) < 1e-6:
                    push[0], push[1] = 1.0, 0.0
            npush = _norm(push)
            st[ST_PUSH_E], st[ST_PUSH_N] = push[0] / npush, push[1] / npush
            st[ST_PUSH_SET] = 1.0
        t_enu[0] = st[ST_PUSH_E] * par[P_SIN_TIP]
        t_enu[1] = st[ST_PUSH_N] * par[P_SIN_TIP]
        t_enu[2] = par[P_COS_TIP]
        val = par[P_TIP_THROTTLE]
    else:  # _gravity_turn
        law = LAW_GRAVITY_TURN
        V, h = _norm(v), altitude
        hg, vg = par[P_GATE_ALT], par[P_GATE_SPEED]
        if st[ST_A_REF_SET] == 0.0:  # planned once; at or below the gate: the hardest
            a = (V * V - vg * vg) / (2.0 * (h - hg)) if h > hg else math.inf
            st[ST_A_REF] = _clip(a, par[P_MIN_DEC], par[P_MAX_DEC])
            st[ST_A_REF_SET] = 1.0
        a_ref = st[ST_A_REF]
        above = h > hg
        v_ref = math.sqrt(vg * vg + 2.0 * a_ref * _pymax(h - hg, 0.0))
        s = _pymax(-v[2], 0.0) / V if V > 0.0 else 0.0
        ff = a_ref * V / v_ref if above else 0.0
        val = s * (g + ff) + par[P_SPEED_GAIN] * (V - v_ref)
        out[O_V_REF], out[O_A_REF] = v_ref, a_ref
        if V > par[P_MIN_DIR_SPEED]:  # limit_tilt(-v, max_gravity_turn_tilt)
            nv = np.empty(3)
            for i in range(3):
                nv[i] = -v[i]
            hv = np.empty(2)
            hv[0], hv[1] = nv[0], nv[1]
            hn = _norm(hv)
            tilt = math.atan2(hn, nv[2])
            if tilt <= par[P_GT_TILT]:
                n3 = _norm(nv)
                for i in range(3):
                    t_enu[i] = nv[i] / n3
            else:
                t_enu[0] = hv[0] / hn * par[P_SIN_GT_TILT]
                t_enu[1] = hv[1] / hn * par[P_SIN_GT_TILT]
                t_enu[2] = par[P_COS_GT_TILT]
        else:
            t_enu[0], t_enu[1], t_enu[2] = 0.0, 0.0, 1.0
    t_b = np.empty(3)
    blas.gemv(E, t_enu, t_b)
    cos_err = -t_b[0]  # thrust axis (-x) against the desired direction
    cos_tilt = -E[0, 2]  # thrust axis against the local up
    # _estimate_thrust
    prev = st[ST_AXIAL_PREV]
    enough = prev >= par[P_TE_MIN_FRACTION] * par[P_AXIAL_PER_DUTY]
    finite = math.isfinite(f_body[0]) and math.isfinite(f_body[1]) and math.isfinite(f_body[2])
    if enough and finite:
        ratio = -f_body[0] * m / prev
        meas = _clip(ratio, par[P_TE_MIN], par[P_TE_MAX])
        st[ST_ETA] += _pymin(dt / par[P_TE_TC], 1.0) * (meas - st[ST_ETA])
    eta = st[ST_ETA]
    full = par[P_AXIAL_PER_DUTY] * eta
    if law == LAW_TIP_UP:
        u_req = val
    elif law == LAW_GRAVITY_TURN:
        u_req = m * val * _pymax(cos_err, 0.0) / full
    else:
        u_req = m * val / _pymax(cos_tilt, par[P_MIN_COS_TILT]) / full
    # _attitude: pointing_error(-t_b), the rate-limited PD, the torque
    x = np.empty(3)
    for i in range(3):
        x[i] = -t_b[i]
    nx = _norm(x)
    d = np.empty(3)
    for i in range(3):
        d[i] = x[i] / nx
    axis = np.empty(3)
    axis[0], axis[1], axis[2] = 0.0, -d[2], d[1]
    s_ax = _norm(axis)
    ang = math.atan2(s_ax, d[0])
    phi = np.empty(3)
    if s_ax < 1e-12:
        phi[0], phi[1], phi[2] = 0.0, 0.0, 0.0
        if not d[0] > 0:
            phi[1] = np.pi
    else:
        for i in range(3):
            phi[i] = axis[i] / s_ax * ang
    w_cmd = np.empty(3)
    for i in range(3):
        w_cmd[i] = par[P_KP_OVER_KD] * phi[i]
    nw = _norm(w_cmd)
    if nw > par[P_MAX_SLEW]:
        k = par[P_MAX_SLEW] / nw
        for i in range(3):
            w_cmd[i] *= k
    alpha = np.empty(3)
    for i in range(3):
        alpha[i] = par[P_KD] * (w_cmd[i] - w[i])
    alpha[0] = 0.0  # roll left free
    Ja = np.empty(3)
    Jw = np.empty(3)
    blas.gemv(J, alpha, Ja)
    blas.gemv(J, w, Jw)
    c = np.empty(3)
    _cross(w[0], w[1], w[2], Jw[0], Jw[1], Jw[2], c)
    moment = np.empty(2)
    moment[0], moment[1] = Ja[1] + c[1], Ja[2] + c[2]
    # allocate_engines
    max_duty = par[P_MAX_DUTY]
    n = P.shape[0]
    delta = np.empty(n)
    blas.gemv(P, moment, delta)
    dmax, dmin = _np_max_min(delta)
    span = dmax - dmin
    scale = 1.0 if span <= max_duty else max_duty / span
    for i in range(n):
        delta[i] = delta[i] * scale
    dmax, dmin = _np_max_min(delta)
    u = _pymin(_pymax(u_req, -dmin), max_duty - dmax)
    for i in range(n):
        duty[i] = _clip(u + delta[i], 0.0, max_duty)
    out[O_MOMENT_SCALE], out[O_THROTTLE] = scale, u
    out[O_THROTTLE_LIMITED] = 1.0 if abs(u - u_req) > 1e-9 else 0.0
    out[O_THRUST_REQUEST] = u_req * full
    out[O_MOMENT_Y], out[O_MOMENT_Z] = moment[0], moment[1]
    out[O_ETA] = eta
    out[O_DIR_E], out[O_DIR_N], out[O_DIR_U] = t_enu[0], t_enu[1], t_enu[2]
    out[O_POINTING_ERROR] = _norm(phi)
    out[O_TILT] = math.acos(_clip(cos_tilt, -1.0, 1.0))
    return law


@njit
def after_duties(neg_b0: np.ndarray, duty: np.ndarray) -> tuple[float, float]:
    """(-B[0] @ duty, duty.sum()) as numpy gives them: the modelled axial thrust of the
    duties and their sum."""
    return blas.dot(duty.shape[0], neg_b0, duty), numpy_sum(duty)


def warm_up() -> None:
    """Compile (or load from the cache) the kernels now, on throwaway arrays (only their
    types matter to the compiler; one call per law, none dividing by zero: a unit thrust
    efficiency, a position off the spin axis, an up not along it)."""
    q, r, up, z3 = (
        np.array([0.0, 0.0, 0.0, 1.0]),
        np.array([1.0, 0.0, 0.0]),
        -np.eye(3)[0],
        np.zeros(3),
    )
    for cv, tip in ((True, False), (False, True), (False, False)):
        st = np.zeros(N_ST)
        st[ST_ETA] = 1.0
        descent_cycle(
            cv, tip, q, r, up, z3, 1.0, z3, z3, 1.0, np.eye(3), 1.0, np.ones((12, 2)),
            np.ones(12), np.ones(N_PAR), st, np.zeros(12), np.zeros(N_OUT),
        )  # fmt: skip
    after_duties(np.ones(12), np.zeros(12))
