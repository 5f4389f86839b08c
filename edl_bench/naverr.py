"""Navigation error against truth, from the bag alone (rig side: it reads the truth).

The flight software publishes its navigation solution every cycle (fsw/nav), so the error
is the bag's fsw/nav against the bag's truth/state of the same cycle; nothing is re-run,
and no parameter file is read: where the IMU sits comes from the bag's /tf_static (the
imu frame in the capsule structural frame), the ground radius and Mars' rotation rate
from truth/state itself (|r| - altitude_agl, and the MCI velocity against the
ground-relative ENU one).

Compared point: the IMU's mounting point (what navigation describes), formed from the
truth body carrying the lander: r = r_cg + R (p_imu - cg), v = v_cg + R (w x (p_imu - cg)).
Errors are nav - truth: position [m] (MCI norm), altitude above the ground sphere [m],
ground-relative velocity [m/s] split into vertical (up positive) and horizontal (norm) in
the local ENU of the truth point, and attitude [deg] (angle of R_nav R_true^T).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from edl_bench.bagdata import RunData, TruthSeries
from edl_core.names import Ev, Frame, Source
from edl_core.rotation import dcm_from_quat, dcms_from_quats


def nav_errors(
    navs: list,
    r_cg: np.ndarray,
    v_cg: np.ndarray,
    q: np.ndarray,
    w: np.ndarray,
    lever: np.ndarray,
    omega: float,
    ground_radius: np.ndarray,
) -> list[dict]:
    """The errors (module doc) of n NavSolutions against the truth carrier's CG states
    (MCI, [n, 3]), attitude quaternions (body -> MCI, [n, 4]) and rates ([n, 3]), with
    `lever` the IMU point relative to the CG in body axes ([n, 3]) and the ground radii
    [n]: one dict per solution, formed on arrays (tests/unit/test_naverr.py holds them to
    the per-cycle form they replaced)."""
    if not navs:
        return []
    R = dcms_from_quats(q)
    r = r_cg + np.einsum("nij,nj->ni", R, lever)
    v = v_cg + np.einsum("nij,nj->ni", R, np.cross(w, lever))
    spin = np.array([0.0, 0.0, omega])
    rn = np.linalg.norm(r, axis=1)
    up = r / rn[:, None]
    r_nav = np.array([n.position for n in navs], float)
    v_nav = np.array([n.velocity for n in navs], float)
    dv = (v_nav - np.cross(spin, r_nav)) - (v - np.cross(spin, r))
    dvv = np.einsum("ni,ni->n", dv, up)
    R_nav = dcms_from_quats(np.array([n.orientation for n in navs], float))
    dR = np.einsum("nij,nkj->nik", R_nav, R)
    tr = np.trace(dR, axis1=1, axis2=2)
    att = np.degrees(np.arccos(np.clip(0.5 * (tr - 1.0), -1.0, 1.0)))
    alt_true = rn - ground_radius
    pos = np.linalg.norm(r_nav - r, axis=1)
    hor = np.linalg.norm(dv - dvv[:, None] * up, axis=1)
    return [
        {
            "t": float(n.t),
            "altitude_true_m": float(alt_true[i]),
            "position_m": float(pos[i]),
            "altitude_m": float(n.altitude - alt_true[i]),
            "vertical_velocity_mps": float(dvv[i]),
            "horizontal_velocity_mps": float(hor[i]),
            "attitude_deg": float(att[i]),
            "altitude_sigma_m": float(n.altitude_sigma),
        }
        for i, n in enumerate(navs)
    ]


def imu_station(data: RunData) -> np.ndarray:
    """[m] the IMU in the capsule structural frame, from the bag's /tf_static."""
    tf = data.static_frames.get(Frame.IMU)
    if tf is None or tf.header.frame_id != Frame.CAPSULE_STRUCTURE:
        raise ValueError("the bag has no /tf_static imu frame in capsule_structure")
    return np.asarray(tf.transform.translation, float)


def rotation_rate(tr: TruthSeries) -> float:
    """[rad/s] Mars' rotation rate as the truth applies it: v - v_ground = W x r, with the
    ground-relative velocity taken from ENU to MCI by the carrier's two attitudes."""
    rates = []
    for i in np.linspace(0, len(tr) - 1, min(len(tr), 9)).astype(int):
        if not tr.carrier[i]:
            continue
        enu_to_mci = dcm_from_quat(tr.q_mci[i]) @ dcm_from_quat(tr.q_enu[i]).T
        wxr = tr.v_mci[i] - enu_to_mci @ tr.v_enu[i]
        x, y = tr.r_mci[i, 0], tr.r_mci[i, 1]
        rates.append((wxr[1] * x - wxr[0] * y) / (x * x + y * y))  # W x r = w (-y, x, 0)
    if not rates:
        raise ValueError("no truth of the lander's carrier in the bag")
    return float(np.median(rates))


def from_run(data: RunData) -> dict:
    """Per-cycle navigation errors of a recorded run (its decoded bag), and its flight
    software's events: {'cycles': [...], 'errors': {cycle: dict}, 'events': [Event, ...]}."""
    tr = data.truth
    events = [e for e in data.events if e.source == Source.FSW]
    valid = [n for n in data.nav if n.valid]
    if tr is None or not valid:
        return {"cycles": [], "errors": {}, "events": events}
    p_imu = imu_station(data)
    omega = rotation_rate(tr)
    row = {int(c): i for i, c in enumerate(tr.cycle)}
    pairs = [(nav, row.get(int(nav.cycle))) for nav in valid]
    pairs = [(nav, i) for nav, i in pairs if i is not None and tr.carrier[i]]
    ix = np.array([i for _, i in pairs], dtype=int)
    navs = [nav for nav, _ in pairs]
    found = nav_errors(
        navs,
        tr.r_mci[ix],
        tr.v_mci[ix],
        tr.q_mci[ix],
        tr.w[ix],
        p_imu - tr.cg_station[ix],
        omega,
        np.linalg.norm(tr.r_mci[ix], axis=1) - tr.agl[ix],
    )
    errors = {int(nav.cycle): e for nav, e in zip(navs, found, strict=True)}
    return {"cycles": sorted(errors), "errors": errors, "events": events}


def from_bag(bag: str | Path) -> dict:
    """from_run on a bag directory."""
    from edl_bench.bagdata import read_run

    return from_run(read_run(bag))


def at_events(
    result: dict,
    names: tuple[str, ...] = (
        Ev.ENTRY,
        Ev.MORTAR_FIRE,
        Ev.RADAR_LOCK,
        Ev.LANDER_SEPARATION,
        Ev.CONSTANT_VELOCITY,
        Ev.TOUCHDOWN,
    ),
):
    """The errors at the cycle of each named FSW event (the record's table)."""
    out = {}
    for e in result["events"]:
        if e.name in names and e.cycle in result["errors"]:
            out[e.name] = result["errors"][e.cycle]
    return out
