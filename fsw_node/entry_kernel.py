"""The entry attitude control's cycle, compiled (edl_core.jit; EDL_NO_JIT=1 runs it as
plain Python): the law and frames are control_entry.py's (module doc there); this is its
allocation-free form, one call per 50 ms cycle.

Each step is the arithmetic of the numpy form it replaces, in the same order, so the
on-times are the same to the last bit (tests/unit/test_entry_kernel.py):
- 3x3 products and dot products as numpy's (OpenBLAS: fused multiply-adds, left to
  right; edl_core.jit.fma);
- norms as edl_core.rotation.norm (the square root of that dot product);
- the rotation angle and the pointing angle through libm's acos and atan2. numpy's own
  np.arccos and np.arctan2 are not libm's on every CPU: on one with AVX-512 they run
  vectorised code that differs from libm in the last bit in about 1 case in 10 (elsewhere
  they are libm's). So before this kernel the entry control's last bits already depended
  on the CPU; the kernel gives libm's on all. The nominal and drop runs' bags are the
  same bytes as with numpy's (on such a CPU); a dispersed case may differ where an error
  one bit away sits exactly on a deadband edge.

Divisions follow numpy's error model (a zero norm gives NaN or inf, as the array code
did, not an exception).

Arrays (all float64 unless said):
- `par`: the control parameters, indices P_* below;
- `st`: the carried state: ST_HOLD (an inertial hold attitude is set), ST_ATM (drag has
  been sensed), ST_TARGET..+3 the rate target of each axis's running pulse train [rad/s]
  (NaN: none);
- `R_hold`: the held attitude, body -> MCI (3, 3);
- `gidx` (int64, (3, 2, 2)): per axis and sign (+, -) the thrusters of its group (-1:
  unused slot); `gtq` ((3, 2)): the group's on-axis torque [N m].
"""

from __future__ import annotations

import math

import numpy as np

from edl_core.jit import dot3, fma, njit

P_DB_VAC, P_RATE_DB_VAC, P_DB_ATM, P_RATE_DB_ATM = 0, 1, 2, 3
P_DRIFT, P_DRAG, P_MIN_ON = 4, 5, 6
P_RES = 7  # 3: rate change of the shortest pulse per axis [rad/s]
P_JDIAG = 10  # 3: principal inertias [kg m^2]
N_PAR = 13
ST_HOLD, ST_ATM, ST_TARGET = 0, 1, 2
N_ST = 5

# Numerical thresholds (not physical): as edl_core.rotation.rotation_vector and
# control_model.pointing_error
_SMALL_SINE = 1e-12
_SMALL_ANGLE = 1e-6
_TINY_DIAG = 1e-30


@njit(error_model="numpy")
def body_dcm_into(q: np.ndarray, R: np.ndarray) -> None:
    """control_model.body_dcm: the renormalised quaternion's rotation, body -> MCI."""
    n = math.sqrt(fma(q[3], q[3], fma(q[2], q[2], fma(q[1], q[1], q[0] * q[0]))))
    x, y, z, w = q[0] / n, q[1] / n, q[2] / n, q[3] / n
    R[0, 0] = 1.0 - 2.0 * (y * y + z * z)
    R[0, 1] = 2.0 * (x * y - z * w)
    R[0, 2] = 2.0 * (x * z + y * w)
    R[1, 0] = 2.0 * (x * y + z * w)
    R[1, 1] = 1.0 - 2.0 * (x * x + z * z)
    R[1, 2] = 2.0 * (y * z - x * w)
    R[2, 0] = 2.0 * (x * z - y * w)
    R[2, 1] = 2.0 * (y * z + x * w)
    R[2, 2] = 1.0 - 2.0 * (x * x + y * y)


@njit(error_model="numpy")
def _rotation_vector_of_rt_h(R: np.ndarray, H: np.ndarray, out: np.ndarray) -> None:
    """edl_core.rotation.rotation_vector(R.T @ H) into out."""
    M = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            M[i, j] = dot3(R[0, i], R[1, i], R[2, i], H[0, j], H[1, j], H[2, j])
    c = 0.5 * ((M[0, 0] + M[1, 1]) + M[2, 2] - 1.0)
    if c > 1.0:  # np.clip's order: a NaN passes through
        c = 1.0
    if c < -1.0:
        c = -1.0
    ang = math.acos(c)
    v0, v1, v2 = M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]
    s = math.sqrt(dot3(v0, v1, v2, v0, v1, v2))
    if s < _SMALL_SINE:
        if ang < _SMALL_ANGLE:
            out[0], out[1], out[2] = 0.5 * v0, 0.5 * v1, 0.5 * v2
            return
        # near 180 deg: the axis from the symmetric part 0.5 (M + I)
        k, best = 0, 0.5 * (M[0, 0] + 1.0)
        for i in (1, 2):
            d = 0.5 * (M[i, i] + 1.0)
            if d > best:  # np.argmax: the first of equal maxima
                k, best = i, d
        sq = math.sqrt(max(best, _TINY_DIAG))
        a0 = 0.5 * (M[0, k] + (1.0 if k == 0 else 0.0)) / sq
        a1 = 0.5 * (M[1, k] + (1.0 if k == 1 else 0.0)) / sq
        a2 = 0.5 * (M[2, k] + (1.0 if k == 2 else 0.0)) / sq
        na = math.sqrt(dot3(a0, a1, a2, a0, a1, a2))
        out[0], out[1], out[2] = a0 / na * ang, a1 / na * ang, a2 / na * ang
        return
    out[0], out[1], out[2] = v0 / s * ang, v1 / s * ang, v2 / s * ang


@njit(error_model="numpy")
def _pointing_error_of_rt_v(R: np.ndarray, v0: float, v1: float, v2: float, out: np.ndarray):
    """control_model.pointing_error(R.T @ v) into out."""
    x0 = dot3(R[0, 0], R[1, 0], R[2, 0], v0, v1, v2)
    x1 = dot3(R[0, 1], R[1, 1], R[2, 1], v0, v1, v2)
    x2 = dot3(R[0, 2], R[1, 2], R[2, 2], v0, v1, v2)
    n = math.sqrt(dot3(x0, x1, x2, x0, x1, x2))
    d0, d1, d2 = x0 / n, x1 / n, x2 / n
    a1, a2 = -d2, d1  # e_x cross d
    s = math.sqrt(dot3(0.0, a1, a2, 0.0, a1, a2))
    ang = math.atan2(s, d0)
    if s < _SMALL_SINE:
        out[0], out[2] = 0.0, 0.0
        out[1] = 0.0 if d0 > 0 else math.pi
        return
    out[0], out[1], out[2] = 0.0 / s * ang, a1 / s * ang, a2 / s * ang


@njit(error_model="numpy")
def attitude_error_into(
    q: np.ndarray,
    v: np.ndarray,
    r: np.ndarray,
    omega: np.ndarray,
    in_atm: bool,
    R_hold: np.ndarray,
    R: np.ndarray,
    out: np.ndarray,
) -> None:
    """EntryAttitudeControl.attitude_error into out; R is scratch (3, 3)."""
    body_dcm_into(q, R)
    if not in_atm:
        _rotation_vector_of_rt_h(R, R_hold, out)
        return
    # v - omega x r, as edl_core.rotation.cross
    c0 = omega[1] * r[2] - omega[2] * r[1]
    c1 = omega[2] * r[0] - omega[0] * r[2]
    c2 = omega[0] * r[1] - omega[1] * r[0]
    _pointing_error_of_rt_v(R, v[0] - c0, v[1] - c1, v[2] - c2, out)


@njit
def axis_rate_change(theta: float, w: float, att_db: float, rate_db: float, drift: float):
    """Phase-plane switching for one axis: the rate change [rad/s] to command, 0 for none.

    theta [rad] attitude error (positive: turn positively), w [rad/s] body rate about the
    axis, att_db [rad] and rate_db [rad/s] the deadbands, drift [rad/s] the return rate.
    """
    for sign in (1.0, -1.0):
        if sign * theta > att_db:
            ws = sign * w
            if ws < 0.5 * drift or ws > rate_db:
                return sign * drift - w
            return 0.0
    if abs(w) > rate_db:
        return -w
    return 0.0


@njit(error_model="numpy")
def entry_cycle(
    q: np.ndarray,
    v: np.ndarray,
    r: np.ndarray,
    f: np.ndarray,
    w: np.ndarray,
    omega: np.ndarray,
    dt: float,
    par: np.ndarray,
    st: np.ndarray,
    R_hold: np.ndarray,
    gidx: np.ndarray,
    gtq: np.ndarray,
    was_on: np.ndarray,
    R: np.ndarray,
    theta: np.ndarray,
    on: np.ndarray,
) -> tuple[int, int, float]:
    """One cycle of EntryAttitudeControl.update: on-times [s] into `on` (n thrusters),
    the attitude error into `theta`; `st`, `R_hold` and `was_on` carried. Returns (the
    thrusters on this cycle, new firings, summed on-time [s])."""
    if st[ST_HOLD] == 0.0:
        body_dcm_into(q, R_hold)
        st[ST_HOLD] = 1.0
    if st[ST_ATM] == 0.0 and math.sqrt(dot3(f[0], f[1], f[2], f[0], f[1], f[2])) > par[P_DRAG]:
        st[ST_ATM] = 1.0
    in_atm = st[ST_ATM] != 0.0
    attitude_error_into(q, v, r, omega, in_atm, R_hold, R, theta)
    if in_atm:
        db, rate_db = par[P_DB_ATM], par[P_RATE_DB_ATM]
    else:
        db, rate_db = par[P_DB_VAC], par[P_RATE_DB_VAC]
    n = on.shape[0]
    for i in range(n):
        on[i] = 0.0
    for i in range(3):
        tgt = st[ST_TARGET + i]
        res = par[P_RES + i]
        dw = 0.0
        if not math.isnan(tgt):  # a pulse train runs until its target rate
            dw = tgt - w[i]
            if abs(dw) <= res:
                dw, tgt = 0.0, math.nan
        if math.isnan(tgt):
            dw = axis_rate_change(theta[i], w[i], db, rate_db, par[P_DRIFT])
            if abs(dw) > res:
                tgt = w[i] + dw
        st[ST_TARGET + i] = tgt
        # control_model.rcs_on_times
        h = par[P_JDIAG + i] * dw  # [N m s]
        if h == 0.0:
            continue
        g = 0 if h > 0 else 1
        tq = abs(h) / gtq[i, g]
        t = dt if dt < tq else tq  # Python's min(tq, dt)
        if t >= par[P_MIN_ON]:
            for s in range(gidx.shape[2]):
                j = gidx[i, g, s]
                if j >= 0:
                    on[j] += t
    n_on, new = 0, 0
    for i in range(n):
        if on[i] > dt:  # np.minimum(on, dt) (a NaN passes through)
            on[i] = dt
        now = on[i] > 0.0
        if now:
            n_on += 1
            if not was_on[i]:
                new += 1
        was_on[i] = now
    return n_on, new, numpy_sum(on)


@njit
def numpy_sum(a: np.ndarray) -> float:
    """numpy's float64 sum of a contiguous array of up to 128 elements (eight partial sums
    from 8 elements on, added in a fixed tree; a plain running sum below 8; numpy splits
    longer arrays in halves, which this does not: the entry control sums 8 on-times)."""
    assert a.shape[0] <= 128
    n = a.shape[0]
    if n < 8:
        s = 0.0
        for i in range(n):
            s += a[i]
        return s
    r = a[:8].copy()
    i = 8
    while i + 8 <= n:
        for j in range(8):
            r[j] += a[i + j]
        i += 8
    s = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    while i < n:
        s += a[i]
        i += 1
    return s


def warm_up() -> None:
    """Compile (or load from the cache) the kernels now, on throwaway arrays (only their
    types matter to the compiler)."""
    q, z3, R = np.array([0.0, 0.0, 0.0, 1.0]), np.zeros(3), np.eye(3)
    st = np.zeros(N_ST)
    gidx = np.full((3, 2, 2), -1, dtype=np.int64)
    entry_cycle(
        q, z3, z3, z3, z3, z3, 1.0, np.ones(N_PAR), st, np.eye(3), gidx, np.ones((3, 2)),
        np.zeros(8, dtype=np.bool_), R, np.zeros(3), np.zeros(8),
    )  # fmt: skip
