"""Winds: east and north wind [m/s] against altitude above the local ground [m].

The wind is the velocity of the air over the ground (the co-rotating planet), in the local
horizontal of the landing-site ENU frame: ``east`` positive toward east, ``north`` positive
toward north (the direction the air moves to, not the meteorological "from"). Altitude is
above the local ground (``altitude_agl``), not above the datum: the truth adds the site's
ground elevation.

``speed_scale`` multiplies both components everywhere (1 as published; the Monte Carlo's
wind dispersion edits it).

Held as a piecewise-linear table in a parameter file (config/winds/) and resampled once
onto a uniform grid for the jitted lookup in dynamics.wind_lookup. The resampling is exact
because the loader requires every knot to lie on the grid (a multiple of ``grid_step`` from
the first knot). Outside the table the end values are held.

``representative: true`` marks a profile that stands in for data we do not have (the
paper's TKE, LES and PEDLAM profiles, its shear suite): its table source must carry an
``E:`` tag.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from edl_core.interp import interp
from edl_core.params import Opt, Qty, Table, load

# A knot is "on the grid" when (h - h_first) / grid_step is within this of an integer:
# parameter files carry decimal metres, so only representation error is tolerated.
KNOT_ON_GRID_TOL = 1e-6

SCHEMA = {
    "name": Opt(str),
    "representative": Opt(bool),
    "grid_step": Qty("m", min=0.1),
    "speed_scale": Qty("-", min=0),
    "profile": Table(
        ("altitude_agl", "east", "north"), ("m", "m/s", "m/s"), increasing="altitude_agl"
    ),
}


def _check(d: dict, problems: list[str]) -> None:
    """Cross-field rules: knots on the grid; representative profiles are tagged E."""
    h = d["profile"].col("altitude_agl")
    k = (h - h[0]) / d["grid_step"]
    off = np.nonzero(np.abs(k - np.round(k)) > KNOT_ON_GRID_TOL)[0]
    if len(off):
        problems.append(
            f"profile: knot at altitude_agl {h[off[0]]} m (row {off[0]}) is not a multiple of "
            f"grid_step ({d['grid_step']} m) from the first knot ({h[0]} m); resampling would "
            f"not be exact ({len(off)} knot(s) off the grid)"
        )
    if d["representative"] and not d["profile"].source.startswith("E:"):
        problems.append(
            "profile: source must start with 'E:' for a representative profile "
            f"(representative: true), got {d['profile'].source!r}"
        )


@dataclass(frozen=True)
class Winds:
    """Uniform-grid wind: h0 [m AGL] first grid altitude, dh [m] step, table [n, 2] of
    (east, north) [m/s] in the local ENU frame."""

    name: str
    h0: float
    dh: float
    table: np.ndarray  # [n, 2] east, north [m/s]
    source: str
    representative: bool = False

    def altitudes(self) -> np.ndarray:
        """The grid altitudes [m above ground]."""
        return self.h0 + self.dh * np.arange(len(self.table))

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """(scalars [h0 m AGL, dh m], table [n, 2] east, north m/s) for the jitted core."""
        return np.array([self.h0, self.dh]), np.ascontiguousarray(self.table)

    def at(self, agl: float) -> np.ndarray:
        """Wind (east, north, up = 0) [m/s] at agl [m above ground]; ends held outside."""
        x = min(max((agl - self.h0) / self.dh, 0.0), float(len(self.table) - 1))  # as np.clip
        cols = self.__dict__.get("_cols")  # the grid index and the two columns, as floats
        if cols is None:
            n = len(self.table)
            cols = self.__dict__["_cols"] = (
                np.arange(n, dtype=float).tolist(),
                self.table[:, 0].tolist(),
                self.table[:, 1].tolist(),
            )
        i, east, north = cols
        # np.interp(x, i, column) each (edl_core.interp: the same arithmetic on floats)
        return np.array([interp(x, i, east), interp(x, i, north), 0.0])

    @classmethod
    def from_file(cls, path: str | Path) -> Winds:
        """Load a parameter file (config/winds/*.yaml); raises ParameterError naming the
        file, the key and the reason when the file is wrong."""
        d = load(path, SCHEMA, _check)
        tab = d["profile"]
        h = tab.col("altitude_agl")
        step = float(d["grid_step"])
        n = int(round((h[-1] - h[0]) / step)) + 1
        grid = h[0] + step * np.arange(n)
        k = float(d["speed_scale"])
        east = np.interp(grid, h, tab.col("east")) * k
        north = np.interp(grid, h, tab.col("north")) * k
        return cls(
            d["name"],
            float(grid[0]),
            step,
            np.column_stack([east, north]),
            tab.source,
            bool(d["representative"]),
        )
