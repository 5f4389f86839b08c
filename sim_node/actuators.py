"""Actuators the flight software commands: entry RCS thrusters and the 12 descent engines.

Both are pulse-modulated; within one lock-step cycle a command gives each thruster an
on-time (RCS, seconds) or a duty (engines, 0..1), and the truth applies the cycle-average
force and moment at the thruster's mounting point (the pulse shape inside a 50 ms cycle
is below the vehicle's dynamics). Engines burn propellant at thrust / (Isp g0).
Geometry is in the capsule structural frame (x forward from the nose).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from edl_core.jit import njit
from edl_core.params import STANDARD_GRAVITY, Qty

RCS_SCHEMA = {
    "thrust": Qty("N", min=0),
    "positions": Qty("m", shape=(8, 3)),
    "directions": Qty("-", shape=(8, 3)),
}
ENGINE_SCHEMA = {
    "thrust": Qty("N", min=0),
    "isp": Qty("s", min=0, min_exclusive=True),
    "cant": Qty("deg", min=0, max=45),
    "cluster_radius": Qty("m", min=0),
    "station": Qty("m"),
    "cluster_angles": Qty("deg", shape=(4,)),
    "engine_spread": Qty("deg", min=0, max=30),
    "propellant": Qty("kg", min=0),
}


@dataclass
class Thrusters:
    """A set of thrusters: positions [n, 3] m, unit force directions [n, 3], thrust N."""

    positions: np.ndarray
    directions: np.ndarray
    thrust: float
    isp: float = np.inf

    @property
    def n(self) -> int:
        return len(self.positions)

    def wrench(self, fraction: np.ndarray, cg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Cycle-average body force [N] and moment about `cg` [N m] for per-thruster
        on-fractions in [0, 1]: numpy's
        F = (f[:, None] * directions * thrust).sum(axis=0) and
        M = (arms * (f * thrust)[:, None]).sum(axis=0) of f = clip(fraction, 0, 1), to the
        bit (_wrench_sums; the engines' duties change every powered cycle)."""
        F, M = np.empty(3), np.empty(3)
        _wrench_sums(_f64(fraction), self.directions, self._arms(cg), self.thrust, F, M)
        return F, M

    def _arms(self, cg: np.ndarray) -> np.ndarray:
        """(positions - cg) x directions [m], per thruster: the same while the CG stays
        (the last CG's kept)."""
        key = np.asarray(cg, dtype=float).tobytes()
        last = self.__dict__.get("_arms_last")
        if last is None or last[0] != key:
            last = (key, np.cross(self.positions - cg, self.directions))
            self.__dict__["_arms_last"] = last
        return last[1]

    def mass_flow(self, fraction: np.ndarray) -> float:
        """Propellant flow [kg/s] at the given on-fractions."""
        f = np.clip(np.asarray(fraction, dtype=float), 0.0, 1.0)
        return (
            float(f.sum() * self.thrust / (self.isp * STANDARD_GRAVITY))
            if np.isfinite(self.isp)
            else 0.0
        )


def rcs_from(d: dict) -> Thrusters:
    dirs = np.asarray(d["directions"], float)
    dirs = dirs / np.linalg.norm(dirs, axis=1)[:, None]
    return Thrusters(np.asarray(d["positions"], float), dirs, float(d["thrust"]))


def engines_from(d: dict) -> Thrusters:
    """Four clusters of three engines; each thrusts along -x, canted outward."""
    pos, dirs = [], []
    cant = float(d["cant"])
    spread = float(d["engine_spread"])
    for a0 in d["cluster_angles"]:
        for da in (-spread, 0.0, spread):
            a = a0 + da
            radial = np.array([0.0, np.cos(a), np.sin(a)])
            pos.append(np.array([d["station"], 0.0, 0.0]) + d["cluster_radius"] * radial)
            # exhaust points down (+x) and outward; the force on the lander is the opposite
            dirs.append(-(np.cos(cant) * np.array([1.0, 0, 0]) + np.sin(cant) * radial))
    return Thrusters(np.array(pos), np.array(dirs), float(d["thrust"]), float(d["isp"]))


def _f64(a) -> np.ndarray:
    """A contiguous float64 vector (as given when it already is one)."""
    if type(a) is np.ndarray and a.dtype == np.float64 and a.flags.c_contiguous:
        return a
    return np.ascontiguousarray(a, dtype=float)


@njit
def _wrench_sums(
    f: np.ndarray, d: np.ndarray, arms: np.ndarray, thrust: float, F: np.ndarray, M: np.ndarray
) -> None:
    """Thrusters.wrench's sums into F and M with numpy's operations in numpy's order: the
    clip as np.clip does it (a NaN and a -0.0 pass through), each product as numpy's
    broadcasting forms it ((f d) thrust; arm (f thrust)), and a sum over the first axis of
    an (n, 3) array row after row from the first (numpy's reduction of a non-contiguous
    axis: no pairwise blocks; of no rows, zeros)."""
    if f.shape[0] == 0:
        F[:] = 0.0
        M[:] = 0.0
    for i in range(f.shape[0]):
        c = f[i]
        if c < 0.0:
            c = 0.0
        if c > 1.0:
            c = 1.0
        ct = c * thrust
        for j in range(3):
            fj = (c * d[i, j]) * thrust
            mj = arms[i, j] * ct
            if i == 0:
                F[j], M[j] = fj, mj
            else:
                F[j] += fj
                M[j] += mj
