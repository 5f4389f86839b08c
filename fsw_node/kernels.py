"""The navigation's numeric kernels, compiled (edl_core.jit; EDL_NO_JIT=1 runs them as
plain Python): one strapdown interval with its covariance propagation, in place; an IMU
interval taken from the IMU's axes through it (`imu_interval`); and what a cycle reads of
the navigated state (`cycle_outputs`).

The equations are navigation.py's (module doc there); this is their allocation-free form.
Phi = I + F dt has only four non-identity blocks, so Phi P Phi^T is formed block by block.
Where navigation.py forms a product with numpy (the mount rotation of the increments,
|r|, |v_rel|), the kernels call numpy's own BLAS (edl_core.blas), so they give its bits.
"""

from __future__ import annotations

import math

import numpy as np

from edl_core import blas
from edl_core.jit import dcm_of, njit

# Numerical threshold (not physical): below this rotation angle [rad] the series form of
# the rotation-vector exponential is used (as edl_core.rotation.quat_from_rotvec).
_SMALL_ANGLE = 1e-8


@njit
def gravity_into(x: float, y: float, z: float, gm: float, req: float, j2: float, g: np.ndarray):
    """The FSW's own gravity model (point mass + J2) at (x, y, z) [m], MCI, into g."""
    r2 = x * x + y * y + z * z
    k = -gm / (r2 * math.sqrt(r2))
    f = 1.5 * j2 * req * req / r2
    zz = 5.0 * z * z / r2
    g[0] = k * x * (1 + f * (1 - zz))
    g[1] = k * y * (1 + f * (1 - zz))
    g[2] = k * z * (1 + f * (3 - zz))


@njit
def strapdown_step(
    q: np.ndarray,
    r: np.ndarray,
    v: np.ndarray,
    dth_prev: np.ndarray,
    dth: np.ndarray,
    dv: np.ndarray,
    dt: float,
    gm: float,
    req: float,
    j2: float,
    P: np.ndarray,
    Q: np.ndarray,
    w: np.ndarray,
) -> None:
    """Advance (q, r, v, P) over one interval of increments (dth, dv) [rad, m/s, body
    axes]; dth_prev is replaced by dth. `w` is a (9, 9) scratch array."""
    qx, qy, qz, qw = q[0], q[1], q[2], q[3]
    # R0 = dcm(q) before the update (body -> MCI)
    R00 = 1.0 - 2.0 * (qy * qy + qz * qz)
    R01 = 2.0 * (qx * qy - qz * qw)
    R02 = 2.0 * (qx * qz + qy * qw)
    R10 = 2.0 * (qx * qy + qz * qw)
    R11 = 1.0 - 2.0 * (qx * qx + qz * qz)
    R12 = 2.0 * (qy * qz - qx * qw)
    R20 = 2.0 * (qx * qz - qy * qw)
    R21 = 2.0 * (qy * qz + qx * qw)
    R22 = 1.0 - 2.0 * (qx * qx + qy * qy)
    a0, a1, a2 = dth[0], dth[1], dth[2]
    p0, p1, p2 = dth_prev[0], dth_prev[1], dth_prev[2]
    # coning-corrected rotation vector and its quaternion
    f0 = a0 + (p1 * a2 - p2 * a1) / 12.0
    f1 = a1 + (p2 * a0 - p0 * a2) / 12.0
    f2 = a2 + (p0 * a1 - p1 * a0) / 12.0
    ang = math.sqrt(f0 * f0 + f1 * f1 + f2 * f2)
    if ang < _SMALL_ANGLE:
        h0, h1, h2 = 0.5 * f0, 0.5 * f1, 0.5 * f2
        s = 1.0 / math.sqrt(1.0 + h0 * h0 + h1 * h1 + h2 * h2)
        dx, dy, dz, dw = h0 * s, h1 * s, h2 * s, s
    else:
        s = math.sin(0.5 * ang) / ang
        dx, dy, dz, dw = f0 * s, f1 * s, f2 * s, math.cos(0.5 * ang)
    nx = qw * dx + dw * qx + qy * dz - qz * dy
    ny = qw * dy + dw * qy + qz * dx - qx * dz
    nz = qw * dz + dw * qz + qx * dy - qy * dx
    nw = qw * dw - qx * dx - qy * dy - qz * dz
    n = math.sqrt(nx * nx + ny * ny + nz * nz + nw * nw)
    if nw < 0.0:
        n = -n
    q[0], q[1], q[2], q[3] = nx / n, ny / n, nz / n, nw / n
    dth_prev[0], dth_prev[1], dth_prev[2] = a0, a1, a2
    # velocity increment with rotation compensation, rotated to MCI
    b0 = dv[0] + 0.5 * (a1 * dv[2] - a2 * dv[1])
    b1 = dv[1] + 0.5 * (a2 * dv[0] - a0 * dv[2])
    b2 = dv[2] + 0.5 * (a0 * dv[1] - a1 * dv[0])
    d0 = R00 * b0 + R01 * b1 + R02 * b2
    d1 = R10 * b0 + R11 * b1 + R12 * b2
    d2 = R20 * b0 + R21 * b1 + R22 * b2
    m0 = r[0] + 0.5 * dt * v[0] + 0.25 * dt * d0
    m1 = r[1] + 0.5 * dt * v[1] + 0.25 * dt * d1
    m2 = r[2] + 0.5 * dt * v[2] + 0.25 * dt * d2
    g = np.empty(3)
    gravity_into(m0, m1, m2, gm, req, j2, g)
    for k, dk in ((0, d0), (1, d1), (2, d2)):
        v1 = v[k] + dk + g[k] * dt
        r[k] = r[k] + 0.5 * dt * (v[k] + v1)
        v[k] = v1
    # Phi blocks: [I, I dt, A; G dt, I, B; 0, 0, I] with A = -dt/2 [dv_n x], B = -[dv_n x]
    rn = math.sqrt(m0 * m0 + m1 * m1 + m2 * m2)
    u = (m0 / rn, m1 / rn, m2 / rn)
    c = gm / (rn * rn * rn)
    Phi = w
    for i in range(9):
        for j in range(9):
            Phi[i, j] = 1.0 if i == j else 0.0
    for i in range(3):
        Phi[i, 3 + i] = dt
        for j in range(3):
            Phi[3 + i, j] = c * (3.0 * u[i] * u[j] - (1.0 if i == j else 0.0)) * dt
    sk = ((0.0, -d2, d1), (d2, 0.0, -d0), (-d1, d0, 0.0))  # [dv_n x]
    for i in range(3):
        for j in range(3):
            Phi[3 + i, 6 + j] = -sk[i][j]
            Phi[i, 6 + j] = -0.5 * dt * sk[i][j]
    T = np.empty((9, 9))
    for i in range(9):  # T = Phi P
        for j in range(9):
            acc = 0.0
            for k in range(9):
                acc += Phi[i, k] * P[k, j]
            T[i, j] = acc
    for i in range(9):  # P = T Phi^T + Q
        for j in range(9):
            acc = 0.0
            for k in range(9):
                acc += T[i, k] * Phi[j, k]
            P[i, j] = acc + Q[i, j]


@njit(error_model="numpy")  # dt = 0 divides as numpy does: inf or NaN, no raise
def imu_figures(dv: np.ndarray, da: np.ndarray, dt: float, t: float, out: np.ndarray) -> bool:
    """The IMU check's float64 path (fsw_node.faults.check_imu_force): whether every
    element of dv, da, dt and t is finite, and the sensed specific force and rate
    |dv| / dt, |da| / dt [m/s^2, rad/s] into out[0:2] (numpy's dv @ dv, da @ da)."""
    ok = math.isfinite(dt) and math.isfinite(t)
    for i in range(3):
        ok = ok and math.isfinite(dv[i]) and math.isfinite(da[i])
    out[0] = math.sqrt(blas.dot(3, dv, dv)) / dt
    out[1] = math.sqrt(blas.dot(3, da, da)) / dt
    return ok


@njit
def imu_interval(
    C: np.ndarray,
    dth_imu: np.ndarray,
    dv_imu: np.ndarray,
    dt: float,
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
) -> None:
    """Navigator.propagate's interval (dt > 0): the increments rotated from IMU to body
    axes (numpy's C @ x), the rate and specific force they give into w_body and f_body,
    then strapdown_step over them."""
    dth = np.empty(3)
    dv = np.empty(3)
    blas.gemv(C, dth_imu, dth)
    blas.gemv(C, dv_imu, dv)
    for i in range(3):
        w_body[i] = dth[i] / dt
        f_body[i] = dv[i] / dt
    strapdown_step(q, r, v, dth_prev, dth, dv, dt, gm, req, j2, P, Q, w)


@njit
def cycle_outputs(
    q: np.ndarray,
    r: np.ndarray,
    v: np.ndarray,
    P: np.ndarray,
    omega: float,
    req: float,
    rpol: float,
    out: np.ndarray,
) -> None:
    """state_outputs into out[0:9], and what the sequencer's inputs read: out[9] |r| as
    edl_core.rotation.norm forms it (numpy's r @ r), out[10] the height above the datum
    ellipsoid (Navigator.altitude_above_datum), out[11] |v_rel| (norm of v - (0, 0, omega)
    x r, the cross product as edl_core.rotation.cross forms it)."""
    state_outputs(q, r, v, P, omega, out)
    out[9] = math.sqrt(blas.dot(3, r, r))
    x, y, z = r[0], r[1], r[2]
    a, b = req, rpol
    r2 = x * x + y * y + z * z
    out[10] = math.sqrt(r2) - a * b / math.sqrt((b * b * (x * x + y * y) + a * a * z * z) / r2)
    vr = np.empty(3)
    vr[0] = v[0] - (0.0 * z - omega * y)
    vr[1] = v[1] - (omega * x - 0.0 * z)
    vr[2] = v[2] - (0.0 * y - 0.0 * x)
    out[11] = math.sqrt(blas.dot(3, vr, vr))


@njit
def kalman_apply(
    P: np.ndarray,
    H: np.ndarray,
    y: np.ndarray,
    Rm: np.ndarray,
    S: np.ndarray,
    Pn: np.ndarray,
    x: np.ndarray,
) -> int:
    """Navigator._apply's products with numpy's bits (the same calls numpy's matmul and
    inv make, edl_core.blas): Sinv = inv(S), K = (P @ H.T) @ Sinv, x = K @ y,
    IKH = I - K @ H and Pn = (IKH @ P) @ IKH.T + (K @ Rm) @ K.T, for H of shape (1, n)
    or (k, n) with 1 < k < n. A core dimension of 1 (the altitude's single row) is numpy's
    plain loop. Returns LAPACK's info of the inverse (not 0: S singular, nothing done)."""
    n, k = P.shape[0], H.shape[0]
    Sinv = np.zeros((k, k))
    for i in range(k):
        Sinv[i, i] = 1.0
    info = blas.gesv(S.copy(), Sinv)
    if info != 0:
        return info
    K = np.empty((n, k))
    KH = np.empty((n, n))
    KRKt = np.empty((n, n))
    if k == 1:
        col = np.empty(n)
        blas.gemv(P, H[0], col)  # (n, n) @ (n, 1): matrix times vector
        s, r = Sinv[0, 0], Rm[0, 0]
        KR = np.empty(n)
        for i in range(n):
            K[i, 0] = 0.0 + col[i] * s  # (n, 1) @ (1, 1)
            x[i] = 0.0 + K[i, 0] * y[0]  # (n, 1) @ (1,)
            KR[i] = 0.0 + K[i, 0] * r  # (n, 1) @ (1, 1)
        blas.outer(K[:, 0], H[0], KH)  # (n, 1) @ (1, n)
        blas.outer(KR, K[:, 0], KRKt)  # (n, 1) @ (1, n)
    else:
        PHt = np.empty((n, k))
        KR = np.empty((n, k))
        blas.gemm(P, H, PHt, True)
        blas.gemm(PHt, Sinv, K, False)
        blas.gemv(K, y, x)
        blas.gemm(K, H, KH, False)
        blas.gemm(K, Rm, KR, False)
        blas.gemm(KR, K, KRKt, True)
    IKH = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            IKH[i, j] = (1.0 if i == j else 0.0) - KH[i, j]
    T = np.empty((n, n))
    blas.gemm(IKH, P, T, False)
    blas.gemm(T, IKH, Pn, True)
    for i in range(n):
        for j in range(n):
            Pn[i, j] = Pn[i, j] + KRKt[i, j]
    return 0


@njit
def _cross(a0: float, a1: float, a2: float, b: np.ndarray, out: np.ndarray) -> None:
    """edl_core.rotation.cross(a, b) into out, the same float operations."""
    b0, b1, b2 = b[0], b[1], b[2]
    out[0], out[1], out[2] = a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit
def _gate_figure(P: np.ndarray, H: np.ndarray, y: np.ndarray, Rm: np.ndarray, S: np.ndarray):
    """S = H @ P @ H.T + Rm and the gate's y @ solve(S, y), as Navigator._gated forms them
    with numpy; (d2, LAPACK's info of the solve)."""
    n, k = P.shape[0], H.shape[0]
    if k == 1:
        hp = np.empty(n)
        blas.vecmat(H[0], P, hp)  # (1, n) @ (n, n): vector times matrix
        S[0, 0] = blas.dot(n, hp, H[0]) + Rm[0, 0]  # (1, n) @ (n, 1): a dot product
    else:
        HP = np.empty((k, n))
        blas.gemm(H, P, HP, False)
        blas.gemm(HP, H, S, True)
        for i in range(k):
            for j in range(k):
                S[i, j] = S[i, j] + Rm[i, j]
    sol = y.copy()
    info = blas.gesv(S.copy(), sol)
    return blas.dot(k, y, sol), info


@njit
def altitude_measurement(
    q: np.ndarray,
    r: np.ndarray,
    lever: np.ndarray,
    altitude: float,
    sigma: float,
    ground_radius: float,
    P: np.ndarray,
    H: np.ndarray,
    y: np.ndarray,
    Rm: np.ndarray,
    S: np.ndarray,
):
    """Navigator.update_radar's altitude measurement (H, y, Rm into the (1, 9), (1,) and
    (1, 1) arrays given) and _gated's S and d2, numpy's bits: h_imu = altitude - u @ (R @
    lever), y = h_imu - (|r| - R_ground), H = [u^T, 0, 0], Rm = sigma^2. Returns (d2,
    LAPACK's info of the gate's solve)."""
    R = dcm_of(q)
    rn = math.sqrt(blas.dot(3, r, r))
    u = np.empty(3)
    for i in range(3):
        u[i] = r[i] / rn
    Rl = np.empty(3)
    blas.gemv(R, lever, Rl)
    h_imu = altitude - blas.dot(3, u, Rl)
    for j in range(H.shape[1]):
        H[0, j] = u[j] if j < 3 else 0.0
    y[0] = h_imu - (rn - ground_radius)
    Rm[0, 0] = sigma * sigma
    return _gate_figure(P, H, y, Rm, S)


@njit
def velocity_measurement(
    q: np.ndarray,
    r: np.ndarray,
    v: np.ndarray,
    w_body: np.ndarray,
    lever: np.ndarray,
    omega: float,
    C_body_ant: np.ndarray,
    velocity: np.ndarray,
    sigma: float,
    att_vel_sigma: float,
    P: np.ndarray,
    H: np.ndarray,
    y: np.ndarray,
    Rm: np.ndarray,
    S: np.ndarray,
):
    """Navigator.update_radar's velocity measurement (H (3, 9), y (3,), Rm (3, 3)) and
    _gated's S and d2, numpy's bits: v_b = C_body_ant @ v_ant - w x lever, v_rel = v - W x
    r, y = R @ v_b - v_rel, H = [-[W x], I, [v_rel x]], Rm = I (sigma^2 + (att_vel_sigma
    |v_rel|)^2). Returns (d2, LAPACK's info of the gate's solve)."""
    R = dcm_of(q)
    vb, c = np.empty(3), np.empty(3)
    blas.gemv(C_body_ant, velocity, vb)
    _cross(w_body[0], w_body[1], w_body[2], lever, c)
    for i in range(3):
        vb[i] = vb[i] - c[i]
    vr = np.empty(3)
    _cross(0.0, 0.0, omega, r, c)  # the spin (0, 0, omega) x r
    for i in range(3):
        vr[i] = v[i] - c[i]
    var = sigma * sigma + blas.pow(att_vel_sigma * math.sqrt(blas.dot(3, vr, vr)), 2.0)
    sp = (0.0, 0.0, omega)
    # skew(v) = [[0, -v2, v1], [v2, 0, -v0], [-v1, v0, 0]] of the spin (negated) and of v_rel
    for blk, vec, sign in ((0, sp, -1.0), (6, (vr[0], vr[1], vr[2]), 1.0)):
        v0, v1, v2 = vec
        sk = ((0.0, -v2, v1), (v2, 0.0, -v0), (-v1, v0, 0.0))
        for i in range(3):
            for j in range(3):
                H[i, blk + j] = -sk[i][j] if sign < 0.0 else sk[i][j]
    for i in range(3):
        for j in range(3):
            H[i, 3 + j] = 1.0 if i == j else 0.0
            Rm[i, j] = (1.0 if i == j else 0.0) * var
    Rvb = np.empty(3)
    blas.gemv(R, vb, Rvb)
    for i in range(3):
        y[i] = Rvb[i] - vr[i]
    return _gate_figure(P, H, y, Rm, S)


@njit
def state_outputs(
    q: np.ndarray, r: np.ndarray, v: np.ndarray, P: np.ndarray, omega: float, out: np.ndarray
) -> None:
    """What the navigation state reports besides position, velocity and attitude, into
    out[0:9]: velocity relative to the rotating planet in local ENU (3), the local up in
    body axes (3), the variance of the altitude (u^T P_rr u), the largest velocity
    variance, |r| [m]. Local ENU as edl_core.rotation.local_enu (east = z x up)."""
    rn = math.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
    ux, uy, uz = r[0] / rn, r[1] / rn, r[2] / rn
    ex, ey = -uy, ux
    en = math.sqrt(ex * ex + ey * ey)
    if en < 1e-12:
        ex, ey = 0.0, 1.0
    else:
        ex, ey = ex / en, ey / en
    nx, ny, nz = uy * 0.0 - uz * ey, uz * ex - ux * 0.0, ux * ey - uy * ex
    vx, vy, vz = v[0] + omega * r[1], v[1] - omega * r[0], v[2]  # v - (0, 0, omega) x r
    out[0] = ex * vx + ey * vy
    out[1] = nx * vx + ny * vy + nz * vz
    out[2] = ux * vx + uy * vy + uz * vz
    qx, qy, qz, qw = q[0], q[1], q[2], q[3]
    # up in body axes: R^T u, R = dcm(q) body -> MCI
    out[3] = (1.0 - 2.0 * (qy * qy + qz * qz)) * ux + 2.0 * (qx * qy + qz * qw) * uy
    out[3] += 2.0 * (qx * qz - qy * qw) * uz
    out[4] = 2.0 * (qx * qy - qz * qw) * ux + (1.0 - 2.0 * (qx * qx + qz * qz)) * uy
    out[4] += 2.0 * (qy * qz + qx * qw) * uz
    out[5] = 2.0 * (qx * qz + qy * qw) * ux + 2.0 * (qy * qz - qx * qw) * uy
    out[5] += (1.0 - 2.0 * (qx * qx + qy * qy)) * uz
    u = (ux, uy, uz)
    acc = 0.0
    for i in range(3):
        for j in range(3):
            acc += u[i] * P[i, j] * u[j]
    out[6] = acc
    out[7] = max(P[3, 3], P[4, 4], P[5, 5])
    out[8] = rn


def warm_up() -> None:
    """Compile (or load from the cache) every kernel now (these and the entry control's),
    on throwaway arrays, so that a node's first frame does not pay for it (a restarted
    fsw_node flies at once). The values are dimensionless placeholders: only their types
    matter to the compiler (each call gets a state of its own, so none divides by zero)."""

    def state():
        q, r, v = np.array([0.0, 0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]), np.zeros(3)
        return q, r, v, np.eye(9)

    Q, w, z3 = np.zeros((9, 9)), np.zeros((9, 9)), np.zeros(3)
    q, r, v, P = state()
    strapdown_step(q, r, v, z3.copy(), z3.copy(), z3.copy(), 1.0, 1.0, 1.0, 0.0, P, Q, w)
    q, r, v, P = state()
    state_outputs(q, r, v, P, 0.0, np.zeros(9))
    q, r, v, P = state()
    imu_interval(
        np.eye(3), z3.copy(), z3.copy(), 1.0, q, r, v, z3.copy(), 1.0, 1.0, 0.0, P, Q, w,
        z3.copy(), z3.copy(),
    )  # fmt: skip
    q, r, v, P = state()
    cycle_outputs(q, r, v, P, 0.0, 1.0, 1.0, np.zeros(12))
    imu_figures(z3, z3, 1.0, 0.0, np.zeros(2))
    for k in (1, 3):
        H, e = np.ones((k, 9)), np.eye(k)
        kalman_apply(np.eye(9), H, np.zeros(k), e, e, np.empty((9, 9)), np.empty(9))
    q, r, v, P = state()
    H, e = np.zeros((1, 9)), np.eye(1)
    altitude_measurement(q, r, z3, 1.0, 1.0, 0.5, P, H, np.zeros(1), e.copy(), e.copy())
    q, r, v, P = state()
    H, e = np.zeros((3, 9)), np.eye(3)
    velocity_measurement(
        q, r, v, z3, z3, 0.0, np.eye(3), z3, 1.0, 0.0, P, H, np.zeros(3), e.copy(), e.copy()
    )
    gravity_into(1.0, 0.0, 0.0, 1.0, 1.0, 0.0, np.zeros(3))
    from fsw_node import descent_kernel, entry_kernel, quiet

    entry_kernel.warm_up()
    descent_kernel.warm_up()
    quiet.warm_up()
