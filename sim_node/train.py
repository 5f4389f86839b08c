"""The flight train as a typed value: which bodies fly, their states, the lines joining them.

A `Train` is what changes at an EDL event (mortar fire, line stretch, heatshield jettison,
lander separation): events.py takes a train and returns the next one, assembly.py packs
one into the integrator's arrays, outputs.py reads one for the truth snapshot. The
`Environment` is what does not change: the planet, the site, the atmosphere, the winds.

State vector of a body (SI; frames in edl_core.frames and dynamics.py): a 6-DOF body
[r_N (3) m, v_N (3) m/s, q_BN (4) scalar-last, omega_BN_B (3) rad/s]; a 3-DOF body [r_N, v_N].
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from edl_core.frames import Planet, Site, enu_axes_fixed

from .atmosphere import Atmosphere
from .vehicle import BodyDef, LineDef
from .winds import Winds

# Sim time of mortar fire before it happens, and for a parachute inflated before the start
# (drop cases): far outside any run, so the inflation clock reads 0 or fully open.
NOT_FIRED = 1e9
INFLATED_BEFORE_START = -1e9


@dataclass(frozen=True)
class Environment:  # cached_property needs a __dict__: frozen, not slotted
    planet: Planet
    site: Site
    atmosphere: Atmosphere
    winds: Winds

    @cached_property
    def ground_radius(self) -> float:
        """[m] radius of the ground sphere through the site (MCI origin at Mars' centre)."""
        return self.site.ground_radius(self.planet)

    @cached_property
    def enu_axes(self) -> np.ndarray:
        """Rows east, north, up of the site ENU frame in Mars-fixed components."""
        return enu_axes_fixed(self.site.latitude, self.site.longitude)

    @cached_property
    def origin_enu(self) -> np.ndarray:
        """The site origin (Mars-fixed) in ENU components: ENU position = A r_F - this."""
        return self.enu_axes @ self.site.origin_fixed(self.planet)


@dataclass(frozen=True)
class Wrist:
    """Wrist mode: the parachute as pure drag on `body`, applied at `point` (that body's
    structural frame), instead of a parachute body on its lines."""

    body: str
    point: np.ndarray


@dataclass
class Train:
    bodies: list[BodyDef]
    states: list[np.ndarray]
    lines: list[LineDef] = field(default_factory=list)
    configuration: str = ""
    t_mortar: float = NOT_FIRED  # [s] sim time of mortar fire (the inflation clock)
    wrist: Wrist | None = None
    # jettisoned bodies at rest on the ground (they turn with Mars; see dynamics.py)
    grounded: frozenset[str] = frozenset()

    def __post_init__(self) -> None:
        if len(self.bodies) != len(self.states):
            raise ValueError(f"{len(self.bodies)} bodies but {len(self.states)} states")
        for b, s in zip(self.bodies, self.states, strict=True):
            n = 13 if b.rigid else 6
            if s.shape != (n,):
                raise ValueError(f"body {b.name}: state of shape {s.shape}, expected ({n},)")

    @property
    def names(self) -> list[str]:
        return [b.name for b in self.bodies]

    def index(self, name: str) -> int:
        for i, b in enumerate(self.bodies):
            if b.name == name:
                return i
        raise KeyError(f"no body named {name!r} (bodies: {self.names})")

    def has(self, name: str) -> bool:
        return any(b.name == name for b in self.bodies)

    def carrier_of(self, part: str) -> int:
        """Index of the body that carries `part`, -1 if none does."""
        for i, b in enumerate(self.bodies):
            if part in b.parts:
                return i
        return -1

    def with_states(self, states: list[np.ndarray]) -> Train:
        return replace(self, states=[np.array(s, dtype=float) for s in states])

    def copy(self) -> Train:
        return replace(
            self,
            bodies=list(self.bodies),
            states=[s.copy() for s in self.states],
            lines=list(self.lines),
        )
