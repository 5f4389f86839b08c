"""The scripted command timeline: a truth-side stand-in for flight software.

It turns a parameter file of timed or truth-conditioned actions into the same Command
messages the flight software sends, so the truth can be flown through the whole nominal
EDL without navigation: the conditions read truth (Mach, height above ground), which real
flight software never can. Used by the `scripted` scenario; the closed-loop `nominal`
scenario replaces it by fsw_node.

Each action fires once, when its condition first holds:
  mach_below X       the capsule's (lander carrier's) Mach number below X
  agl_below X        the lander carrier's CG below X m above the ground
  after E + delay    `delay` s after action E fired
and sets pyros, the radar power switch and/or an engine duty held from then on.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from edl_core.contract import Command, Truth
from edl_core.params import ListOf, Opt, ParameterError, Qty, load

SCHEMA = {
    "actions": ListOf(
        {
            "name": Opt(str),
            "pyro": Opt(str, optional=True, default=None),
            "radar_power": Opt(bool, optional=True, default=None),
            "engine_duty": Qty("-", min=0.0, max=1.0, optional=True, default=None),
            "mach_below": Qty("-", min=0.0, optional=True, default=None),
            "agl_below": Qty("m", optional=True, default=None),
            "after": Opt(str, optional=True, default=None),
            "delay": Qty("s", min=0.0, optional=True, default=None),
        },
        min_len=1,
    ),
}


@dataclass
class Action:
    name: str
    pyro: str | None
    radar_power: bool | None
    engine_duty: float | None
    mach_below: float | None
    agl_below: float | None
    after: str | None
    delay: float
    fired_at: float | None = None


class ScriptedCommander:
    def __init__(self, path: str | Path, n_engines: int, n_rcs: int):
        def check(d, problems):
            names = [a["name"] for a in d["actions"]]
            for i, a in enumerate(d["actions"]):
                conds = [
                    a["mach_below"] is not None,
                    a["agl_below"] is not None,
                    a["after"] is not None,
                ]
                if sum(conds) != 1:
                    problems.append(
                        f"actions[{i}]: needs exactly one of mach_below, agl_below, after"
                    )
                if a["after"] is not None and a["after"] not in names:
                    problems.append(f"actions[{i}].after: no action named {a['after']!r}")

        d = load(path, SCHEMA, check)
        self.actions = [
            Action(
                a["name"],
                a["pyro"],
                a["radar_power"],
                a["engine_duty"],
                a["mach_below"],
                a["agl_below"],
                a["after"],
                float(a["delay"] or 0.0),
            )
            for a in d["actions"]
        ]
        self.n_engines, self.n_rcs = n_engines, n_rcs
        self.duty = 0.0
        self.radar = False

    def _holds(self, a: Action, t: float, mach: float, agl: float) -> bool:
        if a.mach_below is not None:
            return 0.0 < mach < a.mach_below
        if a.agl_below is not None:
            return agl < a.agl_below
        by_name = self.__dict__.get("_by_name")
        if by_name is None:  # the first action of each name, as a search from the front
            by_name = self.__dict__["_by_name"] = {}
            for x in self.actions:
                by_name.setdefault(x.name, x)
        prev = by_name[a.after]
        return prev.fired_at is not None and t >= prev.fired_at + a.delay - 1e-9

    def command(self, truth: Truth) -> Command:
        """Command of the cycle, from the truth snapshot."""
        carrier = next((b for b in truth.bodies if "lander" in b.parts), None)
        mach = carrier.mach if carrier else 0.0
        agl = carrier.altitude_agl if carrier else float("nan")
        return self.command_at(truth.cycle, truth.t, mach, agl)

    def command_at(self, cycle: int, t: float, mach: float, agl: float) -> Command:
        """Command of the cycle from the lander carrier's Mach and height above ground."""
        # Command(cycle, t) without the constructor's call, every field in its order
        cmd = object.__new__(Command)
        cmd.__dict__.update(
            cycle=cycle, t=t, pyro=[], radar_power=False, rcs_on_time=[], engine_duty=[]
        )
        for a in self.actions:
            if a.fired_at is None and self._holds(a, t, mach, agl):
                a.fired_at = t
                if a.pyro:
                    cmd.pyro.append(a.pyro)
                if a.radar_power is not None:
                    self.radar = a.radar_power
                if a.engine_duty is not None:
                    self.duty = a.engine_duty
        cmd.radar_power = self.radar
        cmd.engine_duty = list(np.full(self.n_engines, self.duty)) if self.duty > 0 else []
        return cmd


def load_commander(path: str | Path, vehicle) -> ScriptedCommander:
    try:
        return ScriptedCommander(path, vehicle.engines.n, vehicle.rcs.n)
    except KeyError as exc:  # pragma: no cover - schema guarantees the keys
        raise ParameterError(path, [f"bad action: {exc}"]) from exc
