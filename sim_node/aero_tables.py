"""The aerodynamic tables as data: the capsule's (CA, CN, Cm by Mach and angle of attack,
pitch damping, drag areas of the jettisoned bodies) and the parachute's (CN, CA, Cm by
angle of attack, Mach multiplier, inflation, the correlated dispersion, breathing), loaded
from config/vehicle/*.yaml (units and sources there); aero.py evaluates them."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from edl_core.params import ParameterError, Qty, Table, load

_ONE = ("-", "-")
AERO_SCHEMA = {
    "capsule": {
        "reference_diameter": Qty("m", min=0, min_exclusive=True),
        "moment_reference_station": Qty("m"),
        "alphas": Qty("deg", min=0, max=180, shape=(6,)),
        "table": Table(
            (
                "mach",
                "cd0",
                "cd2",
                "cd4",
                "cd6",
                "cd11",
                "cd16",
                "cl2",
                "cl4",
                "cl6",
                "cl11",
                "cl16",
                "cm2",
                "cm4",
                "cm6",
                "cm11",
                "cm16",
            ),
            ("-",) * 17,
            increasing="mach",
        ),
        "high_alpha": Table(
            ("alpha", "ca", "cn", "cm"), ("deg", "-", "-", "-"), increasing="alpha"
        ),
        "pitch_damping": Table(("mach", "cmq"), ("-", "1/rad"), increasing="mach"),
        "coefficient_scale": Qty("-", min=0, min_exclusive=True),
    },
    "backshell_lander": {"coefficient_scale": Qty("-", min=0)},
    "lander": {"drag_area": Qty("m^2", min=0)},
    "backshell": {"drag_area": Qty("m^2", min=0)},
    "heatshield": {"drag_area": Qty("m^2", min=0)},
    "parachute_pack": {"drag_area": Qty("m^2", min=0)},
}


@dataclass
class ParachuteAero:
    alpha: np.ndarray  # rad
    coef: np.ndarray  # [n, 3] CN, CA, Cm
    mach: np.ndarray
    mach_mult: np.ndarray
    inflation: np.ndarray  # [k, 2]
    inflation_time: float  # s
    sensitivity: np.ndarray  # [3] CN, CA, Cm fractional change per unit dispersion scalar
    dispersion: float = 0.0  # the correlated dispersion scalar (-1..+1: the paper's bounds)
    breathing: np.ndarray = field(default_factory=lambda: np.zeros(3))  # amplitude, Hz, s
    source: str = ""
    reference_area: float = 0.0  # m^2, set from the vehicle's nominal diameter


def _pc_schema(n_alpha: int) -> dict:
    return {
        "alphas": Qty("deg", min=0, max=180, shape=(n_alpha,)),
        "cn": Qty("-", shape=(n_alpha,)),
        "ca": Qty("-", shape=(n_alpha,)),
        "cm": Qty("-", shape=(n_alpha,)),
        "mach_multiplier": Table(
            ("mach", "multiplier"), _ONE, increasing="mach", positive=("multiplier",)
        ),
        "inflation": Table(("time_ratio", "ratio"), _ONE, increasing="time_ratio"),
        "inflation_time": Qty("s", min=0, min_exclusive=True),
        "dispersion_sensitivity": Qty("-", shape=(3,)),
        "dispersion": Qty("-", min=-3.0, max=3.0),
        "breathing": {
            "amplitude": Qty("-", min=0.0, max=0.9),
            "frequency": Qty("Hz", min=0.0),
            "duration": Qty("s", min=0.0),
        },
    }


def load_parachute_aero(path: str | Path) -> ParachuteAero:
    from edl_core.params import read_yaml

    raw = read_yaml(path)
    try:
        n = len(raw["alphas"]["value"])
    except (TypeError, KeyError) as exc:
        raise ParameterError(path, ["alphas: missing or not a {value: [...]} list"]) from exc

    def check(d, problems):
        if np.any(np.diff(d["alphas"]) <= 0):
            problems.append("alphas: must be strictly increasing")
        infl = d["inflation"].rows
        if infl[0, 0] != 0.0:
            problems.append("inflation: first time_ratio must be 0")
        if np.any(infl[:, 1] < 0):
            problems.append("inflation: ratio must be >= 0")

    d = load(path, _pc_schema(n), check)
    return ParachuteAero(
        alpha=np.asarray(d["alphas"], float),
        coef=np.column_stack([d["cn"], d["ca"], d["cm"]]),
        mach=d["mach_multiplier"].col("mach"),
        mach_mult=d["mach_multiplier"].col("multiplier"),
        inflation=np.ascontiguousarray(d["inflation"].rows),
        inflation_time=float(d["inflation_time"]),
        sensitivity=np.asarray(d["dispersion_sensitivity"], dtype=float),
        dispersion=float(d["dispersion"]),
        breathing=np.array([d["breathing"][k] for k in ("amplitude", "frequency", "duration")]),
        source=d["inflation"].source,
    )


@dataclass
class CapsuleAero:
    mach: np.ndarray
    alpha: np.ndarray  # rad
    coef: np.ndarray  # [m, n, 3] CA, CN, Cm
    cmq: np.ndarray  # [m]
    ref_area: float
    ref_length: float
    ref_station: float
    capsule_scale: float  # multiplies the entry capsule's CA, CN, Cm and pitch damping
    backshell_lander_scale: float
    drag_area: dict[str, float]


def load_capsule_aero(path: str | Path) -> CapsuleAero:
    d = load(path, AERO_SCHEMA)
    c = d["capsule"]
    tab = c["table"]
    mach = tab.col("mach")
    a_lo = np.asarray(c["alphas"], float)
    names = ("0", "2", "4", "6", "11", "16")
    cd = np.column_stack([tab.col(f"cd{n}") for n in names])
    cl = np.column_stack([np.zeros(len(mach))] + [tab.col(f"cl{n}") for n in names[1:]])
    cm = np.column_stack([np.zeros(len(mach))] + [tab.col(f"cm{n}") for n in names[1:]])
    ca_lo = cd * np.cos(a_lo) - cl * np.sin(a_lo)
    cn_lo = cd * np.sin(a_lo) + cl * np.cos(a_lo)
    hi = c["high_alpha"]
    a_hi = hi.col("alpha")
    if a_hi[0] <= a_lo[-1]:
        raise ParameterError(path, ["capsule.high_alpha: first alpha must exceed the table's last"])
    m = len(mach)
    ca = np.hstack([ca_lo, np.tile(hi.col("ca"), (m, 1))])
    cn = np.hstack([cn_lo, np.tile(hi.col("cn"), (m, 1))])
    cmm = np.hstack([cm, np.tile(hi.col("cm"), (m, 1))])
    coef = np.ascontiguousarray(np.stack([ca, cn, cmm], axis=2))
    pdm = c["pitch_damping"]
    cmq = np.interp(mach, pdm.col("mach"), pdm.col("cmq"))
    D = c["reference_diameter"]
    return CapsuleAero(
        mach=mach,
        alpha=np.concatenate([a_lo, a_hi]),
        coef=coef,
        cmq=cmq,
        ref_area=float(np.pi * D * D / 4.0),
        ref_length=float(D),
        ref_station=float(c["moment_reference_station"]),
        capsule_scale=float(c["coefficient_scale"]),
        backshell_lander_scale=float(d["backshell_lander"]["coefficient_scale"]),
        drag_area={
            k: float(d[k]["drag_area"])
            for k in ("lander", "backshell", "heatshield", "parachute_pack")
        },
    )
