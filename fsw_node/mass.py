"""The onboard mass estimate [kg]: the FSW's own mass table, stepped at its own events,
minus the propellant of the engine duties it commanded (thrust / (Isp g0) per unit duty)."""

from __future__ import annotations

import numpy as np

from edl_core.names import Ev


class MassEstimate:
    """Onboard mass [kg]: the FSW's mass table stepped at its own events, minus the
    propellant of the engine duties it commanded."""

    def __init__(self, m: dict):
        self.m = m
        self.mass = m["entry_mass"]
        self.flow_per_duty = m["engine_thrust"] / (m["engine_isp"] * m["standard_gravity"])

    def event(self, name: str) -> None:
        if name == Ev.HEATSHIELD_JETTISON:
            self.mass -= self.m["heatshield_mass"]
        elif name == Ev.LANDER_SEPARATION:
            self.mass = self.m["lander_mass"]

    def burn(self, duties: list[float], dt: float) -> None:
        if len(duties) == 0:  # no engine commanded (mass - 0.0 would leave it as it is)
            return
        self.mass -= float(np.sum(duties)) * self.flow_per_duty * dt  # numpy's pairwise sum
