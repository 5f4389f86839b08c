"""The truth snapshot a cycle publishes (edl_core.contract.Truth), from the train's packed
state and the right-hand side's diagnostics at that state."""

from __future__ import annotations

import math

import numpy as np

from edl_core import blas
from edl_core.contract import BodyTruth, LineTruth, Truth
from edl_core.frames import mci_to_fixed
from edl_core.jit import dot3, fma, njit
from edl_core.rotation import quat_from_dcm

from . import dynamics as dyn
from .model import DB_PX, DB_SOLVED
from .train import Environment, Train


@njit(error_model="numpy")  # a diverged state divides by zero as numpy does: NaN, no raise
def _enu_rows(
    y: np.ndarray,
    b_off: np.ndarray,
    rigid: np.ndarray,  # [nb] 1 (or True) = 6-DOF: Model.b_rigid
    diag_b: np.ndarray,
    M: np.ndarray,
    qn: np.ndarray,
    om: float,
    origin: np.ndarray,
    ground_radius: float,
    rows: np.ndarray,
    enu: np.ndarray,
) -> None:
    """Every body's MCI state into rows (r, v, q, w; a 3-DOF body: identity attitude, no
    rate; the massless junction: its solved point) and its site-ENU state into enu
    (position, ground-relative velocity, attitude quaternion, height above the ground
    sphere). M: MCI -> ENU components at t; qn: its quaternion.

    The arithmetic of the numpy form it replaces, element by element: the matrix
    products as numpy's BLAS forms them for (nb, 3) @ (3, 3) (fused multiply-adds left
    to right; for one row, numpy's matrix-vector form: the middle term last), the
    quaternion norms summed left to right, |r|^2 as np.einsum sums it ((x^2 + z^2) + y^2).
    tests/unit/test_probe.py holds it equal to that form."""
    nb = rows.shape[0]
    for i in range(nb):
        o = b_off[i]
        for k in range(6):
            rows[i, k] = y[o + k]
        if rigid[i]:
            for k in range(7):
                rows[i, 6 + k] = y[o + 6 + k]
        else:
            for k in range(7):
                rows[i, 6 + k] = 1.0 if k == 3 else 0.0
        if diag_b[i, DB_SOLVED] == 1.0:  # the massless junction: its solved point
            for k in range(6):
                rows[i, k] = diag_b[i, DB_PX + k]
    for i in range(nb):
        r0, r1, r2 = rows[i, 0], rows[i, 1], rows[i, 2]
        v0 = rows[i, 3] + om * r1  # v - (0, 0, omega) x r
        v1 = rows[i, 4] - om * r0
        v2 = rows[i, 5]
        for j in range(3):
            m0, m1, m2 = M[j, 0], M[j, 1], M[j, 2]
            if nb == 1:
                p = fma(r2, m2, fma(r0, m0, r1 * m1))
                w = fma(v2, m2, fma(v0, m0, v1 * m1))
            else:
                p = dot3(r0, r1, r2, m0, m1, m2)
                w = dot3(v0, v1, v2, m0, m1, m2)
            enu[i, j] = p - origin[j]
            enu[i, 3 + j] = w
        ax, ay, az, aw = qn[0], qn[1], qn[2], qn[3]
        bx, by, bz, bw = rows[i, 6], rows[i, 7], rows[i, 8], rows[i, 9]
        q0 = aw * bx + bw * ax + ay * bz - az * by
        q1 = aw * by + bw * ay + az * bx - ax * bz
        q2 = aw * bz + bw * az + ax * by - ay * bx
        q3 = aw * bw - ax * bx - ay * by - az * bz
        n = np.sqrt(((q0 * q0 + q1 * q1) + q2 * q2) + q3 * q3)
        enu[i, 6], enu[i, 7], enu[i, 8], enu[i, 9] = q0 / n, q1 / n, q2 / n, q3 / n
        enu[i, 10] = np.sqrt((r0 * r0 + r2 * r2) + r1 * r1) - ground_radius


@njit(error_model="numpy")
def _turn_and_rows(
    c: float,
    s: float,
    A: np.ndarray,
    y: np.ndarray,
    b_off: np.ndarray,
    rigid: np.ndarray,
    diag_b: np.ndarray,
    om: float,
    origin: np.ndarray,
    ground_radius: float,
    rows: np.ndarray,
    enu: np.ndarray,
) -> None:
    """truth_snapshot's frame turn and rows in one call: M = A @ rot_z (the rotation's
    cosine and sine from numpy, as edl_core.frames.rot_z takes them; the product numpy's
    dgemm, edl_core.blas), its quaternion as edl_core.rotation.quat_from_dcm forms it (the
    same float operations, the norm numpy's dot product), then _enu_rows."""
    C = np.empty((3, 3))
    C[0, 0], C[0, 1], C[0, 2] = c, -s, 0.0
    C[1, 0], C[1, 1], C[1, 2] = s, c, 0.0
    C[2, 0], C[2, 1], C[2, 2] = 0.0, 0.0, 1.0
    M = np.empty((3, 3))
    blas.gemm(A, C, M, False)
    r00, r01, r02 = M[0, 0], M[0, 1], M[0, 2]
    r10, r11, r12 = M[1, 0], M[1, 1], M[1, 2]
    r20, r21, r22 = M[2, 0], M[2, 1], M[2, 2]
    q = np.empty(4)
    tr = (r00 + r11) + r22
    if tr > 0:
        w = 2.0 * math.sqrt(tr + 1.0)
        q[0], q[1], q[2], q[3] = (r21 - r12) / w, (r02 - r20) / w, (r10 - r01) / w, 0.25 * w
    elif r00 > r11 and r00 > r22:
        w = 2.0 * math.sqrt(1.0 + r00 - r11 - r22)
        q[0], q[1], q[2], q[3] = 0.25 * w, (r01 + r10) / w, (r02 + r20) / w, (r21 - r12) / w
    elif r11 > r22:
        w = 2.0 * math.sqrt(1.0 + r11 - r00 - r22)
        q[0], q[1], q[2], q[3] = (r01 + r10) / w, 0.25 * w, (r12 + r21) / w, (r02 - r20) / w
    else:
        w = 2.0 * math.sqrt(1.0 + r22 - r00 - r11)
        q[0], q[1], q[2], q[3] = (r02 + r20) / w, (r12 + r21) / w, 0.25 * w, (r10 - r01) / w
    if q[3] < 0:
        for i in range(4):
            q[i] = -q[i]
    n = math.sqrt(blas.dot(4, q, q))
    for i in range(4):
        q[i] = q[i] / n
    _enu_rows(y, b_off, rigid, diag_b, M, q, om, origin, ground_radius, rows, enu)


def _state_rows(
    train: Train, y: np.ndarray, model: dyn.Model, diag_b: np.ndarray, env: Environment, t: float
) -> tuple[np.ndarray, np.ndarray]:
    """Every body's MCI rows (r, v, q, w: 13) and site-ENU rows (position, velocity,
    quaternion, height: 11) at (t, y) (_turn_and_rows, or _enu_rows for ENU axes of
    another array type)."""
    pl = env.planet
    A = env.enu_axes
    nb = len(train.bodies)
    rows = np.empty((nb, 13))
    enu = np.empty((nb, 11))  # P_enu, V_enu, Q_enu, agl
    if type(A) is np.ndarray and A.dtype == np.float64 and A.flags.c_contiguous:
        # as M = A @ mci_to_fixed(pl, t) (MCI -> ENU components at t), its quat_from_dcm
        # and _enu_rows: one call
        ang = -pl.rotation_rate * t
        _turn_and_rows(
            float(np.cos(ang)), float(np.sin(ang)), A, y, model.b_off, model.b_rigid, diag_b,
            pl.rotation_rate, env.origin_enu, env.ground_radius, rows, enu,
        )  # fmt: skip
    else:
        M = A @ mci_to_fixed(pl, t)
        _enu_rows(
            y, model.b_off, model.b_rigid, diag_b, M, quat_from_dcm(M), pl.rotation_rate,
            env.origin_enu, env.ground_radius, rows, enu,
        )  # fmt: skip
    return rows, enu


def _body_truth(b, i: int, rows: np.ndarray, enu: np.ndarray, aoa, mach, qbar, aero) -> BodyTruth:
    """Body i's BodyTruth from the snapshot's rows (_state_rows) and its aerodynamic
    figures: the contract's dataclass filled field by field in its order, without the
    constructor's call (its __post_init__ only makes `parts` a tuple); the arrays are
    views into the rows."""
    bt = object.__new__(BodyTruth)
    bt.__dict__.update(
        name=b.name,
        dof=6 if b.rigid else 3,
        parts=tuple(b.parts),
        cg_station=b.cg.copy(),
        position=rows[i, 0:3],
        velocity=rows[i, 3:6],
        orientation=rows[i, 6:10],
        angular_velocity=rows[i, 10:13],
        position_enu=enu[i, 0:3],
        velocity_enu=enu[i, 3:6],
        orientation_enu=enu[i, 6:10],
        altitude_agl=float(enu[i, 10]),
        mass=b.mass,
        total_aoa=aoa,
        mach=mach,
        dynamic_pressure=qbar,
        aero_force=aero,
    )
    return bt


# the aerodynamic force of a body in a motion snapshot: not evaluated (read-only, shared)
_NOT_EVALUATED = np.full(3, math.nan)
_NOT_EVALUATED.setflags(write=False)
_NO_DIAG: dict[tuple, np.ndarray] = {}  # zero diagnostics by shape (only read)


def motion_snapshot(
    train: Train,
    y: np.ndarray,
    model: dyn.Model,
    diag_b: np.ndarray,
    env: Environment,
    t: float,
    cycle: int,
    radar_power: bool,
) -> Truth:
    """The bodies' motion at (t, y) as truth_snapshot gives it (the same rows, the same
    bits), without what only the right-hand side's diagnostics hold: no lines; each body's
    angle of attack, Mach, dynamic pressure and aerodynamic force NaN; the wind and the
    density NaN; and without the massless junction (a point solved from its lines'
    balance, not a body that moves by itself: its point is a diagnostic). For a reader of
    the bodies' motion alone (a powered radar in a run that records nothing). diag_b is
    not read (every row from the state)."""
    key = diag_b.shape
    none = _NO_DIAG.get(key)
    if none is None:
        none = _NO_DIAG[key] = np.zeros(key)  # no row marked solved: all from y
    rows, enu = _state_rows(train, y, model, none, env, t)
    jn = model.jn
    skip = int(jn[1]) if int(jn[1]) >= 0 and int(jn[0]) != dyn.JN_MASS else -1
    nan = math.nan
    bodies = [
        _body_truth(b, i, rows, enu, nan, nan, nan, _NOT_EVALUATED)
        for i, b in enumerate(train.bodies)
        if i != skip
    ]
    return Truth(cycle, t, str(train.configuration), bodies, [], radar_power, _NOT_EVALUATED, nan)


def truth_snapshot(
    train: Train,
    y: np.ndarray,
    model: dyn.Model,
    diag_b: np.ndarray,
    diag_l: np.ndarray,
    env: Environment,
    t: float,
    cycle: int,
    radar_power: bool,
) -> Truth:
    """Truth at (t, y), all bodies at once; diag_b/diag_l hold the right-hand side's
    diagnostics at that state (aero angles, tensions; diag_l[:, 2] the peak tensions of
    the cycle that ended)."""
    rows, enu = _state_rows(train, y, model, diag_b, env, t)
    dbl = diag_b.tolist()
    bodies = []
    for i, b in enumerate(train.bodies):
        db = dbl[i]
        aero = diag_b[i, dyn.DB_FX : dyn.DB_FZ + 1].copy()
        bodies.append(
            _body_truth(b, i, rows, enu, db[dyn.DB_ALPHA], db[dyn.DB_MACH], db[dyn.DB_QBAR], aero)
        )
    lines = []
    dll = diag_l.tolist()
    for i, ln in enumerate(train.lines):
        T, L, peak = dll[i]
        lt = object.__new__(LineTruth)
        lt.__dict__.update(
            name=ln.name,
            body_a=ln.body_a,
            body_b=ln.body_b,
            tension=T,
            length=L,
            unstretched_length=ln.unstretched_length,
            slack=bool(L <= ln.unstretched_length),
            peak_tension=max(peak, T),
        )
        lines.append(lt)
    return Truth(
        cycle,
        t,
        str(train.configuration),
        bodies,
        lines,
        radar_power,
        env.winds.at(bodies[0].altitude_agl),
        float(diag_b[0, dyn.DB_RHO]),
    )
