"""The truth snapshot a cycle publishes (edl_core.contract.Truth), from the train's packed
state and the right-hand side's diagnostics at that state."""

from __future__ import annotations

import numpy as np

from edl_core.contract import BodyTruth, LineTruth, Truth
from edl_core.frames import mci_to_fixed
from edl_core.rotation import quat_from_dcm

from . import dynamics as dyn
from .train import Environment, Train

_IDENTITY_RATES = np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])  # 3-DOF: q = identity, w = 0


def _quat_mul_rows(a: np.ndarray, B: np.ndarray) -> np.ndarray:
    """a (x) B[i] for every row of B (scalar-last Hamilton products, as quat_mul)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = B[:, 0], B[:, 1], B[:, 2], B[:, 3]
    out = np.empty((len(B), 4))
    out[:, 0] = aw * bx + bw * ax + ay * bz - az * by
    out[:, 1] = aw * by + bw * ay + az * bx - ax * bz
    out[:, 2] = aw * bz + bw * az + ax * by - ay * bx
    out[:, 3] = aw * bw - ax * bx - ay * by - az * bz
    return out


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
    pl = env.planet
    C = mci_to_fixed(pl, t)
    A = env.enu_axes
    M = A @ C  # MCI -> ENU components at t
    q_n2e = quat_from_dcm(M)
    nb = len(train.bodies)
    rows = np.empty((nb, 13))
    for i, b in enumerate(train.bodies):
        o = int(model.b_off[i])
        rows[i, 0:6] = y[o : o + 6]
        if b.rigid:
            rows[i, 6:13] = y[o + 6 : o + 13]
        else:
            rows[i, 6:13] = _IDENTITY_RATES
        if diag_b[i, dyn.DB_SOLVED] == 1.0:  # the massless junction: its solved point
            rows[i, 0:6] = diag_b[i, dyn.DB_PX : dyn.DB_PX + 6]
    R, V, Q, W = rows[:, 0:3], rows[:, 3:6], rows[:, 6:10], rows[:, 10:13]
    om = pl.rotation_rate
    Vrel = V.copy()
    Vrel[:, 0] += om * R[:, 1]  # v - (0, 0, omega) x r
    Vrel[:, 1] -= om * R[:, 0]
    P_enu = R @ M.T - env.origin_enu
    V_enu = Vrel @ M.T
    Q_enu = _quat_mul_rows(q_n2e, Q)
    Q_enu /= np.linalg.norm(Q_enu, axis=1)[:, None]
    agl = np.sqrt(np.einsum("ij,ij->i", R, R)) - env.ground_radius
    # The contract's dataclasses filled field by field in their order, without the
    # constructors' calls (BodyTruth's __post_init__ only makes `parts` a tuple).
    bodies = []
    agl_l = agl.tolist()
    dbl = diag_b.tolist()
    for i, b in enumerate(train.bodies):
        db = dbl[i]
        bt = object.__new__(BodyTruth)
        bt.__dict__.update(
            name=b.name,
            dof=6 if b.rigid else 3,
            parts=tuple(b.parts),
            cg_station=b.cg.copy(),
            position=R[i],
            velocity=V[i],
            orientation=Q[i],
            angular_velocity=W[i],
            position_enu=P_enu[i],
            velocity_enu=V_enu[i],
            orientation_enu=Q_enu[i],
            altitude_agl=agl_l[i],
            mass=b.mass,
            total_aoa=db[dyn.DB_ALPHA],
            mach=db[dyn.DB_MACH],
            dynamic_pressure=db[dyn.DB_QBAR],
            aero_force=diag_b[i, dyn.DB_FX : dyn.DB_FZ + 1].copy(),
        )
        bodies.append(bt)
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
