"""Initial states of a run (config/initial/*.yaml): the train and where it flies at t = 0.

- kind `drop`: the deployed parachute, junction and capsule (backshell + lander) stacked
  along the local vertical above the site, moving with the ground, then falling straight
  down at `initial_speed` (0: released at rest), the capsule tilted by `initial_tilt` and
  turning at `initial_rate`;
- kind `flight`: the entry vehicle (all parts) in flight at a given height above the ground,
  ground-relative speed, flight-path angle and azimuth, `downrange_to_site` short of the
  site, its axis `angle_of_attack` above the air-relative velocity in the vertical plane,
  turning at `initial_rate` (a start just before an event of interest, e.g. deploy);
- kind `entry`: the entry vehicle (all parts) coasting from E-10 min: the state at the
  paper's entry interface (radius, inertial speed and flight-path angle), placed
  `downrange_to_site` uprange of the site along the entry azimuth, propagated back over
  the coast time in the same gravity field; attitude along the interface's air-relative
  velocity.
Angles arrive in rad and rates in rad/s from the loader.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from edl_core.frames import enu_axes_fixed, mci_to_fixed
from edl_core.names import Config
from edl_core.params import Opt, ParameterError, Qty, load
from edl_core.rotation import dcm_x_to, quat_from_dcm

from . import dynamics as dyn
from .aero_tables import ParachuteAero
from .integrator import STOP_NONE, rk4_steps
from .train import INFLATED_BEFORE_START, NOT_FIRED, Environment, Train, Wrist
from .vehicle import CAPSULE_UNDER_CHUTE, ENTRY_PARTS, Vehicle

DROP_SCHEMA = {
    "__optional__": True,
    "release_agl": Qty("m", min=0, min_exclusive=True),
    "initial_speed": Qty("m/s", min=0, optional=True, default=0.0),
    "initial_tilt": Qty("deg", min=0, max=90),
    "initial_rate": Qty("deg/s", shape=(3,)),
}
ENTRY_SCHEMA = {
    "__optional__": True,
    "interface_radius": Qty("m", min=3.4e6),
    "interface_speed": Qty("m/s", min=0, min_exclusive=True),
    "interface_flight_path_angle": Qty("deg", min=-90, max=0),
    "interface_azimuth": Qty("deg", min=-360, max=360),
    "downrange_to_site": Qty("m", min=0),
    "coast_time": Qty("s", min=0),
    "coast_step": Qty("s", min=0.001, max=10.0),
}
FLIGHT_SCHEMA = {
    "__optional__": True,
    "altitude_agl": Qty("m", min=0, min_exclusive=True),
    "speed": Qty("m/s", min=0, min_exclusive=True),
    "flight_path_angle": Qty("deg", min=-90, max=90),
    "azimuth": Qty("deg", min=-360, max=360),
    "downrange_to_site": Qty("m", min=0),
    "angle_of_attack": Qty("deg", min=-90, max=90),
    "initial_rate": Qty("deg/s", shape=(3,)),
}
KINDS = ("drop", "entry", "flight")
SCHEMA = {
    "kind": Opt(str, choices=KINDS),
    "description": Opt(str, optional=True, default=""),
    "drop": DROP_SCHEMA,
    "entry": ENTRY_SCHEMA,
    "flight": FLIGHT_SCHEMA,
}


@dataclass(frozen=True)
class InitialState:
    kind: str  # drop | entry
    values: dict  # the kind's section, SI
    path: Path | None = None

    @classmethod
    def from_file(cls, path: str | Path) -> InitialState:
        def check(d, problems):
            if d[d["kind"]] is None:
                problems.append(f"{d['kind']}: missing (kind is '{d['kind']}')")
            for other in KINDS:
                if other != d["kind"] and d[other] is not None:
                    problems.append(f"{other}: not allowed (kind is '{d['kind']}')")

        d = load(path, SCHEMA, check)
        return cls(d["kind"], d[d["kind"]], Path(path).resolve())


def initial_train(
    env: Environment,
    vehicle: Vehicle,
    pc_aero: ParachuteAero,
    init: InitialState,
    wrist: bool = False,
) -> tuple[Train, np.ndarray]:
    """The train at t = 0 and the IMU accumulators (zero)."""
    if init.kind == "drop":
        train = _drop_wrist(env, vehicle, init.values) if wrist else _drop(env, vehicle, init)
        return train, np.zeros(dyn.N_AUX)
    if init.kind == "entry":
        return _entry(env, vehicle, pc_aero, init.values), np.zeros(dyn.N_AUX)
    if init.kind == "flight":
        return _flight(env, vehicle, init.values), np.zeros(dyn.N_AUX)
    raise ParameterError(init.path or "<initial state>", [f"kind: unknown {init.kind!r}"])


_X_DOWN = np.array([[0, 0, 1.0], [0, 1.0, 0], [-1.0, 0, 0]])  # body x, y, z in ENU (columns)


def _site_frame(env: Environment) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(ENU -> MCI rotation at t = 0, site origin in MCI, the planet's spin vector)."""
    pl, site = env.planet, env.site
    E2N = site.enu_to_mci_dcm(pl, 0.0)
    origin = mci_to_fixed(pl, 0.0).T @ site.origin_fixed(pl)
    return E2N, origin, np.array([0.0, 0.0, pl.rotation_rate])


def _drop(env: Environment, v: Vehicle, init: InitialState) -> Train:
    d = init.values
    cap = v.capsule_body("capsule", CAPSULE_UNDER_CHUTE, "backshell_lander")
    chute = v.parachute_body()
    junc = v.junction_body()
    h0 = float(d["release_agl"])
    tilt = float(d["initial_tilt"])
    Rt = np.array([[1, 0, 0], [0, np.cos(tilt), -np.sin(tilt)], [0, np.sin(tilt), np.cos(tilt)]])
    R_be = Rt @ _X_DOWN
    cap_enu = np.array([0.0, 0.0, h0])
    junc_enu = cap_enu + R_be @ np.array([v.junction_station() - cap.cg[0], 0.0, 0.0])
    conf_enu = junc_enu + R_be @ np.array([-v.lines["riser"]["unstretched_length"], 0, 0])
    chute_enu = conf_enu + R_be @ chute.cg
    E2N, origin, wz = _site_frame(env)
    q = quat_from_dcm(E2N @ R_be)
    rate = np.asarray(d["initial_rate"], float)
    fall = E2N @ np.array([0.0, 0.0, -float(d["initial_speed"])])
    states = []
    for b, p_enu in ((cap, cap_enu), (junc, junc_enu), (chute, chute_enu)):
        r = origin + E2N @ p_enu
        vel = np.cross(wz, r) + fall
        if b.rigid:
            w = rate.copy() if b is cap else np.zeros(3)
            states.append(np.concatenate([r, vel, q, w]))
        else:
            states.append(np.concatenate([r, vel]))
    return Train(
        [cap, junc, chute],
        states,
        v.train_lines("capsule"),
        Config.PARACHUTE,
        t_mortar=INFLATED_BEFORE_START,
    )


def _drop_wrist(env: Environment, v: Vehicle, d: dict) -> Train:
    """Wrist mode: one rigid body (capsule + the parachute's mass) with the parachute as
    pure drag at the bridle plate (no junction: the lines are gone)."""
    cap = v.capsule_body("capsule", CAPSULE_UNDER_CHUTE + ("parachute_pack",), "backshell_lander")
    E2N, origin, wz = _site_frame(env)
    r = origin + E2N @ np.array([0.0, 0.0, float(d["release_agl"])])
    vel = np.cross(wz, r) + E2N @ np.array([0.0, 0.0, -float(d["initial_speed"])])
    q = quat_from_dcm(E2N @ _X_DOWN)
    state = np.concatenate([r, vel, q, np.asarray(d["initial_rate"], float)])
    plate = np.array([v.lines["bridle"]["plate_station"], 0.0, 0.0])
    return Train(
        [cap],
        [state],
        [],
        Config.PARACHUTE,
        t_mortar=INFLATED_BEFORE_START,
        wrist=Wrist("capsule", plate),
    )


def interface_state(env: Environment, e: dict) -> tuple[np.ndarray, np.ndarray, float]:
    """MCI position and velocity at the entry interface, and its sim time."""
    pl, site = env.planet, env.site
    t_ei = float(e["coast_time"])
    az = float(e["interface_azimuth"])
    # walk uprange from the site along the great circle with heading az (Mars-fixed)
    A = enu_axes_fixed(site.latitude, site.longitude)
    up0, east0, north0 = A[2], A[0], A[1]
    head = np.cos(az) * north0 + np.sin(az) * east0
    ang = e["downrange_to_site"] / site.ground_radius(pl)
    up = np.cos(ang) * up0 - np.sin(ang) * head
    head_ei = np.sin(ang) * up0 + np.cos(ang) * head  # local heading there, same plane
    r_f = e["interface_radius"] * up
    g = float(e["interface_flight_path_angle"])
    v_f_dir = np.cos(g) * head_ei + np.sin(g) * up
    C = mci_to_fixed(pl, t_ei)
    r = C.T @ r_f
    v = e["interface_speed"] * (C.T @ v_f_dir)  # inertial speed and direction
    return r, v, t_ei


def _flight(env: Environment, v: Vehicle, f: dict) -> Train:
    body = v.capsule_body("capsule", ENTRY_PARTS, "capsule")
    pl, site = env.planet, env.site
    az, gam, aoa = float(f["azimuth"]), float(f["flight_path_angle"]), float(f["angle_of_attack"])
    A = enu_axes_fixed(site.latitude, site.longitude)
    up0, east0, north0 = A[2], A[0], A[1]
    head = np.cos(az) * north0 + np.sin(az) * east0
    ang = f["downrange_to_site"] / site.ground_radius(pl)
    up = np.cos(ang) * up0 - np.sin(ang) * head
    head_here = np.sin(ang) * up0 + np.cos(ang) * head
    r_f = (site.ground_radius(pl) + float(f["altitude_agl"])) * up
    v_dir = np.cos(gam) * head_here + np.sin(gam) * up  # ground-relative, Mars-fixed
    C = mci_to_fixed(pl, 0.0)
    r = C.T @ r_f
    wz = np.array([0.0, 0.0, pl.rotation_rate])
    v_rel = f["speed"] * (C.T @ v_dir)
    vel = v_rel + np.cross(wz, r)
    # body x along the relative wind, pitched up by the angle of attack in the vertical plane
    x_dir = np.cos(aoa) * (C.T @ v_dir) + np.sin(aoa) * (
        C.T @ (np.cos(gam) * up - np.sin(gam) * head_here)
    )
    q = quat_from_dcm(dcm_x_to(x_dir, C.T @ up))
    st = np.concatenate([r, vel, q, np.asarray(f["initial_rate"], float)])
    return Train([body], [st], [], Config.ENTRY, t_mortar=NOT_FIRED)


def _entry(env: Environment, v: Vehicle, pc_aero: ParachuteAero, e: dict) -> Train:
    from .assembly import pack  # assembly needs the train types; packing only here

    body = v.capsule_body("capsule", ENTRY_PARTS, "capsule")
    r_ei, v_ei, t_ei = interface_state(env, e)
    # attitude: x along the interface air-relative velocity
    wz = np.array([0.0, 0.0, env.planet.rotation_rate])
    v_air = v_ei - np.cross(wz, r_ei)
    q = quat_from_dcm(dcm_x_to(v_air, -r_ei))
    st = np.concatenate([r_ei, v_ei, q, np.zeros(3)])
    train = Train([body], [st], [], Config.ENTRY, t_mortar=NOT_FIRED)
    if t_ei > 0:
        # propagate back over the coast in vacuum (gravity only) with the same integrator
        y, M = pack(train, np.zeros(dyn.N_AUX), env, v, pc_aero)
        M.b_aero[:] = 0  # gravity only (a fresh pack: its own buffers)
        h = float(e["coast_step"])
        n = int(np.ceil(t_ei / h))
        db, dl = np.zeros((1, dyn.N_DIAG_BODY)), np.zeros((0, 3))
        rk4_steps(
            t_ei,
            y,
            -t_ei / n,
            n,
            M,
            db,
            dl,
            STOP_NONE,
            -1,
            -1,
            np.zeros((1, 3)),
            0.0,
            False,
            np.zeros_like(y),
        )
        y[6:10] = q  # keep the attitude (torque-free, no rates: unchanged anyway)
        train = train.with_states([y[:13].copy()])
    return train
