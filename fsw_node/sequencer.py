"""The EDL sequencer: an explicit state machine of phases whose transitions are Triggers.

Phases: cruise -> entry -> parachute -> descent_on_chute -> separated -> powered_descent
-> constant_velocity -> landed. Each step below is a Trigger (condition, persistence,
enable window, backup), enabled when the step it follows fired; firing emits the event
of the same name (with the trigger's reason), may fire a pyro and may enter a phase:

  event (-> phase)           enabled by         condition (window; backup)
  entry (entry)              start              sensed |f| >= a_entry, persistent
                                                (backup: timer from the first cycle)
  mortar_fire (parachute)    entry              onboard Mach <= 1.65, persistent (arm
                                                delay; backup: timer)
  heatshield_jettison        mortar_fire        timer 15 s
    (descent_on_chute)
  leg_deploy                 heatshield         timer 10 s
  radar_on                   leg_deploy         timer 50 s (radar power on from here)
  radar_lock                 radar_on           radar altitude accepted, persistent
  lander_separation          radar_on           valid, accepted radar altitude <= 940 m,
    (separated)                                 persistent, after radar_lock (backup: the
                                                radar never locked and the IMU-only
                                                navigated altitude <= 940 m)
  engine_start               lander_separation  timer 0.5 s (free fall)
    (powered_descent)
  constant_velocity          engine_start       navigated altitude <= 45 m, persistent
    (constant_velocity)
  touchdown (landed)         engine_start       a leg switch closed AND navigated altitude
                                                <= gate (switch readings from before the
                                                window are never looked at)
  engine_off                 touchdown          same cycle

Deploy criterion. The paper deploys at Mach 1.65 (~370 m/s); onboard there is no air
data, only navigation, and Phoenix's deploy algorithm was a navigated-velocity trigger
(reformulated late in the project: Grover, Cichy & Desai, AIAA 2008-7218). Here the
threshold speed is Mach 1.65 times the a-priori speed of sound at the navigated altitude
(a table in the FSW file): onboard Mach = |v_rel| / a(h), v_rel the navigated velocity
relative to the rotating planet (a still atmosphere: no wind knowledge). Near the deploy
altitude a(h) changes ~1.4 m/s per km, so this is a velocity trigger of ~370 m/s that is
insensitive to the ~0.5 km pre-radar altitude error, yet follows the Mach condition when
the deploy altitude is dispersed. Not seen onboard: the wind (up to ~20 m/s, ~0.09 in
Mach) and the day's temperature against the a-priori one.

The separation-only sequence (drop case) is one step: lander_separation on a valid radar
altitude, from phase descent_on_chute.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from edl_core.interp import interp
from edl_core.names import Ev, FswPhase, Pyro

from .triggers import Reason, Trigger, always

PHASES = tuple(FswPhase)


@dataclass
class SeqInputs:
    """What the sequencer sees in one cycle (filled by the core from checked inputs)."""

    t: float = 0.0
    sensed_accel: float = math.nan  # [m/s^2] |specific force| of this cycle's IMU sample
    nav_valid: bool = False
    altitude: float = math.nan  # [m] navigated height above ground
    mach: float = math.nan  # onboard Mach estimate
    speed: float = math.nan  # [m/s] navigated planet-relative speed
    speed_of_sound: float = math.nan  # [m/s] a-priori at the navigated altitude
    radar_altitude: float = math.nan  # [m] this cycle's radar altitude (nan if invalid)
    radar_accepted: bool = False  # valid and accepted by navigation (or plausible, no nav)
    legs: list[bool] | None = None  # leg touchdown switches


def seq_inputs(t, sensed, h, speed, a, radar_altitude, accepted, legs) -> SeqInputs:
    """SeqInputs(t=t, ...) of a cycle with valid navigation (mach = speed / a), without the
    constructor's call, every field in its order."""
    seq_in = object.__new__(SeqInputs)
    seq_in.__dict__.update(
        t=t,
        sensed_accel=sensed,
        nav_valid=True,
        altitude=h,
        mach=speed / a,
        speed=speed,
        speed_of_sound=a,
        radar_altitude=radar_altitude,
        radar_accepted=accepted,
        legs=legs,
    )
    return seq_in


@dataclass
class Step:
    trigger: Trigger
    phase: str | None = None  # phase entered when it fires
    pyro: str | None = None  # pyro fired in the same cycle
    enables: tuple[str, ...] = ()  # steps enabled when it fires


@dataclass
class Fired:
    name: str
    reason: str
    pyro: str | None
    phase: str | None


@dataclass
class Sequencer:
    steps: list[Step]
    phase: str
    start: tuple[str, ...] = ()  # steps enabled at the first evaluated cycle
    inp: SeqInputs = field(default_factory=SeqInputs)

    def _named(self) -> dict[str, list[Step]]:
        """The steps of each trigger name, kept while `steps` is the same list."""
        d = self.__dict__.get("_by_name")
        if d is None or d[0] is not self.steps:
            names: dict[str, list[Step]] = {}
            for s in self.steps:
                names.setdefault(s.trigger.name, []).append(s)
            d = self._by_name = (self.steps, names)
        return d[1]

    def step(self, name: str) -> Step:
        s = self._named().get(name)
        if s is None:
            raise KeyError(f"no step {name!r} in the sequence")
        return s[0]

    def _start_triggers(self) -> list:
        """The triggers of the `start` steps, kept while `steps` and `start` are the same."""
        d = self.__dict__.get("_starts")
        if d is None or d[0] is not self.steps or d[1] is not self.start:
            d = self._starts = (self.steps, self.start, [self.step(n).trigger for n in self.start])
        return d[2]

    def fired(self, name: str) -> bool:
        for s in self._named().get(name, ()):  # any(...) without the generator
            if s.trigger.fired_at is not None:
                return True
        return False

    def evaluate(self, inp: SeqInputs) -> list[Fired]:
        """Evaluate the enabled triggers in sequence order; a step enabled by one firing
        in this cycle is evaluated in the same pass (touchdown -> engine_off)."""
        self.inp = inp
        for tr in self._start_triggers():
            if tr.enabled_at is None:  # Trigger.enable's own test, without the call
                tr.enable(inp.t)
        out: list[Fired] = []
        for s in self.steps:
            tr = s.trigger
            if tr.fired_at is not None or tr.enabled_at is None:
                continue  # what Trigger.evaluate returns None for first, without the call
            why = tr.evaluate(inp.t)
            if why is None:
                continue
            out.append(Fired(s.trigger.name, why, s.pyro, s.phase))
            if s.phase is not None:
                self.phase = s.phase
            for n in s.enables:
                self.step(n).trigger.enable(inp.t)
        return out


def _timer(name: str, delay: float, after: str) -> Trigger:
    return Trigger(name, always(f"{delay:g} s after {after}"), arm_delay=delay)


class EdlSequence(Sequencer):
    """The full EDL sequence from parameters `p` (the file's sequence section, SI); the
    entry trigger is enabled at the first cycle (its backup timer counts from there).
    Conditions are bound methods, so a deep copy of the sequencer is a checkpoint."""

    def __init__(self, p: dict):
        super().__init__([], FswPhase.CRUISE, (Ev.ENTRY,))
        self.p = p
        # leg switches read open below the touchdown gate (see _touchdown)
        self.legs_armed: list[bool] = []
        e, m, td = p["entry"], p["mortar_fire"], p["touchdown"]
        self.steps = [
            Step(
                Trigger(Ev.ENTRY, self._entry, e["persistence"], backup_time=e["backup_time"]),
                FswPhase.ENTRY,
                enables=(Ev.MORTAR_FIRE,),
            ),
            Step(
                Trigger(
                    Ev.MORTAR_FIRE,
                    self._mach,
                    m["persistence"],
                    backup_time=m["backup_time"],
                    arm_delay=m["arm_delay"],
                ),
                FswPhase.PARACHUTE,
                Pyro.MORTAR_FIRE,
                (Ev.HEATSHIELD_JETTISON,),
            ),
            Step(
                _timer(Ev.HEATSHIELD_JETTISON, p["heatshield_jettison"]["delay"], "mortar fire"),
                FswPhase.DESCENT_ON_CHUTE,
                Pyro.HEATSHIELD_JETTISON,
                (Ev.LEG_DEPLOY,),
            ),
            Step(
                _timer(Ev.LEG_DEPLOY, p["leg_deploy"]["delay"], "heatshield jettison"),
                None,
                Pyro.LEG_DEPLOY,
                (Ev.RADAR_ON,),
            ),
            Step(
                _timer(Ev.RADAR_ON, p["radar_on"]["delay"], "leg deploy"),
                None,
                None,
                (Ev.RADAR_LOCK, Ev.LANDER_SEPARATION),
            ),
            Step(Trigger(Ev.RADAR_LOCK, self._lock, p["radar_lock"]["persistence"])),
            Step(
                Trigger(
                    Ev.LANDER_SEPARATION,
                    self._separation,
                    p["lander_separation"]["persistence"],
                    backup=self._separation_backup,
                ),
                FswPhase.SEPARATED,
                Pyro.LANDER_SEPARATION,
                (Ev.ENGINE_START,),
            ),
            Step(
                _timer(Ev.ENGINE_START, p["engine_start"]["delay"], "lander separation"),
                FswPhase.POWERED_DESCENT,
                enables=(Ev.CONSTANT_VELOCITY, Ev.TOUCHDOWN),
            ),
            Step(
                Trigger(
                    Ev.CONSTANT_VELOCITY,
                    self._constant_velocity,
                    p["constant_velocity"]["persistence"],
                ),
                FswPhase.CONSTANT_VELOCITY,
            ),
            Step(
                Trigger(Ev.TOUCHDOWN, self._touchdown, td["persistence"]),
                FswPhase.LANDED,
                enables=(Ev.ENGINE_OFF,),
            ),
            Step(Trigger(Ev.ENGINE_OFF, always("touchdown confirmed: engines commanded off"))),
        ]

    def _entry(self) -> tuple[bool, Reason]:
        a, lim = self.inp.sensed_accel, self.p["entry"]["sensed_acceleration"]
        return a >= lim, lambda: f"sensed acceleration {a:.3f} m/s^2 >= {lim:g} m/s^2"

    def _mach(self) -> tuple[bool, Reason]:
        i, lim = self.inp, self.p["mortar_fire"]["mach"]
        return (
            i.nav_valid and i.mach <= lim,
            lambda: (
                f"onboard Mach {i.mach:.3f} <= {lim:g} (navigated speed {i.speed:.1f} m/s, "
                f"a-priori speed of sound {i.speed_of_sound:.1f} m/s at navigated altitude "
                f"{i.altitude:.0f} m)"
            ),
        )

    def _lock(self) -> tuple[bool, Reason]:
        i = self.inp
        return i.radar_accepted, lambda: f"radar altitude {i.radar_altitude:.1f} m accepted"

    def _separation(self) -> tuple[bool, Reason]:
        i, lim = self.inp, self.p["lander_separation"]["altitude"]
        ok = self.fired(Ev.RADAR_LOCK) and i.radar_accepted and i.radar_altitude <= lim
        return ok, lambda: f"valid radar altitude {i.radar_altitude:.2f} m <= {lim:g} m"

    def _separation_backup(self) -> tuple[bool, Reason]:
        i, lim = self.inp, self.p["lander_separation"]["altitude"]
        # only while the radar is not being accepted: a lock on its way (accepted cycles
        # counting toward the lock persistence) is not "never locked"
        ok = (
            not self.fired(Ev.RADAR_LOCK)
            and not i.radar_accepted
            and i.nav_valid
            and i.altitude <= lim
        )
        return (
            ok,
            lambda: f"radar never locked; IMU-navigated altitude {i.altitude:.1f} m <= {lim:g} m",
        )

    def _constant_velocity(self) -> tuple[bool, Reason]:
        i, lim = self.inp, self.p["constant_velocity"]["altitude"]
        return (
            i.nav_valid and i.altitude <= lim,
            lambda: f"navigated altitude {i.altitude:.2f} m <= {lim:g} m",
        )

    def _touchdown(self) -> tuple[bool, Reason]:
        """A leg switch counts once it has been read open below the gate: a switch stuck
        closed since the legs deployed (the Mars Polar Lander failure, without the
        transient) cannot end the descent alone. All switches closed count whatever they
        read before (a navigated height still above the gate when the pads touch would
        otherwise never see them open)."""
        i, td = self.inp, self.p["touchdown"]
        legs = [bool(x) for x in (i.legs or [])]
        gate = i.nav_valid and i.altitude <= td["gate_altitude"]
        if len(self.legs_armed) != len(legs):
            self.legs_armed = [False] * len(legs)
        counted = [c and a for c, a in zip(legs, self.legs_armed, strict=True)]
        if gate:
            self.legs_armed = [a or not c for c, a in zip(legs, self.legs_armed, strict=True)]
        n = sum(counted)
        every = bool(legs) and all(legs)
        return (
            gate and (n >= td["min_legs"] or every),
            lambda: (
                f"{sum(legs)} leg switch(es) closed {[int(x) for x in legs]}"
                f"{'' if every else f', {n} of them seen open below the gate'} at navigated "
                f"altitude {i.altitude:.2f} m <= {td['gate_altitude']:g} m gate"
            ),
        )


class SeparationSequence(Sequencer):
    """The drop case: only lander separation, on a valid radar altitude <= `altitude`."""

    def __init__(self, altitude: float, persistence: int):
        super().__init__([], FswPhase.DESCENT_ON_CHUTE, (Ev.LANDER_SEPARATION,))
        self.altitude = altitude
        self.steps = [
            Step(
                Trigger(Ev.LANDER_SEPARATION, self._separation, persistence),
                FswPhase.SEPARATED,
                Pyro.LANDER_SEPARATION,
            )
        ]

    def _separation(self) -> tuple[bool, Reason]:
        i, lim = self.inp, self.altitude
        ok = i.radar_accepted and i.radar_altitude <= lim
        return ok, lambda: f"radar altitude {i.radar_altitude:.2f} m <= {lim:.1f} m"


class SoundSpeed:
    """The a-priori speed of sound [m/s] at an altitude above the datum [m]: linear in the
    table, held at its ends."""

    def __init__(self, altitude: np.ndarray, sound: np.ndarray):
        self.h, self.a = np.asarray(altitude, float), np.asarray(sound, float)
        self._h, self._a = self.h.tolist(), self.a.tolist()

    def __call__(self, h: float) -> float:
        """np.interp(h, altitude, sound) (edl_core.interp: the same arithmetic on floats)."""
        return interp(float(h), self._h, self._a)
