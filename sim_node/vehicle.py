"""The Phoenix flight train as data: parts, composite rigid bodies and lines (the aero
tables they carry: aero_tables.py).

Loaded from config/vehicle/*.yaml (units and sources there). Nothing here integrates;
core.py assembles these into the arrays of dynamics.Model.

Body frames: a capsule-family body (entry vehicle, backshell+lander, lander, backshell,
heatshield) uses the capsule structural frame's axes (x forward along the symmetry axis)
with its origin moved to the body's CG; `cg` keeps where that CG sits in the structural
frame, so attachment points given as structural stations convert by subtracting it. The
parachute uses its own frame (origin at the confluence point, x toward the confluence).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from edl_core import blas
from edl_core.jit import njit
from edl_core.params import (
    Opt,
    Qty,
    check_inertia,
    inertia_tensor,
    load,
)

from . import dynamics as dyn
from .actuators import ENGINE_SCHEMA, RCS_SCHEMA, Thrusters, engines_from, rcs_from
from .aero_tables import CapsuleAero, load_capsule_aero

_PART = {
    "mass": Qty("kg", min=0, min_exclusive=True),
    "cg": Qty("m", shape=(3,)),
    "moments": Qty("kg*m^2", min=0, min_exclusive=True, shape=(3,)),
    "products": Qty("kg*m^2", shape=(3,)),
}
_LINE = {
    "stiffness": Qty("N/m", min=0, min_exclusive=True),
    "damping": Qty("N*s/m", min=0),
    "unstretched_length": Qty("m", min=0, min_exclusive=True),
}
VEHICLE_SCHEMA = {
    "parts": {k: dict(_PART) for k in ("heatshield", "backshell", "lander", "parachute_pack")},
    "parachute": {
        "mass": Qty("kg", min=0, min_exclusive=True),
        "cg_aft_of_confluence": Qty("m", min=0, min_exclusive=True),
        "moments": Qty("kg*m^2", min=0, min_exclusive=True, shape=(3,)),
        "products": Qty("kg*m^2", shape=(3,)),
        "nominal_diameter": Qty("m", min=0, min_exclusive=True),
        "entrained_air_volume": Qty("m^3", min=0),
        "lateral_apparent_volume": Qty("m^3", min=0),
        "apparent_mass_aft_of_confluence": Qty("m", min=0),
        "aero_point_aft_of_confluence": Qty("m", min=0),
    },
    "junction": {
        "model": Opt(str, choices=("massless", "point_mass")),
        "mass": Qty("kg", min=0, min_exclusive=True),
    },
    "lines": {
        "riser": dict(_LINE),
        "bridle": {
            **_LINE,
            "plate_station": Qty("m"),
            "plate_radius": Qty("m", min=0),
            "clock_angles": Qty("deg", shape=(3,)),
        },
    },
    "imu": {"position": Qty("m", shape=(3,)), "orientation_rpy": Qty("deg", shape=(3,))},
    "legs": {
        "footpad_station": Qty("m"),
        "footpad_radius": Qty("m", min=0),
        "clock_angles": Qty("deg", shape=(3,)),
        "stowed_footpad_station": Qty("m"),
        "deploy_transient": Qty("s", min=0),
    },
    "mortar": {
        "station": Qty("m"),
        "velocity": Qty("m/s", min=0, min_exclusive=True),
        "pitch": Qty("deg", min=-90, max=90),
        "yaw": Qty("deg", min=-90, max=90),
        "parachute_pitch": Qty("deg", min=90, max=270),
    },
    "heatshield_separation": {"delta_v": Qty("m/s", min=0)},
    "rcs": RCS_SCHEMA,
    "descent_engines": ENGINE_SCHEMA,
}

# Parts of the entry vehicle, and of the capsule under the parachute.
ENTRY_PARTS = ("heatshield", "backshell", "lander", "parachute_pack")
CAPSULE_UNDER_CHUTE = ("backshell", "lander")


@dataclass
class Part:
    name: str
    mass: float
    cg: np.ndarray
    J: np.ndarray  # about its own CG, structural axes


@dataclass
class BodyDef:
    """A body of the multi-body system (what it is, not where it is)."""

    name: str
    rigid: bool
    mass: float
    J: np.ndarray
    cg: np.ndarray  # CG in the body's structural frame
    parts: tuple[str, ...] = ()
    aero_kind: int = dyn.AERO_NONE
    aero_par: np.ndarray = field(default_factory=lambda: np.zeros(7))
    air_volume: float = 0.0  # [m^3] apparent (entrained) air along the body x axis
    air_lateral: float = 0.0  # [m^3] apparent air across the x axis
    air_point: np.ndarray = field(default_factory=lambda: np.zeros(3))  # where it acts, rel. CG
    aero_point: np.ndarray = field(default_factory=lambda: np.zeros(3))  # air-data point, rel. CG


@dataclass
class LineDef:
    name: str
    body_a: str
    body_b: str
    point_a: np.ndarray  # structural frame of body a (ignored for 3-DOF)
    point_b: np.ndarray
    stiffness: float
    damping: float
    unstretched_length: float


def combine(parts: list[Part]) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass [kg], CG [m] and inertia about that CG [kg m^2] of rigidly joined parts: m =
    sum of the masses, cg = sum(m_i cg_i) / m, J = sum(J_i + m_i (|d_i|^2 I - d_i d_i^T))
    with d_i = cg_i - cg (_combine: numpy's and Python's operations in their order; the
    lander's body is combined again at every burning cycle)."""
    cg, J = np.empty(3), np.empty((3, 3))
    m = _combine(
        np.array([p.mass for p in parts], dtype=float),
        np.array([p.cg for p in parts], dtype=float).reshape(len(parts), 3),
        np.array([p.J for p in parts], dtype=float).reshape(len(parts), 3, 3),
        cg,
        J,
    )
    return m, cg, J


@njit
def _combine(
    masses: np.ndarray, cgs: np.ndarray, Js: np.ndarray, cg: np.ndarray, J: np.ndarray
) -> float:
    """combine's sums, each as its numpy form makes it: Python's sum() from 0 (a float
    sum, then an array sum 0 + m_0 cg_0 + ...), numpy's dot of d with itself (BLAS,
    edl_core.blas.dot), |d|^2 times the identity less the outer product, element by
    element, added to a zero J part by part."""
    k = masses.shape[0]
    m = 0.0
    for a in range(k):
        m += masses[a]
    for j in range(3):
        s = 0.0
        for a in range(k):
            s += masses[a] * cgs[a, j]
        cg[j] = s / m
    d = np.empty(3)
    for r in range(3):
        for c in range(3):
            J[r, c] = 0.0
    for a in range(k):
        for j in range(3):
            d[j] = cgs[a, j] - cg[j]
        dd = blas.dot(3, d, d)
        for r in range(3):
            for c in range(3):
                eye = 1.0 if r == c else 0.0
                J[r, c] += Js[a, r, c] + masses[a] * (dd * eye - d[r] * d[c])
    return m


@dataclass
class Vehicle:
    parts: dict[str, Part]
    parachute: dict
    junction_mass: float
    junction_model: str  # massless (the paper's massless lines) or point_mass
    lines: dict
    imu_position: np.ndarray
    imu_rpy: np.ndarray
    footpad_station: float
    footpad_radius: float
    footpad_clock: np.ndarray  # [rad] the three legs about the axis, from +y toward +z
    stowed_footpad_station: float
    leg_deploy_transient: float
    mortar: dict
    heatshield_delta_v: float
    rcs: Thrusters
    engines: Thrusters
    propellant: float
    capsule_aero: CapsuleAero

    @classmethod
    def from_files(cls, vehicle_path: str | Path, aero_path: str | Path) -> Vehicle:
        def check(d, problems):
            for name, p in d["parts"].items():
                check_inertia(
                    inertia_tensor(p["moments"], p["products"]),
                    f"parts.{name}.moments/products",
                    problems,
                )
            pc = d["parachute"]
            check_inertia(
                inertia_tensor(pc["moments"], pc["products"]),
                "parachute.moments/products",
                problems,
            )
            b = d["lines"]["bridle"]
            if b["plate_radius"] >= b["unstretched_length"]:
                problems.append("lines.bridle.plate_radius: must be below the leg length")

        d = load(vehicle_path, VEHICLE_SCHEMA, check)
        parts = {
            n: Part(
                n,
                float(p["mass"]),
                np.asarray(p["cg"], float),
                inertia_tensor(p["moments"], p["products"]),
            )
            for n, p in d["parts"].items()
        }
        return cls(
            parts=parts,
            parachute=d["parachute"],
            junction_mass=float(d["junction"]["mass"]),
            junction_model=str(d["junction"]["model"]),
            lines=d["lines"],
            imu_position=np.asarray(d["imu"]["position"], float),
            imu_rpy=np.asarray(d["imu"]["orientation_rpy"], float),
            footpad_station=float(d["legs"]["footpad_station"]),
            footpad_radius=float(d["legs"]["footpad_radius"]),
            footpad_clock=np.asarray(d["legs"]["clock_angles"], float),
            stowed_footpad_station=float(d["legs"]["stowed_footpad_station"]),
            leg_deploy_transient=float(d["legs"]["deploy_transient"]),
            mortar=d["mortar"],
            heatshield_delta_v=float(d["heatshield_separation"]["delta_v"]),
            rcs=rcs_from(d["rcs"]),
            engines=engines_from(d["descent_engines"]),
            propellant=float(d["descent_engines"]["propellant"]),
            capsule_aero=load_capsule_aero(aero_path),
        )

    # --- bodies -------------------------------------------------------------------------
    def capsule_body(self, name: str, parts: tuple[str, ...], aero: str) -> BodyDef:
        """A capsule-family rigid body of `parts`; aero 'capsule', 'backshell_lander' or a
        drag-area name ('lander', 'backshell', 'heatshield')."""
        m, cg, J = combine([self.parts[p] for p in parts])
        ca = self.capsule_aero
        par = np.zeros(7)
        if aero in ("capsule", "backshell_lander"):
            kind = dyn.AERO_CAPSULE
            par[dyn.AP_SREF] = ca.ref_area
            par[dyn.AP_LREF] = ca.ref_length
            par[dyn.AP_RX] = ca.ref_station - cg[0]
            par[dyn.AP_RY] = -cg[1]
            par[dyn.AP_RZ] = -cg[2]
            par[dyn.AP_SCALE] = ca.capsule_scale if aero == "capsule" else ca.backshell_lander_scale
        elif aero == "none":
            kind = dyn.AERO_NONE
        else:
            kind = dyn.AERO_DRAG_AREA
            par[dyn.AP_CDA] = ca.drag_area[aero]
            par[dyn.AP_SCALE] = 1.0
        return BodyDef(name, True, m, J, cg, parts, kind, par)

    def parachute_body(self) -> BodyDef:
        pc = self.parachute
        D0 = pc["nominal_diameter"]
        cg = np.array([-pc["cg_aft_of_confluence"], 0.0, 0.0])
        par = np.zeros(7)
        par[dyn.AP_SREF] = np.pi * D0 * D0 / 4.0
        par[dyn.AP_LREF] = D0
        par[dyn.AP_RX] = -cg[0]  # confluence point relative to the CG
        par[dyn.AP_SCALE] = 1.0
        J = inertia_tensor(pc["moments"], pc["products"])
        aft = float(pc["cg_aft_of_confluence"])  # parachute frame: aft of the confluence is -x
        return BodyDef(
            "parachute",
            True,
            float(pc["mass"]),
            J,
            cg,
            (),
            dyn.AERO_PARACHUTE,
            par,
            air_volume=float(pc["entrained_air_volume"]),
            air_lateral=float(pc["lateral_apparent_volume"]),
            air_point=np.array([aft - pc["apparent_mass_aft_of_confluence"], 0.0, 0.0]),
            aero_point=np.array([aft - pc["aero_point_aft_of_confluence"], 0.0, 0.0]),
        )

    @property
    def massless_junction(self) -> bool:
        return self.junction_model == "massless"

    def junction_body(self) -> BodyDef:
        """The riser/bridle junction: a 3-DOF point mass (`junction.mass`), or the massless
        junction's placeholder (no mass: the paper's lines are massless)."""
        m = 0.0 if self.massless_junction else self.junction_mass
        return BodyDef("junction", False, m, np.eye(3), np.zeros(3))

    def pack_body(self) -> BodyDef:
        """The bagged parachute between mortar fire and line stretch (3-DOF)."""
        par = np.zeros(7)
        par[dyn.AP_CDA] = self.capsule_aero.drag_area["parachute_pack"]
        par[dyn.AP_SCALE] = 1.0
        p = self.parts["parachute_pack"]
        return BodyDef(
            "parachute_bag", False, p.mass, np.eye(3), np.zeros(3), (), dyn.AERO_DRAG_AREA, par
        )

    # --- lines --------------------------------------------------------------------------
    def bridle_points(self) -> list[np.ndarray]:
        b = self.lines["bridle"]
        out = []
        for ang in b["clock_angles"]:
            out.append(
                np.array(
                    [
                        b["plate_station"],
                        b["plate_radius"] * np.cos(ang),
                        b["plate_radius"] * np.sin(ang),
                    ]
                )
            )
        return out

    def train_lines(self, capsule: str) -> list[LineDef]:
        """Riser (parachute confluence to junction) and the triple bridle (junction to the
        capsule's plate)."""
        r = self.lines["riser"]
        b = self.lines["bridle"]
        out = [
            LineDef(
                "riser",
                "parachute",
                "junction",
                np.zeros(3),
                np.zeros(3),
                float(r["stiffness"]),
                float(r["damping"]),
                float(r["unstretched_length"]),
            )
        ]
        for i, p in enumerate(self.bridle_points()):
            out.append(
                LineDef(
                    f"bridle_{i + 1}",
                    "junction",
                    capsule,
                    np.zeros(3),
                    p,
                    float(b["stiffness"]),
                    float(b["damping"]),
                    float(b["unstretched_length"]),
                )
            )
        return out

    def junction_station(self) -> float:
        """Structural station of the junction with the bridle legs just straight."""
        b = self.lines["bridle"]
        L, rr = b["unstretched_length"], b["plate_radius"]
        return float(b["plate_station"] - np.sqrt(L * L - rr * rr))
