"""The flight software's own control model of the vehicle, and the frame helpers shared by
the entry (RCS) and descent (engine) controllers.

Everything here is built from the FSW's parameter file (config/fsw/phoenix_control.yaml),
never from the truth. Frames:
- body: the capsule/lander structural frame (origin at the heatshield nose, +x forward
  along the symmetry axis = toward the ground under the parachute and in descent);
  thruster positions [m] and force directions [-] are given in it, moments are taken
  about the CG station of the configuration being controlled;
- MCI: Mars-centred inertial, z along the spin axis; attitude q_body_mci (x, y, z, w)
  rotates body components into MCI: v_mci = R(q) v_body;
- ENU: local east-north-up at the vehicle (spherical: up = r/|r|).
Units SI throughout (m, s, kg, N, rad).
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np

from edl_core.rotation import cross, dcm_from_quat, norm

AXES = ("x", "y", "z")


def body_dcm(q: np.ndarray) -> np.ndarray:
    """Body -> MCI rotation of a navigated attitude quaternion, renormalised first."""
    q = np.asarray(q, float)
    return dcm_from_quat(q / norm(q))


@dataclass
class ThrusterSet:
    """Thrusters: positions [n, 3] m (body), unit force directions [n, 3], thrust [N]."""

    positions: np.ndarray
    directions: np.ndarray
    thrust: float

    @property
    def n(self) -> int:
        return len(self.positions)

    def wrench_matrix(self, cg_station: float) -> np.ndarray:
        """[6, n]: body force [N] (rows 0-2) and moment about the CG [N m] (rows 3-5) of
        each thruster fully on; the CG lies on the symmetry axis at `cg_station` [m]."""
        cg = np.array([cg_station, 0.0, 0.0])
        f = self.directions * self.thrust
        m = np.cross(self.positions - cg, f)
        return np.vstack([f.T, m.T])


def rcs_set(p: dict) -> ThrusterSet:
    """The RCS thrusters of the FSW model (section `rcs`)."""
    d = np.asarray(p["directions"], float)
    return ThrusterSet(
        np.asarray(p["positions"], float),
        d / np.linalg.norm(d, axis=1)[:, None],
        float(p["thrust"]),
    )


def engine_set(p: dict) -> ThrusterSet:
    """The 12 descent engines of the FSW model (section `engines`): clusters at
    `cluster_angles` about +x (angle from +y toward +z), three engines `engine_spread`
    apart, exit plane at `station`, each thrusting along -x canted `cant` outward."""
    cant, spread = float(p["cant"]), float(p["engine_spread"])
    pos, dirs = [], []
    for a0 in p["cluster_angles"]:
        for a in (a0 - spread, a0, a0 + spread):
            radial = np.array([0.0, np.cos(a), np.sin(a)])
            pos.append(np.array([p["station"], 0.0, 0.0]) + p["cluster_radius"] * radial)
            dirs.append(-np.cos(cant) * np.array([1.0, 0.0, 0.0]) - np.sin(cant) * radial)
    return ThrusterSet(np.array(pos), np.array(dirs), float(p["thrust"]))


@dataclass
class AxisGroup:
    """Thrusters fired together for a torque of one sign about one body axis."""

    indices: tuple[int, ...]
    torque: float  # [N m] on-axis torque of the group fully on (> 0)


def axis_groups(moments: np.ndarray, purity: float) -> list[tuple[AxisGroup, AxisGroup]]:
    """For each body axis, the (positive, negative) torque groups: the smallest sets of
    thrusters (one or two) whose off-axis torque is below `purity` times the on-axis
    torque, the strongest such set. `moments` is [3, n] (N m per thruster fully on)."""
    n = moments.shape[1]
    cands = [(i,) for i in range(n)] + list(combinations(range(n), 2))
    out = []
    for ax in range(3):
        pair = []
        for sign in (1.0, -1.0):
            best: AxisGroup | None = None
            for size in (1, 2):
                for c in (c for c in cands if len(c) == size):
                    tq = moments[:, list(c)].sum(axis=1) * sign
                    on = tq[ax]
                    off = np.linalg.norm(np.delete(tq, ax))
                    if on > 0 and off <= purity * on and (best is None or on > best.torque):
                        best = AxisGroup(c, float(on))
                if best is not None:
                    break
            if best is None:
                raise ValueError(f"no RCS thruster group gives {'+-'[sign < 0]}{AXES[ax]} torque")
            pair.append(best)
        out.append((pair[0], pair[1]))
    return out


def rcs_on_times(
    impulse: np.ndarray, groups: list[tuple[AxisGroup, AxisGroup]], n: int, dt: float, min_on: float
) -> np.ndarray:
    """On-times [s] (0..dt) of n thrusters delivering the per-axis angular impulse
    `impulse` [N m s] (body axes); pulses shorter than `min_on` are dropped."""
    on = np.zeros(n)
    for ax in range(3):
        h = float(impulse[ax])
        if h == 0.0:
            continue
        g = groups[ax][0 if h > 0 else 1]
        t = min(abs(h) / g.torque, dt)
        if t >= min_on:
            on[list(g.indices)] += t
    return np.minimum(on, dt)


def pointing_error(x_des_body: np.ndarray) -> np.ndarray:
    """Rotation vector [rad] (body axes, no x component) turning body +x onto the unit
    vector `x_des_body` by the shortest path."""
    x = np.asarray(x_des_body, float)
    d = x / norm(x)
    axis = np.array([0.0, -d[2], d[1]])  # e_x cross d
    s = norm(axis)
    ang = float(np.arctan2(s, d[0]))
    if s < 1e-12:
        return np.zeros(3) if d[0] > 0 else np.array([0.0, np.pi, 0.0])
    return axis / s * ang


def enu_in_body(r_mci: np.ndarray, R_body_mci: np.ndarray, up_body: np.ndarray) -> np.ndarray:
    """[3, 3] columns: local east, north, up in body components. Up is the navigation's
    `up_body`; east is the spin axis cross the position (MCI) rotated into the body and
    made orthogonal to up."""
    up = np.asarray(up_body, float) / norm(up_body)
    # edl_core.rotation.cross: np.cross's products and differences on floats (np.cross
    # costs ~16 us on a single pair)
    east_mci = cross(_SPIN_AXIS, r_mci)
    east = R_body_mci.T @ (east_mci / norm(east_mci))
    east = east - np.dot(east, up) * up
    east /= norm(east)
    E = np.empty((3, 3))  # np.column_stack's C-ordered result, filled by column
    E[:, 0], E[:, 1], E[:, 2] = east, cross(up, east), up
    return E


_SPIN_AXIS = np.array([0.0, 0.0, 1.0])  # MCI z (the onboard spin axis)


def gravity_magnitude(r_mci: np.ndarray, gm: float) -> float:
    """Point-mass gravitational acceleration [m/s^2] at MCI position r [m]."""
    r2 = float(np.dot(r_mci, r_mci))
    return gm / r2
