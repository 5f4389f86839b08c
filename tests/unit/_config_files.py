"""Shared by the parameter-file tests (test_config_model.py, test_capsule_flight.py):
the files read with plain `yaml`, not the project's loader, and converted to SI here."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import yaml

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = REPO / "config" / "scenarios"

# Plain YAML 1.1 reads "4.2828372e13" (no sign in the exponent) as a string: every number
# goes through float(). Units the files may use here and their factors to SI.
TO_SI = {"deg": math.pi / 180.0, "deg/s": math.pi / 180.0}
SI_UNITS = {"-", "m", "m/s", "m^2", "m^3", "kg", "kg*m^2", "N/m", "N*s/m", "s", "rad/s"}
SI_UNITS |= {"m^3/s^2", "J/(kg*K)", "1/rad", "K", "kg/m^3"}

# Packing copies numbers and forms sums and products of them (composite bodies, unit
# conversions): they agree to rounding (~1e-16 relative), far inside this, and any
# modelling change (a missing term, a wrong unit) is far outside it.
REL = 1e-12


def si(node) -> float | np.ndarray:
    """A {value, unit, source} node of a parameter file, in SI."""
    unit = node["unit"]
    assert unit in SI_UNITS or unit in TO_SI, f"unit {unit!r} not known to this test"
    v = node["value"]
    v = np.array([float(x) for x in v]) if isinstance(v, list) else float(v)
    return v * TO_SI.get(unit, 1.0)


def table(node) -> dict[str, np.ndarray]:
    """A {columns, units, rows} table of a parameter file, columns in SI."""
    rows = np.array([[float(x) for x in r] for r in node["rows"]])
    out = {}
    for i, (c, u) in enumerate(zip(node["columns"], node["units"], strict=True)):
        assert u in SI_UNITS or u in TO_SI, f"unit {u!r} not known to this test"
        out[c] = rows[:, i] * TO_SI.get(u, 1.0)
    return out


def scenario_files(path: Path) -> dict[str, Path]:
    raw = yaml.safe_load(path.read_text())
    return {k: (path.parent / v).resolve() for k, v in raw["files"].items()}


def raw(path: Path) -> dict:
    return yaml.safe_load(Path(path).read_text())


def scenario_copy(tmp_path: Path, name: str, **files: str) -> Path:
    """config/scenarios/<name>.yaml copied to tmp_path, with its files made absolute and
    the given roles pointed at other files of config/ (paths relative to config/)."""
    d = raw(SCENARIOS / f"{name}.yaml")
    d["files"] = {k: str((SCENARIOS / v).resolve()) for k, v in d["files"].items()}
    for role, rel in files.items():
        d["files"][role] = str(REPO / "config" / rel)
    out = tmp_path / f"{name}_copy.yaml"
    out.write_text(yaml.safe_dump(d))
    return out


# ------------------------------------------------------------------ mass properties
def part_props(veh: dict, name: str) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, CG and inertia tensor about the part's CG (structural axes) of one part.
    phoenix.yaml: products follow I_xy = integral of x*y dm, listed (Ixy, Ixz, Iyz); the
    tensor's off-diagonal entries are their negatives."""
    p = veh["parts"][name]
    m, cg = si(p["mass"]), si(p["cg"])
    ixx, iyy, izz = si(p["moments"])
    ixy, ixz, iyz = si(p["products"])
    J = np.array([[ixx, -ixy, -ixz], [-ixy, iyy, -iyz], [-ixz, -iyz, izz]])
    return m, cg, J


def composite(veh: dict, parts: tuple[str, ...]) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, CG and inertia about the composite CG of rigidly joined parts, by the
    parallel-axis theorem written out per element: I_xx += m (dy^2 + dz^2), I_xy -= m dx dy."""
    props = [part_props(veh, p) for p in parts]
    m = sum(p[0] for p in props)
    cg = sum(p[0] * p[1] for p in props) / m
    J = np.zeros((3, 3))
    for mi, ci, Ji in props:
        dx, dy, dz = ci - cg
        J += Ji + mi * np.array(
            [
                [dy * dy + dz * dz, -dx * dy, -dx * dz],
                [-dx * dy, dx * dx + dz * dz, -dy * dz],
                [-dx * dz, -dy * dz, dx * dx + dy * dy],
            ]
        )
    return m, cg, J


def close(a, b, rel=REL, abs_=0.0) -> bool:
    return np.allclose(a, b, rtol=rel, atol=abs_)


def ground_radius(mars: dict, site: dict) -> float:
    """[m] the ground sphere: datum ellipsoid at the site's geocentric latitude, plus the
    site's elevation."""
    a, b = si(mars["equatorial_radius"]), si(mars["polar_radius"])
    lat = si(site["latitude"])
    return a * b / math.sqrt((b * math.cos(lat)) ** 2 + (a * math.sin(lat)) ** 2) + si(
        site["ground_elevation"]
    )
