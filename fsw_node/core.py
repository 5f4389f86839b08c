"""FlightSoftware: the ROS-free flight-software core, one cycle per call.

Inputs per cycle k: the IMU increments ending at k, the radar measurement of k and the
discrete switches of k (any may be missing). Output: the command stamped k (pyros, radar
power, RCS on-times, engine duties), the events that fired (triggers and faults), the
phase when it changed and the navigation solution of the cycle (nav_solution.py).
Everything it knows comes from those inputs and its own parameter files; it never reads
truth.

Modes (chosen by the parameter file):
- "edl" (config/fsw/phoenix_fsw.yaml): navigation (navigation.py) from the uplinked E-10
  min state, the full EDL sequencer (sequencer.py), entry RCS and descent-engine control
  (fsw_node.control, through its agreed API);
- "separation_only" (config/fsw/drop.yaml): the drop case; no navigation; one trigger,
  lander separation at a valid radar altitude at or below the threshold.

Per cycle (edl): check the inputs (faults.py) -> propagate navigation with the IMU (or
dead-reckon) -> radar update -> sequencer -> control -> command. A command of cycle k
acts from t_k to t_k+1; the onboard mass estimate burns the propellant of the duties it
commanded.

Two ways to drive it:
- `step(imu, radar, discrete)`: one complete input set, the cycle taken from the inputs
  (the lock-step bench, the in-process runner, replays);
- `receive(kind, msg, frame_id)` as messages come off the bus, then `frame(k, t)` on the
  flight computer's own cycle (behind a fault injector, the injector's frame tick; a
  timer on a flight computer of its own): the cycle is the frame's, and the inputs are
  what the input buffers hold. An input in the wrong frame is rejected
  (fault_<kind>_frame); IMU increments are summed over the new samples since the last
  frame (a late sample is not lost, a duplicate is not counted twice); the radar and the
  discretes are the newest by their cycle stamp; a sample older than the frame is
  rejected by the checks (stale).
"""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from edl_core.contract import (
    Command,
    DiscreteSample,
    Event,
    ImuSample,
    NavSolution,
    Phase,
    RadarOut,
)
from edl_core.names import Ev
from edl_core.names import FswPhase as FP  # the sequencer's phases
from edl_core.params import Opt, Qty, load, read_yaml

from .config import EdlConfig, load_edl_config
from .faults import (
    FaultReporter,
    check_discrete,
    check_imu_force,
    check_radar,
)
from .inputs import FswInputs
from .mass import MassEstimate
from .nav_solution import no_solution, solution
from .navigation import Navigator, RadarUpdate, no_update
from .quiet import ENTRY_PHASES, quiet_step
from .sequencer import (
    EdlSequence,
    SeparationSequence,
    SeqInputs,
    Sequencer,
    SoundSpeed,
    seq_inputs,
)

SCHEMA = {
    "mode": Opt(str, choices=("separation_only",), optional=True, default="separation_only"),
    "separation_altitude": Qty("m", min=0, min_exclusive=True),
    "separation_persistence": Opt(int, min=1),
    "radar_power_on_at_start": Opt(bool),
}
DESCENT_PHASES = (FP.SEPARATED, FP.POWERED_DESCENT, FP.CONSTANT_VELOCITY, FP.LANDED)
# The separation-only mode has no fault section: a persisting fault is repeated every
# 20 cycles (1 s at 20 Hz), as in the EDL file.
DROP_FAULT_REPEAT_CYCLES = 20
# Plausibility limits of the separation-only mode (it has no navigation parameters).
_DROP_MAX_ALTITUDE = math.inf
# Frames the inputs must be expressed in (the interface: header.frame_id of each message;
# the bench's topic table stamps the same, a test holds them equal).
INPUT_FRAMES = {"imu": "imu", "radar": "radar_antenna", "discrete": ""}
INPUT_KINDS = tuple(INPUT_FRAMES)


class ControlMissingError(RuntimeError):
    """fsw_node/control.py (the control laws) is not there."""


@dataclass
class FswParams:
    """Parameters of the separation-only mode (the drop case)."""

    separation_altitude: float
    separation_persistence: int
    radar_power_on_at_start: bool

    @classmethod
    def from_file(cls, path: str | Path) -> FswParams:
        d = load(path, SCHEMA)
        d.pop("mode")
        return cls(**d)


@dataclass
class FswOutput:
    command: Command
    events: list[Event]
    phase: Phase | None  # set when the phase changed this cycle
    nav: NavSolution | None = None  # the cycle's navigation solution (fsw/nav)


def load_control(path: Path):
    """(EntryAttitudeControl, DescentControl) built from the control parameter file."""
    try:
        control = importlib.import_module(f"{__package__}.control")
    except ModuleNotFoundError as exc:
        if exc.name in ("fsw_node.control", "control"):
            raise ControlMissingError(
                "fsw_node/control.py is missing: the EDL flight software needs the control "
                "laws (EntryAttitudeControl, DescentControl, load_control) of the control "
                "developer; the separation-only mode (config/fsw/drop.yaml) runs without them"
            ) from exc
        raise
    p = control.load_control(path)
    return control.EntryAttitudeControl(p), control.DescentControl(p)


class FlightSoftware:
    def __init__(self, params: FswParams | EdlConfig, control=None):
        """`control`: (entry, descent) controllers; loaded from the parameter file's
        control_file when None (edl mode only)."""
        self.p = params
        self.edl = isinstance(params, EdlConfig)
        self.cycle, self.t = 0, 0.0
        self.last_phase = ""
        self.last_imu_cycle: int | None = None
        self.last_step: int | None = None  # the last cycle run
        self.last_duty: list[float] = []
        self.last_t: float | None = None
        self.last_good_radar: RadarOut | None = None
        self.radar_update = RadarUpdate()
        if self.edl:
            self.nav = Navigator(params.nav, params.uplink)
            self.seq: Sequencer = EdlSequence(params.seq)
            tab = params.seq["mortar_fire"]["speed_of_sound"]
            self.sound = SoundSpeed(tab.col("altitude"), tab.col("speed_of_sound"))
            self.mass = MassEstimate(params.mass)
            self.nav.mass = self.mass.mass
            self.entry_ctl, self.descent_ctl = control or load_control(params.control_file)
            self.faults = FaultReporter(params.fault_repeat_cycles)
            self.radar_power = False
            self.dt = params.nav.cycle
        else:
            self.nav = None
            self.seq = SeparationSequence(params.separation_altitude, params.separation_persistence)
            self.faults = FaultReporter(DROP_FAULT_REPEAT_CYCLES)
            self.radar_power = params.radar_power_on_at_start
            self.dt = math.nan
        self._inbox: dict[str, list] = {k: [] for k in INPUT_KINDS}
        self._bus_faults: list = []
        self._warm_from: tuple[int, float] | None = None  # warm_restarted: the record's (k, t)

    @classmethod
    def from_inputs(cls, inputs: FswInputs) -> FlightSoftware:
        return cls.from_file(inputs.files["fsw"])

    @classmethod
    def from_file(cls, path: str | Path, control=None) -> FlightSoftware:
        raw = read_yaml(path)
        if isinstance(raw, dict) and raw.get("mode") == "edl":
            return cls(load_edl_config(path), control)
        return cls(FswParams.from_file(path))

    @property
    def phase(self) -> str:
        return self.seq.phase

    def warm_restarted(self) -> None:
        """This core was restored from its warm-restart record after a restart of its
        computer (fsw_node): the next frame reports fault_warm_restart with the gap since
        the record, the navigation dead-reckons over the inputs it never received, and the
        radar must qualify again before it is used (Navigator.requalify)."""
        self._warm_from = (self.cycle, self.t)
        if self.edl:
            self.nav.requalify()

    # ------------------------------------------------------------------ the bus
    def receive(self, kind: str, msg, frame_id: str | None = None) -> None:
        """One input message off the bus (kind: imu, radar or discrete)."""
        want = INPUT_FRAMES[kind]
        if frame_id is not None and frame_id != want:
            self._bus_faults.append(
                (
                    f"{kind}_frame",
                    f"{kind} message of cycle {msg.cycle} in frame '{frame_id}', "
                    f"expected '{want}'; rejected",
                )
            )
            return
        self._inbox[kind].append(msg)

    def frame(self, k: int, t: float) -> FswOutput:
        """One cycle on the flight computer's own frame (k, t) from what the buffers hold."""
        box = self._inbox
        warm = self._warm_from
        if warm is not None:
            self._warm_from = None
            self._bus_faults.append(
                (
                    "warm_restart",
                    f"flight computer restarted warm from its record of cycle {warm[0]} (t "
                    f"{warm[1]:.3f} s): cycles {warm[0] + 1}-{k - 1} not flown, their inputs "
                    "never received (dead-reckoned)",
                )
            )
        imu = self._imu_since_last(box["imu"])
        radar = max(box["radar"], key=lambda m: m.cycle) if box["radar"] else None
        disc = max(box["discrete"], key=lambda m: m.cycle) if box["discrete"] else None
        bus, self._bus_faults = self._bus_faults, []
        self._inbox = {kk: [] for kk in INPUT_KINDS}
        return self.step(imu, radar, disc, frame=(k, t), bus_faults=bus)

    def _imu_since_last(self, samples: list) -> ImuSample | None:
        """The IMU increments of the new samples (after the last one used), summed over the
        consecutive cycles that end at the newest; with no new sample, the newest received
        (the checks then reject it as stale), or None."""
        last = self.last_imu_cycle
        # the navigation's time: a sample whose interval starts before it was dead-reckoned
        # over already (it came late); using it would count that motion twice
        t_nav = self.nav.t - self.p.nav.cycle_tolerance if self.edl else -math.inf
        new: dict[int, ImuSample] = {}
        late = []
        for m in samples:
            if (last is None or m.cycle > last) and int(m.cycle) not in new:
                if math.isfinite(m.t - m.dt) and m.t - m.dt < t_nav:
                    late.append(int(m.cycle))
                    continue
                new[int(m.cycle)] = m
        if late:
            self._bus_faults.append(
                (
                    "imu_late",
                    f"IMU sample(s) of cycle(s) {late} start before the navigation time "
                    f"{self.nav.t:.3f} s (dead-reckoned over already); rejected",
                )
            )
        if not new:
            stale = [m for m in samples if last is not None and m.cycle <= last]
            return stale[-1] if stale else None
        cycles = sorted(new)
        run = [cycles[-1]]
        for c in reversed(cycles[:-1]):
            if c != run[-1] - 1:
                break
            run.append(c)
        if len(run) == 1:
            return new[run[0]]
        ms = [new[c] for c in reversed(run)]
        return ImuSample(
            ms[-1].cycle,
            ms[-1].t,
            float(sum(m.dt for m in ms)),
            np.sum([np.asarray(m.delta_v, float) for m in ms], axis=0),
            np.sum([np.asarray(m.delta_angle, float) for m in ms], axis=0),
            all(bool(m.valid) for m in ms),
        )

    # ------------------------------------------------------------------ cycle
    def step(
        self,
        imu: ImuSample | None,
        radar: RadarOut | None,
        discrete: DiscreteSample | None = None,
        frame: tuple[int, float] | None = None,
        bus_faults: list | tuple = (),
    ) -> FswOutput:
        """One flight-software cycle: of the inputs' cycle, or of `frame` (k, t)."""
        if frame is None and not bus_faults and self.quiet_path:
            out = self._quiet_step(imu, radar, discrete)
            if out is not None:
                return out
        if frame is not None:
            self.cycle, self.t = int(frame[0]), float(frame[1])
        else:
            # the cycle's time from the first input with a finite one (a corrupt IMU
            # sample must not corrupt the timers), else from the first input
            src = None
            for x in (imu, radar, discrete):
                if x is not None:
                    if math.isfinite(x.t):
                        src = x
                        break
                    if src is None:
                        src = x
            if src is None:
                raise ValueError("FlightSoftware.step needs at least one input of the cycle")
            self.cycle, self.t = int(src.cycle), float(src.t)
        k, t = self.cycle, self.t
        faults, radar_ok, inp = self._inputs(imu, radar, discrete)
        faults = list(bus_faults) + faults
        events = self.faults.cycle(faults, k, t)
        cmd = self._sequence(inp, k, t, events)
        if self.edl:
            state = self.nav.state(k, outputs_current=True)  # as _inputs left it
            self._control(cmd, state)
            nav = solution(self.nav, state, self.radar_update)
        else:
            nav = no_solution(k, t, inp.radar_accepted)
        return self._finish(cmd, events, nav)

    def _sequence(self, inp: SeqInputs, k: int, t: float, events: list) -> Command:
        """The cycle's command with what the sequencer fired (its events into `events`)."""
        cmd = Command(k, t)
        for f in self.seq.evaluate(inp):
            events.append(Event(f.name, "fsw", k, t, f.reason))
            if f.pyro:
                cmd.pyro.append(f.pyro)
            if f.name == Ev.RADAR_ON:
                self.radar_power = True
            if self.edl:
                self.mass.event(f.name)
        cmd.radar_power = self.radar_power
        return cmd

    def _finish(self, cmd: Command, events: list, nav: NavSolution) -> FswOutput:
        k, t = self.cycle, self.t
        self.last_t, self.last_step = t, k
        phase = None
        if self.seq.phase != self.last_phase:
            self.last_phase = self.seq.phase
            phase = Phase(self.seq.phase, k, t)
        return FswOutput(cmd, events, phase, nav)

    # ------------------------------------------------------------------ quiet cycles
    # A quiet cycle (a good IMU sample right after the last, the radar off, nothing out of
    # order, before the radar is powered) takes a shorter path: fsw_node/quiet.py.
    quiet_path = True  # False: every cycle through the general path (the tests' reference)

    def _quiet_step(self, imu, radar, disc) -> FswOutput | None:
        """step(imu, radar, disc) of a quiet cycle, or None, having changed nothing, for
        any other (the general path then runs it): quiet.quiet_step."""
        return quiet_step(self, imu, radar, disc)

    def _inputs(self, imu, radar, disc) -> tuple[list, RadarOut | None, SeqInputs]:
        """Check the inputs, run navigation; returns faults, checked radar, sequencer view."""
        k, t = self.cycle, self.t
        if not self.edl:
            radar_ok, faults = check_radar(radar, k, self.radar_power, _DROP_MAX_ALTITUDE, math.inf)
            ok = radar_ok is not None and radar_ok.altitude_valid
            return (
                faults,
                radar_ok,
                SeqInputs(
                    t=t, radar_altitude=radar_ok.altitude if ok else math.nan, radar_accepted=ok
                ),
            )
        p = self.p.nav
        # `sensed`: |dv| / dt of an accepted sample (NaN otherwise), as the check formed it
        imu_ok, faults, sensed = check_imu_force(
            imu,
            k,
            self.last_imu_cycle,
            p.cycle,
            p.max_specific_force,
            p.max_rate,
            self.last_step,
        )
        radar_ok, f = check_radar(
            radar, k, self.radar_power, p.max_radar_altitude, p.max_radar_speed
        )
        faults += f
        disc_ok, f = check_discrete(disc, k)
        faults += f
        if self.last_t is not None:
            self.mass.burn(self.last_duty, t - self.last_t)
        nav = self.nav
        nav.mass = self.mass.mass
        if imu_ok is not None:
            self.last_imu_cycle = imu_ok.cycle
            dv = np.asarray(imu_ok.delta_v, float)
            nav.propagate(np.asarray(imu_ok.delta_angle, float), dv, imu_ok.t, imu_ok.dt)
        if t - nav.t > nav.p.cycle_tolerance:  # as nav.propagate(None, None, t, 0.0)
            nav.propagate(None, None, t, 0.0)  # dead-reckons the rest of the span
        self.radar_update = no_update()
        if radar_ok is not None and radar_ok.powered and self.radar_power:
            self.radar_update = self.nav.update_radar(radar_ok)
        faults += self._radar_faults(radar_ok)
        # as nav.altitude(), norm(nav.v_rel()), nav.altitude_above_datum(): one call
        h, h_datum, speed = nav.cycle_outputs()
        a = self.sound(h_datum)
        upd = self.radar_update
        legs = list(disc_ok.leg_contact) if disc_ok is not None else None
        faults += self._leg_faults(legs, h)
        radar_altitude = radar_ok.altitude if upd.altitude_accepted else math.nan
        seq_in = seq_inputs(t, sensed, h, speed, a, radar_altitude, upd.altitude_accepted, legs)
        return faults, radar_ok, seq_in

    def _leg_faults(self, legs: list | None, h: float) -> list:
        """A closed leg switch above the touchdown gate after leg deploy (ignored)."""
        td = self.p.seq["touchdown"]
        if legs and any(legs) and self.seq.fired(Ev.LEG_DEPLOY) and h > td["gate_altitude"]:
            return [
                (
                    "leg_switch",
                    f"leg switch(es) {[int(x) for x in legs]} closed at "
                    f"navigated altitude {h:.1f} m, above the {td['gate_altitude']:g} m "
                    "touchdown gate: ignored",
                )
            ]
        return []

    def _radar_faults(self, r: RadarOut | None) -> list:
        upd = self.radar_update
        if upd.altitude_accepted:
            self.last_good_radar = r
        faults = []
        rejected = upd.altitude_rejected or upd.velocity_rejected or upd.reopened
        lost = (r is None or not r.altitude_valid) and self.seq.fired(Ev.RADAR_LOCK)
        if not (rejected or lost):
            return faults  # the common cycle: nothing to say
        held = self.last_good_radar
        held_txt = (
            ""
            if held is None
            else (f"; holding last good altitude {held.altitude:.1f} m of cycle {held.cycle}")
        )
        if rejected:
            faults.append(
                (
                    "radar_rejected",
                    f"radar measurement not used: {upd.detail.strip().rstrip(';')}"
                    f"{held_txt if upd.altitude_rejected else ''}",
                )
            )
        if lost:
            why = "no output" if r is None else f"mode {r.mode}: {r.detail or 'invalid'}"
            faults.append(
                (
                    "radar_lost",
                    f"radar altitude not available ({why}){held_txt}; "
                    "navigation propagates on the IMU",
                )
            )
        return faults

    def _control(self, cmd: Command, nav) -> None:
        phase = self.seq.phase
        if phase in ENTRY_PHASES:
            cmd.rcs_on_time = [float(x) for x in self.entry_ctl.update(nav, self.dt)]
        elif phase in DESCENT_PHASES:
            duty, diag = self.descent_ctl.update(nav, phase, self.dt)
            cmd.rcs_on_time = [float(x) for x in diag.get("rcs_on_time", [])]
            engines_on = self.seq.fired(Ev.ENGINE_START) and not self.seq.fired(Ev.ENGINE_OFF)
            if engines_on:
                cmd.engine_duty = [float(x) for x in duty]
        self.last_duty = cmd.engine_duty
