"""The multi-body equations of motion: the truth hot path (numba-compiled).

State vector y (all SI):
- each 6-DOF body b: [r_N (3) m, v_N (3) m/s, q_BN (4) scalar-last, omega_BN_B (3) rad/s]
- each 3-DOF body b: [r_N (3), v_N (3)]
- last 6 entries: IMU accumulators [delta_v_I (3) m/s, delta_theta_I (3) rad] in IMU axes.
The layout (offsets per body) is in Model.b_off; N is the MCI frame (see mars.py).

Forces: gravity (point mass + J2) on each body's mass; aerodynamics per body (capsule
tables, parachute about its confluence point, or a plain drag area); massless tension-only
spring-damper lines between attachment points; external body-frame forces and moments held
constant over one lock-step cycle (engines, RCS). Entrained air (parachute) adds to the
translational inertia, not to the weight (its weight is balanced by its buoyancy). It is an
apparent mass that can differ along the body x axis (rho * b_air_vol) and across it
(rho * b_air_lat), both times the inflation ratio, acting at a point b_air_pt off the CG
(the canopy): the force on the body there is -A a_P, A = diag(axial, lateral, lateral) in
body axes, a_P the inertial acceleration of that point; translation and rotation of such a
body are then one 6x6 system (_am_accel). Only the inertia of the air is carried: the
steady-flow forces of the canopy at incidence (potential-flow Munk moment included) are in
its measured-form static coefficients, and no rate-dependent (Kirchhoff) term is added
(docs/swing.md). Isotropic air at the CG is the plain mass + air case.

Everything a model needs arrives as arrays in a Model tuple, so the same functions run
compiled (numba) or as plain Python (EDL_NO_JIT=1, the benchmark baseline).
"""

from __future__ import annotations

import numpy as np

from edl_core.jit import fma, njit

from .aero import _aero, _inflation, inflation_ratio, interp1, mach_at, wind_lookup  # noqa: F401
from .junction import _point_state, line_tension
from .junction import solve as solve_junction
from .mars import gravity_xyz
from .model import *  # noqa: F403 - the constants and types are part of this module's API
from .model import (
    DB_PX,
    DB_RHO,
    DB_SOLVED,
    JN_MASS,
    N_AUX,
    N_DIAG_BODY,
    Model,
    Work,
    from_flat,
    make_work,
)
from .rotation import dcm_at


@njit
def _gravity_at(y: np.ndarray, o: int, pl: np.ndarray, out: np.ndarray) -> None:
    """Gravity at the position y[o:o+3] (mars.gravity_xyz; no slice, see model.Work)."""
    gravity_xyz(y[o], y[o + 1], y[o + 2], pl[0], pl[1], pl[2], out)


@njit
def _on_ground(y: np.ndarray, o: int, rigid: int, omega: float, dy: np.ndarray) -> None:
    """A body at rest on the ground: its velocity is omega x r (omega = Mars' rate along
    MCI z), so dv/dt = omega x v; its body rate, Mars' rate in body axes, stays constant."""
    dy[o] = y[o + 3]
    dy[o + 1] = y[o + 4]
    dy[o + 2] = y[o + 5]
    dy[o + 3] = -omega * y[o + 4]
    dy[o + 4] = omega * y[o + 3]
    dy[o + 5] = 0.0
    if rigid == 1:
        w0, w1, w2 = y[o + 10], y[o + 11], y[o + 12]
        qx, qy, qz, qw = y[o + 6], y[o + 7], y[o + 8], y[o + 9]
        dy[o + 6] = 0.5 * (qw * w0 + qy * w2 - qz * w1)
        dy[o + 7] = 0.5 * (qw * w1 + qz * w0 - qx * w2)
        dy[o + 8] = 0.5 * (qw * w2 + qx * w1 - qy * w0)
        dy[o + 9] = -0.5 * (qx * w0 + qy * w1 + qz * w2)
        dy[o + 10] = 0.0
        dy[o + 11] = 0.0
        dy[o + 12] = 0.0


@njit
def _am_accel(
    y: np.ndarray,
    o: int,
    b: int,
    m: float,
    ma: float,
    ml: float,
    M: Model,
    ws: Work,
    dy: np.ndarray,
) -> None:
    """dy of rigid body b with apparent mass diag(ma, ml, ml) [kg] (body axes) at the point
    p = M.b_air_pt[b] (body frame, rel. CG), from the forces ws.F (MCI), moments ws.Mb (body,
    about the CG) and gravity ws.g on its mass m. Unknowns in body axes: the CG's inertial
    acceleration a and the angular acceleration wd. With c = w x (w x p), S = [p x],
    A = diag(ma, ml, ml) and the air's force -A (a + wd x p + c) at p:
        [ m I + A    -A S      ] [a ]   [ f - A c             ]   f = R^T (F + m g)
        [ S A        J - S A S ] [wd] = [ Mb - w x J w - S A c ]
    a symmetric positive-definite system (_solve_spd6)."""
    Rs, F, Mb, g, K, f = ws.Rs, ws.F, ws.Mb, ws.g, ws.K6, ws.f6
    J = M.b_J
    p0, p1, p2 = M.b_air_pt[b, 0], M.b_air_pt[b, 1], M.b_air_pt[b, 2]
    w0, w1, w2 = y[o + 10], y[o + 11], y[o + 12]
    x0, x1, x2 = w1 * p2 - w2 * p1, w2 * p0 - w0 * p2, w0 * p1 - w1 * p0  # w x p
    c0, c1, c2 = w1 * x2 - w2 * x1, w2 * x0 - w0 * x2, w0 * x1 - w1 * x0  # w x (w x p)
    A0, A1, A2 = ma, ml, ml
    Ac0, Ac1, Ac2 = A0 * c0, A1 * c1, A2 * c2
    S = ((0.0, -p2, p1), (p2, 0.0, -p0), (-p1, p0, 0.0))
    Av = (A0, A1, A2)
    for i in range(3):
        gi = F[b, 0] + m * g[0], F[b, 1] + m * g[1], F[b, 2] + m * g[2]
        f[i] = Rs[b, 0, i] * gi[0] + Rs[b, 1, i] * gi[1] + Rs[b, 2, i] * gi[2]
        for j in range(3):
            K[i, j] = m + Av[i] if i == j else 0.0
            K[i, 3 + j] = -Av[i] * S[i][j]
            K[3 + i, j] = S[i][j] * Av[j]
            sas = 0.0
            for k in range(3):
                sas += S[i][k] * Av[k] * S[k][j]
            K[3 + i, 3 + j] = J[b, i, j] - sas
    f[0] -= Ac0
    f[1] -= Ac1
    f[2] -= Ac2
    h0 = J[b, 0, 0] * w0 + J[b, 0, 1] * w1 + J[b, 0, 2] * w2
    h1 = J[b, 1, 0] * w0 + J[b, 1, 1] * w1 + J[b, 1, 2] * w2
    h2 = J[b, 2, 0] * w0 + J[b, 2, 1] * w1 + J[b, 2, 2] * w2
    f[3] = Mb[b, 0] - (w1 * h2 - w2 * h1) - (p1 * Ac2 - p2 * Ac1)
    f[4] = Mb[b, 1] - (w2 * h0 - w0 * h2) - (p2 * Ac0 - p0 * Ac2)
    f[5] = Mb[b, 2] - (w0 * h1 - w1 * h0) - (p0 * Ac1 - p1 * Ac0)
    _solve_spd6(K, f)
    for k in range(3):
        dy[o + k] = y[o + 3 + k]
        dy[o + 3 + k] = Rs[b, k, 0] * f[0] + Rs[b, k, 1] * f[1] + Rs[b, k, 2] * f[2]
        dy[o + 10 + k] = f[3 + k]
    qx, qy, qz, qw = y[o + 6], y[o + 7], y[o + 8], y[o + 9]
    dy[o + 6] = 0.5 * (qw * w0 + qy * w2 - qz * w1)
    dy[o + 7] = 0.5 * (qw * w1 + qz * w0 - qx * w2)
    dy[o + 8] = 0.5 * (qw * w2 + qx * w1 - qy * w0)
    dy[o + 9] = -0.5 * (qx * w0 + qy * w1 + qz * w2)


@njit
def _solve_spd6(K: np.ndarray, f: np.ndarray) -> None:
    """f = K^-1 f for a symmetric positive-definite 6x6 K (Cholesky in place, lower half)."""
    n = 6
    for j in range(n):
        d = K[j, j]
        for k in range(j):
            d -= K[j, k] * K[j, k]
        d = np.sqrt(d)
        K[j, j] = d
        for i in range(j + 1, n):
            s = K[i, j]
            for k in range(j):
                s -= K[i, k] * K[j, k]
            K[i, j] = s / d
    for i in range(n):
        s = f[i]
        for k in range(i):
            s -= K[i, k] * f[k]
        f[i] = s / K[i, i]
    for i in range(n - 1, -1, -1):
        s = f[i]
        for k in range(i + 1, n):
            s -= K[k, i] * f[k]
        f[i] = s / K[i, i]


@njit
def rhs_m(
    t: float, y: np.ndarray, M: Model, dy: np.ndarray, diag_b: np.ndarray, diag_l: np.ndarray
) -> None:
    """dy = dy/dt at (t, y); fills per-body and per-line diagnostics (allocating form)."""
    rhs_ws(t, y, M, dy, diag_b, diag_l, make_work(M.b_mass.shape[0]))


@njit
def _rhs_flat(t, y, fb, ib, lay, dy, diag_b, diag_l) -> None:
    rhs_m(t, y, from_flat(fb, ib, lay), dy, diag_b, diag_l)


def rhs(
    t: float, y: np.ndarray, M: Model, dy: np.ndarray, diag_b: np.ndarray, diag_l: np.ndarray
) -> None:
    """dy = dy/dt at (t, y); fills per-body and per-line diagnostics. From Python: the
    compiled code gets the Model's flat buffers (model.py)."""
    _rhs_flat(t, y, M.fb, M.ib, M.lay, dy, diag_b, diag_l)


@njit
def _diagnose_flat(t, y, fb, ib, lay, dy, diag_b, diag_l) -> None:
    M = from_flat(fb, ib, lay)
    peak = diag_l[:, 2].copy()
    warm = M.jn_p.copy()
    stat = M.jn_stat.copy()
    dy[:] = 0.0
    rhs_m(t, y, M, dy, diag_b, diag_l)
    diag_l[:, 2] = peak
    M.jn_p[:] = warm
    M.jn_stat[:] = stat


def diagnose(
    t: float, y: np.ndarray, M: Model, dy: np.ndarray, diag_b: np.ndarray, diag_l: np.ndarray
) -> None:
    """The right-hand side at (t, y) for its diagnostics only (diag_b, diag_l[:, :2]):
    what the integration carries (the lines' peak tensions diag_l[:, 2], the junction's
    warm start and counters) is left as it was; dy is scratch. One compiled call."""
    _diagnose_flat(t, y, M.fb, M.ib, M.lay, dy, diag_b, diag_l)


@njit
def _probe_flat(fb, ib, lay, y, b, ground_radius, E, vr) -> tuple[float, float]:
    M = from_flat(fb, ib, lay)
    o = M.b_off[b]
    # |r| as edl_core.rotation.norm (numpy's dot product: fused, left to right)
    r = np.sqrt(fma(y[o + 2], y[o + 2], fma(y[o + 1], y[o + 1], y[o] * y[o])))
    return mach_at(y, M, b, E, vr), r - ground_radius


def probe(M: Model, y: np.ndarray, b: int, ground_radius: float) -> tuple[float, float]:
    """(Mach, CG height above the ground sphere [m]) of body b at y: the Mach number the
    right-hand side would put in DB_MACH, without evaluating the rest of it (nothing in
    the model or the diagnostics moves). One compiled call."""
    return _probe_flat(M.fb, M.ib, M.lay, y, b, ground_radius, _PROBE_E, _PROBE_VR)


# probe's scratch (mach_at writes both before it reads them; nothing keeps them)
_PROBE_E = np.empty((3, 3))
_PROBE_VR = np.empty(3)


@njit
def rhs_ws(
    t: float,
    y: np.ndarray,
    M: Model,
    dy: np.ndarray,
    diag_b: np.ndarray,
    diag_l: np.ndarray,
    ws: Work,
) -> None:
    """dy = dy/dt at (t, y) using the scratch arrays in ws (the hot path)."""
    # every Model field bound before any call (see _aero)
    b_off, b_rigid, b_mass, b_air_vol = M.b_off, M.b_rigid, M.b_mass, M.b_air_vol
    b_air_lat, b_air_pt = M.b_air_lat, M.b_air_pt
    b_fext, b_mext, b_J, b_Jinv = M.b_fext, M.b_mext, M.b_J, M.b_Jinv
    l_ab, l_pa, l_pb, l_kcl, l_on = M.l_ab, M.l_pa, M.l_pb, M.l_kcl, M.l_on
    pc_par, pc_infl, pl = M.pc_par, M.pc_infl, M.planet
    imu_body, imu_pos, imu_dcm = M.imu_body, M.imu_pos, M.imu_dcm
    jb = M.jn[1]
    massless = jb >= 0 and M.jn[0] != JN_MASS
    nb = b_mass.shape[0]
    nl = l_kcl.shape[0]
    F, Mb, Rs, meff = ws.F, ws.Mb, ws.Rs, ws.meff
    for b in range(nb):
        o = b_off[b]
        for k in range(3):
            F[b, k] = 0.0
            Mb[b, k] = 0.0
        for k in range(N_DIAG_BODY):
            diag_b[b, k] = 0.0
        if b_rigid[b] == 1:
            dcm_at(y, o + 6, Rs, b)
        else:
            for k in range(3):
                for j in range(3):
                    Rs[b, k, j] = 1.0 if k == j else 0.0
    _aero(t, y, M, ws, diag_b)  # all bodies at once (see the binding note there)
    for b in range(nb):
        o = b_off[b]
        rho = diag_b[b, DB_RHO]
        meff[b] = b_mass[b]
        if b_air_vol[b] > 0.0:
            meff[b] += rho * b_air_vol[b] * _inflation(t, pc_par, pc_infl)
        for k in range(3):  # external forces (engines, RCS): body frame -> MCI
            F[b, k] += (
                Rs[b, k, 0] * b_fext[b, 0] + Rs[b, k, 1] * b_fext[b, 1] + Rs[b, k, 2] * b_fext[b, 2]
            )
            Mb[b, k] += b_mext[b, k]
    pa, va, pb, vb = ws.pa, ws.va, ws.pb, ws.vb
    pj, vj = ws.pj, ws.vj
    if massless:
        solve_junction(y, M, ws)
    for li in range(nl):
        diag_l[li, 0] = 0.0
        if l_on[li] == 0:
            diag_l[li, 1] = 0.0
            continue
        a = l_ab[li, 0]
        c = l_ab[li, 1]
        _point_state(b_off[a], b_rigid[a], y, a, l_pa, li, Rs, pa, va)
        _point_state(b_off[c], b_rigid[c], y, c, l_pb, li, Rs, pb, vb)
        on_j = massless and (a == jb or c == jb)
        if on_j:  # the massless junction's end: the solved point
            for kk in range(3):
                if a == jb:
                    pa[kk], va[kk] = pj[kk], vj[kk]
                else:
                    pb[kk], vb[kk] = pj[kk], vj[kk]
        d0, d1, d2 = pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]
        L = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        diag_l[li, 1] = L
        k, cd, L0 = l_kcl[li, 0], l_kcl[li, 1], l_kcl[li, 2]
        if L <= L0 or L < 1e-12:
            continue
        e0, e1, e2 = d0 / L, d1 / L, d2 / L
        Ldot = e0 * (vb[0] - va[0]) + e1 * (vb[1] - va[1]) + e2 * (vb[2] - va[2])
        T = k * (L - L0) + cd * Ldot
        if on_j:  # the balance's own tension (the same law, at the balanced point)
            T = line_tension(ws, li)
        if T <= 0.0:  # damping may relax the line, never push
            continue
        diag_l[li, 0] = T
        fa0, fa1, fa2 = T * e0, T * e1, T * e2
        F[a, 0] += fa0
        F[a, 1] += fa1
        F[a, 2] += fa2
        F[c, 0] -= fa0
        F[c, 1] -= fa1
        F[c, 2] -= fa2
        if b_rigid[a] == 1:
            fb0 = Rs[a, 0, 0] * fa0 + Rs[a, 1, 0] * fa1 + Rs[a, 2, 0] * fa2
            fb1 = Rs[a, 0, 1] * fa0 + Rs[a, 1, 1] * fa1 + Rs[a, 2, 1] * fa2
            fb2 = Rs[a, 0, 2] * fa0 + Rs[a, 1, 2] * fa1 + Rs[a, 2, 2] * fa2
            p0, p1, p2 = l_pa[li, 0], l_pa[li, 1], l_pa[li, 2]
            Mb[a, 0] += p1 * fb2 - p2 * fb1
            Mb[a, 1] += p2 * fb0 - p0 * fb2
            Mb[a, 2] += p0 * fb1 - p1 * fb0
        if b_rigid[c] == 1:
            fb0 = -(Rs[c, 0, 0] * fa0 + Rs[c, 1, 0] * fa1 + Rs[c, 2, 0] * fa2)
            fb1 = -(Rs[c, 0, 1] * fa0 + Rs[c, 1, 1] * fa1 + Rs[c, 2, 1] * fa2)
            fb2 = -(Rs[c, 0, 2] * fa0 + Rs[c, 1, 2] * fa1 + Rs[c, 2, 2] * fa2)
            p0, p1, p2 = l_pb[li, 0], l_pb[li, 1], l_pb[li, 2]
            Mb[c, 0] += p1 * fb2 - p2 * fb1
            Mb[c, 1] += p2 * fb0 - p0 * fb2
            Mb[c, 2] += p0 * fb1 - p1 * fb0
    # accelerations
    g = ws.g
    iaux = y.shape[0] - N_AUX
    for b in range(nb):
        o = b_off[b]
        if massless and b == jb:  # the placeholder follows the solved junction
            diag_b[b, DB_SOLVED] = 1.0
            for k in range(3):
                dy[o + k] = vj[k]
                dy[o + 3 + k] = 0.0
                diag_b[b, DB_PX + k] = pj[k]
                diag_b[b, DB_PX + 3 + k] = vj[k]
            continue
        if M.b_gnd[b] == 1:  # at rest on the ground: turns with Mars, no force moves it
            _on_ground(y, o, b_rigid[b], pl[3], dy)
            continue
        _gravity_at(y, o, pl, g)
        if b_rigid[b] == 1 and (
            b_air_lat[b] != b_air_vol[b]
            or b_air_pt[b, 0] != 0.0
            or b_air_pt[b, 1] != 0.0
            or b_air_pt[b, 2] != 0.0
        ):
            infl = _inflation(t, pc_par, pc_infl) * diag_b[b, DB_RHO]
            _am_accel(y, o, b, b_mass[b], infl * b_air_vol[b], infl * b_air_lat[b], M, ws, dy)
            continue
        im = 1.0 / meff[b]
        gm = b_mass[b] * im
        for k in range(3):
            dy[o + k] = y[o + 3 + k]
            dy[o + 3 + k] = F[b, k] * im + g[k] * gm
        if b_rigid[b] == 1:
            w0, w1, w2 = y[o + 10], y[o + 11], y[o + 12]
            J = b_J
            h0 = J[b, 0, 0] * w0 + J[b, 0, 1] * w1 + J[b, 0, 2] * w2
            h1 = J[b, 1, 0] * w0 + J[b, 1, 1] * w1 + J[b, 1, 2] * w2
            h2 = J[b, 2, 0] * w0 + J[b, 2, 1] * w1 + J[b, 2, 2] * w2
            t0 = Mb[b, 0] - (w1 * h2 - w2 * h1)
            t1 = Mb[b, 1] - (w2 * h0 - w0 * h2)
            t2 = Mb[b, 2] - (w0 * h1 - w1 * h0)
            Ji = b_Jinv
            for k in range(3):
                dy[o + 10 + k] = Ji[b, k, 0] * t0 + Ji[b, k, 1] * t1 + Ji[b, k, 2] * t2
            qx, qy, qz, qw = y[o + 6], y[o + 7], y[o + 8], y[o + 9]
            dy[o + 6] = 0.5 * (qw * w0 + qy * w2 - qz * w1)
            dy[o + 7] = 0.5 * (qw * w1 + qz * w0 - qx * w2)
            dy[o + 8] = 0.5 * (qw * w2 + qx * w1 - qy * w0)
            dy[o + 9] = -0.5 * (qx * w0 + qy * w1 + qz * w2)
    # IMU: specific force and rate at the IMU point, integrated in IMU axes
    bi = imu_body
    if bi < 0:
        for k in range(N_AUX):
            dy[iaux + k] = 0.0
        return
    o = b_off[bi]
    inv = 1.0 / meff[bi]
    f0 = inv * (Rs[bi, 0, 0] * F[bi, 0] + Rs[bi, 1, 0] * F[bi, 1] + Rs[bi, 2, 0] * F[bi, 2])
    f1 = inv * (Rs[bi, 0, 1] * F[bi, 0] + Rs[bi, 1, 1] * F[bi, 1] + Rs[bi, 2, 1] * F[bi, 2])
    f2 = inv * (Rs[bi, 0, 2] * F[bi, 0] + Rs[bi, 1, 2] * F[bi, 1] + Rs[bi, 2, 2] * F[bi, 2])
    w0 = w1 = w2 = 0.0
    if b_rigid[bi] == 1:
        w0, w1, w2 = y[o + 10], y[o + 11], y[o + 12]
        a0, a1, a2 = dy[o + 10], dy[o + 11], dy[o + 12]
        p = imu_pos
        x0 = w1 * p[2] - w2 * p[1]  # w x p
        x1 = w2 * p[0] - w0 * p[2]
        x2 = w0 * p[1] - w1 * p[0]
        f0 += a1 * p[2] - a2 * p[1] + w1 * x2 - w2 * x1  # wdot x p + w x (w x p)
        f1 += a2 * p[0] - a0 * p[2] + w2 * x0 - w0 * x2
        f2 += a0 * p[1] - a1 * p[0] + w0 * x1 - w1 * x0
    C = imu_dcm
    for k in range(3):
        dy[iaux + k] = C[k, 0] * f0 + C[k, 1] * f1 + C[k, 2] * f2
        dy[iaux + 3 + k] = C[k, 0] * w0 + C[k, 1] * w1 + C[k, 2] * w2
