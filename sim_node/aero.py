"""Aerodynamics and environment lookups of the truth hot path (numba-compiled).

Per body: capsule tables (CA, CN, Cm against Mach and total angle of attack, pitch
damping), the parachute about its confluence point (CN, CA, Cm against angle of attack,
CA times a Mach multiplier, all times the inflation ratio, breathing, the correlated
dispersion), a plain drag area, or wrist mode (the parachute as pure drag on the capsule).
Air-relative velocity: inertial minus the co-rotating atmosphere minus the wind (local
ENU at each body), taken at the body's air-data point (Model.b_aero_pt: the CG, or the
canopy for the parachute, whose angle of attack is the canopy's). Frames and units as in
dynamics.py.
"""

from __future__ import annotations

import numpy as np

from edl_core.jit import njit

from .atmosphere import atmos_lookup
from .mars import ellipsoid_radius, local_enu_axes
from .model import (
    AERO_CAPSULE,
    AERO_DRAG_AREA,
    AERO_NONE,
    AP_CDA,
    AP_LREF,
    AP_RX,
    AP_RY,
    AP_RZ,
    AP_SCALE,
    AP_SREF,
    DB_ALPHA,
    DB_FX,
    DB_FY,
    DB_FZ,
    DB_INFL,
    DB_MACH,
    DB_QBAR,
    DB_RHO,
    PC_BR_AMP,
    PC_BR_DUR,
    PC_BR_FREQ,
    PC_BR_T0,
    PC_DISP,
    PC_S_CA,
    PC_S_CM,
    PC_S_CN,
    PC_T_FULL,
    PC_T_MORTAR,
    Model,
    Work,
)
from .rotation import dcm_at


@njit
def interp1(x: float, xs: np.ndarray, ys: np.ndarray) -> float:
    """Linear interpolation, clamped at the ends."""
    n = xs.shape[0]
    if x <= xs[0]:
        return ys[0]
    if x >= xs[n - 1]:
        return ys[n - 1]
    i = np.searchsorted(xs, x) - 1
    f = (x - xs[i]) / (xs[i + 1] - xs[i])
    return ys[i] + f * (ys[i + 1] - ys[i])


@njit
def _bracket(x: float, xs: np.ndarray) -> tuple[int, float]:
    n = xs.shape[0]
    if x <= xs[0]:
        return 0, 0.0
    if x >= xs[n - 1]:
        return n - 2, 1.0
    i = np.searchsorted(xs, x) - 1
    return i, (x - xs[i]) / (xs[i + 1] - xs[i])


@njit
def inflation_ratio(t: float, M: Model) -> float:
    """Parachute inflation multiplier at sim time t (0 before mortar fire)."""
    return _inflation(t, M.pc_par, M.pc_infl)


@njit
def _inflation(t: float, pc_par: np.ndarray, pc_infl: np.ndarray) -> float:
    tm = pc_par[PC_T_MORTAR]
    if t < tm:
        return 0.0
    tau = (t - tm) / pc_par[PC_T_FULL]
    n = pc_infl.shape[0]
    if tau <= pc_infl[0, 0]:
        return pc_infl[0, 1]
    if tau >= pc_infl[n - 1, 0]:
        return pc_infl[n - 1, 1]
    i = 0
    while pc_infl[i + 1, 0] < tau:
        i += 1
    f = (tau - pc_infl[i, 0]) / (pc_infl[i + 1, 0] - pc_infl[i, 0])
    return pc_infl[i, 1] + f * (pc_infl[i + 1, 1] - pc_infl[i, 1])


@njit
def wind_lookup(agl: float, M: Model) -> tuple[float, float]:
    return _wind(agl, M.wind_sc, M.wind_tab)


@njit
def _wind(agl: float, wind_sc: np.ndarray, wind_tab: np.ndarray) -> tuple[float, float]:
    x = (agl - wind_sc[0]) / wind_sc[1]
    n = wind_tab.shape[0]
    if x <= 0.0:
        return wind_tab[0, 0], wind_tab[0, 1]
    if x >= n - 1:
        return wind_tab[n - 1, 0], wind_tab[n - 1, 1]
    i = int(x)
    f = x - i
    e = wind_tab[i, 0] + f * (wind_tab[i + 1, 0] - wind_tab[i, 0])
    nn = wind_tab[i, 1] + f * (wind_tab[i + 1, 1] - wind_tab[i, 1])
    return e, nn


@njit
def _air_velocity(
    y: np.ndarray,
    o: int,
    rigid: int,
    b: int,
    b_aero_pt: np.ndarray,
    Rs: np.ndarray,
    pl: np.ndarray,
    atm_sc: np.ndarray,
    atm_tab: np.ndarray,
    wind_sc: np.ndarray,
    wind_tab: np.ndarray,
    moving_air: bool,
    E: np.ndarray,
    vr: np.ndarray,
) -> tuple[float, float]:
    """Body b's air data at its air-data point: returns (density [kg/m^3], speed of sound
    [m/s]) there; with `moving_air`, also its air-relative velocity [m/s, MCI] into vr.
    Rs[b] is the body's rotation (body -> MCI); E is scratch (3, 3)."""
    r0, r1, r2 = y[o], y[o + 1], y[o + 2]
    u0, u1, u2 = y[o + 3], y[o + 4], y[o + 5]
    px, py, pz = b_aero_pt[b, 0], b_aero_pt[b, 1], b_aero_pt[b, 2]
    if rigid == 1 and (px != 0.0 or py != 0.0 or pz != 0.0):
        # the body's air data (angle of attack, dynamic pressure, Mach, wind, density)
        # at the point p (the canopy): r + R p, v + R (w x p)
        w0, w1, w2 = y[o + 10], y[o + 11], y[o + 12]
        c0, c1, c2 = w1 * pz - w2 * py, w2 * px - w0 * pz, w0 * py - w1 * px
        r0 += Rs[b, 0, 0] * px + Rs[b, 0, 1] * py + Rs[b, 0, 2] * pz
        r1 += Rs[b, 1, 0] * px + Rs[b, 1, 1] * py + Rs[b, 1, 2] * pz
        r2 += Rs[b, 2, 0] * px + Rs[b, 2, 1] * py + Rs[b, 2, 2] * pz
        u0 += Rs[b, 0, 0] * c0 + Rs[b, 0, 1] * c1 + Rs[b, 0, 2] * c2
        u1 += Rs[b, 1, 0] * c0 + Rs[b, 1, 1] * c1 + Rs[b, 1, 2] * c2
        u2 += Rs[b, 2, 0] * c0 + Rs[b, 2, 1] * c1 + Rs[b, 2, 2] * c2
    rn = np.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
    alt = rn - ellipsoid_radius(r0, r1, r2, pl[1], pl[4])  # above the datum
    rho, a = atmos_lookup(alt, atm_sc, atm_tab)
    if not moving_air:
        return rho, a
    # air-relative velocity: inertial minus co-rotating atmosphere minus wind
    om = pl[3]
    vr[0] = u0 + om * r1
    vr[1] = u1 - om * r0
    vr[2] = u2
    we, wn = _wind(rn - pl[7], wind_sc, wind_tab)  # against height above ground
    if we != 0.0 or wn != 0.0:
        local_enu_axes(y[o : o + 3], E)  # the CG's local axes (p turns them by < 1e-5 rad)
        for k in range(3):
            vr[k] -= we * E[0, k] + wn * E[1, k]
    return rho, a


@njit
def mach_at(y: np.ndarray, M: Model, b: int, E: np.ndarray, vr: np.ndarray) -> float:
    """Body b's Mach number as the right-hand side finds it at (t, y) (DB_MACH: 0 for a
    body without aerodynamics or at rest in the air), without evaluating the rest."""
    Rs = np.empty((b + 1, 3, 3))
    o = M.b_off[b]
    if M.b_rigid[b] == 1:
        dcm_at(y, o + 6, Rs, b)
    kind = M.b_aero[b]
    _, a = _air_velocity(
        y, o, M.b_rigid[b], b, M.b_aero_pt, Rs, M.planet, M.atm_sc, M.atm_tab, M.wind_sc,
        M.wind_tab, kind != AERO_NONE, E, vr,
    )  # fmt: skip
    if kind == AERO_NONE:
        return 0.0
    V = np.sqrt(vr[0] ** 2 + vr[1] ** 2 + vr[2] ** 2)
    if V < 1e-9:
        return 0.0
    return V / a


@njit(inline="always")  # one call site (rhs_ws): a call passes the Model field by field
def _aero(t: float, y: np.ndarray, M: Model, ws: Work, diag: np.ndarray) -> None:
    """Add every body's aerodynamic force (MCI, into ws.F) and moment about its CG (body
    frame, into ws.Mb); the local density goes to diag[:, DB_RHO] (for added mass)."""
    # Bind every Model field before any call: numba re-reads tuple fields after an
    # opaque call at ~0.5 us each (measured), which dominated the right-hand side.
    pl = M.planet
    atm_sc, atm_tab, wind_sc, wind_tab = M.atm_sc, M.atm_tab, M.wind_sc, M.wind_tab
    par = M.b_aero_par
    cap_mach, cap_alpha, cap_coef, cap_cmq = M.cap_mach, M.cap_alpha, M.cap_coef, M.cap_cmq
    wrist, wrist_par = M.wrist, M.wrist_par
    pp, pc_alpha, pc_coef = M.pc_par, M.pc_alpha, M.pc_coef
    pc_mach, pc_mmult, pc_infl = M.pc_mach, M.pc_mmult, M.pc_infl
    Rs, F, Mb, vr, E = ws.Rs, ws.F, ws.Mb, ws.vr, ws.E
    b_off, b_aero, b_rigid, b_aero_pt = M.b_off, M.b_aero, M.b_rigid, M.b_aero_pt
    for b in range(b_off.shape[0]):
        o = b_off[b]
        kind = b_aero[b]
        rigid = b_rigid[b]
        rho, a = _air_velocity(
            y, o, rigid, b, b_aero_pt, Rs, pl, atm_sc, atm_tab, wind_sc, wind_tab,
            kind != AERO_NONE, E, vr,
        )  # fmt: skip
        diag[b, DB_RHO] = rho
        if kind == AERO_NONE:
            continue
        V = np.sqrt(vr[0] ** 2 + vr[1] ** 2 + vr[2] ** 2)
        if V < 1e-9:
            continue
        qbar = 0.5 * rho * V * V
        mach = V / a
        diag[b, DB_MACH] = mach
        diag[b, DB_QBAR] = qbar
        if kind == AERO_DRAG_AREA:
            f = -qbar * par[b, AP_CDA] * par[b, AP_SCALE] / V
            for k in range(3):
                F[b, k] += f * vr[k]
            for k in range(3):  # body-frame force for the diagnostics
                diag[b, DB_FX + k] = f * (
                    Rs[b, 0, k] * vr[0] + Rs[b, 1, k] * vr[1] + Rs[b, 2, k] * vr[2]
                )
            if rigid == 1 and f != 0.0:  # total angle of attack, for the record
                ux, uy, uz = diag[b, DB_FX] / f, diag[b, DB_FY] / f, diag[b, DB_FZ] / f
                diag[b, DB_ALPHA] = np.arctan2(np.sqrt(uy * uy + uz * uz), ux)
            continue
        # body-frame relative velocity u = R^T vr
        u0 = Rs[b, 0, 0] * vr[0] + Rs[b, 1, 0] * vr[1] + Rs[b, 2, 0] * vr[2]
        u1 = Rs[b, 0, 1] * vr[0] + Rs[b, 1, 1] * vr[1] + Rs[b, 2, 1] * vr[2]
        u2 = Rs[b, 0, 2] * vr[0] + Rs[b, 1, 2] * vr[1] + Rs[b, 2, 2] * vr[2]
        lat = np.sqrt(u1 * u1 + u2 * u2)
        alpha = np.arctan2(lat, u0)
        diag[b, DB_ALPHA] = alpha
        if lat > 1e-12:
            n1, n2 = u1 / lat, u2 / lat
        else:
            n1, n2 = 0.0, 0.0
        S, L = par[b, AP_SREF], par[b, AP_LREF]
        scale = par[b, AP_SCALE]
        damp = 0.0
        if kind == AERO_CAPSULE:
            i, fm = _bracket(mach, cap_mach)
            j, fa = _bracket(alpha, cap_alpha)
            w00 = (1 - fm) * (1 - fa)
            w01 = (1 - fm) * fa
            w10 = fm * (1 - fa)
            w11 = fm * fa
            cc = cap_coef
            CA = scale * (
                w00 * cc[i, j, 0]
                + w01 * cc[i, j + 1, 0]
                + w10 * cc[i + 1, j, 0]
                + w11 * cc[i + 1, j + 1, 0]
            )
            CN = scale * (
                w00 * cc[i, j, 1]
                + w01 * cc[i, j + 1, 1]
                + w10 * cc[i + 1, j, 1]
                + w11 * cc[i + 1, j + 1, 1]
            )
            Cm = scale * (
                w00 * cc[i, j, 2]
                + w01 * cc[i, j + 1, 2]
                + w10 * cc[i + 1, j, 2]
                + w11 * cc[i + 1, j + 1, 2]
            )
            damp = interp1(mach, cap_mach, cap_cmq) * scale
            if wrist[0] == 1.0 and int(wrist[1]) == b:
                infl = _inflation(t, pp, pc_infl)
                diag[b, DB_INFL] = infl
                D = qbar * wrist_par[0] * wrist_par[1] * interp1(mach, pc_mach, pc_mmult) * infl
                _wrist_drag(b, D, V, wrist, ws)
        else:  # parachute, about the confluence point
            infl = _inflation(t, pp, pc_infl)
            diag[b, DB_INFL] = infl
            CN0 = _interp_col(alpha, pc_alpha, pc_coef, 0)
            CA0 = _interp_col(alpha, pc_alpha, pc_coef, 1)
            Cm0 = _interp_col(alpha, pc_alpha, pc_coef, 2)
            d = pp[PC_DISP]
            CN = CN0 * (1.0 + d * pp[PC_S_CN])
            CA = CA0 * interp1(mach, pc_mach, pc_mmult) * (1.0 - d * pp[PC_S_CA])
            Cm = Cm0 * (1.0 - d * pp[PC_S_CM])
            if pp[PC_BR_AMP] != 0.0:
                tb = t - pp[PC_BR_T0]
                if tb >= 0.0 and tb <= pp[PC_BR_DUR]:
                    CA *= 1.0 + pp[PC_BR_AMP] * np.sin(2.0 * np.pi * pp[PC_BR_FREQ] * tb)
            g = infl * scale
            CN *= g
            CA *= g
            Cm *= g
        qS = qbar * S
        Fb0 = -qS * CA
        Fb1 = -qS * CN * n1
        Fb2 = -qS * CN * n2
        diag[b, DB_FX], diag[b, DB_FY], diag[b, DB_FZ] = Fb0, Fb1, Fb2
        for k in range(3):
            F[b, k] += Rs[b, k, 0] * Fb0 + Rs[b, k, 1] * Fb1 + Rs[b, k, 2] * Fb2
        # static moment about the reference point: qSL Cm (n x e_x) = qSL Cm (0, n2, -n1)
        qSL = qS * L
        m1 = qSL * Cm * n2
        m2 = -qSL * Cm * n1
        if damp != 0.0 and rigid == 1:  # pitch/yaw damping on the transverse rates
            kd = qSL * L / (2.0 * V) * damp
            m1 += kd * y[o + 11]
            m2 += kd * y[o + 12]
        # transfer to the CG: M_cg = M_ref + r_ref x F
        rx, ry, rz = par[b, AP_RX], par[b, AP_RY], par[b, AP_RZ]
        Mb[b, 0] += ry * Fb2 - rz * Fb1
        Mb[b, 1] += m1 + rz * Fb0 - rx * Fb2
        Mb[b, 2] += m2 + rx * Fb1 - ry * Fb0
        continue


@njit
def _interp_col(x: float, xs: np.ndarray, ys: np.ndarray, col: int) -> float:
    """interp1 on one column of a 2-D table (no view)."""
    n = xs.shape[0]
    if x <= xs[0]:
        return ys[0, col]
    if x >= xs[n - 1]:
        return ys[n - 1, col]
    i = np.searchsorted(xs, x) - 1
    f = (x - xs[i]) / (xs[i + 1] - xs[i])
    return ys[i, col] + f * (ys[i + 1, col] - ys[i, col])


@njit
def _wrist_drag(b: int, D: float, V: float, wrist: np.ndarray, ws: Work) -> None:
    """Wrist mode: the parachute as a pure drag D [N] on the capsule, along the
    air-relative velocity, applied at the riser attachment (no parachute body)."""
    vr, Rs = ws.vr, ws.Rs
    c = -D / V
    for k in range(3):
        ws.F[b, k] += c * vr[k]
    fb0 = c * (Rs[b, 0, 0] * vr[0] + Rs[b, 1, 0] * vr[1] + Rs[b, 2, 0] * vr[2])
    fb1 = c * (Rs[b, 0, 1] * vr[0] + Rs[b, 1, 1] * vr[1] + Rs[b, 2, 1] * vr[2])
    fb2 = c * (Rs[b, 0, 2] * vr[0] + Rs[b, 1, 2] * vr[1] + Rs[b, 2, 2] * vr[2])
    px, py, pz = wrist[2], wrist[3], wrist[4]
    ws.Mb[b, 0] += py * fb2 - pz * fb1
    ws.Mb[b, 1] += pz * fb0 - px * fb2
    ws.Mb[b, 2] += px * fb1 - py * fb0
