"""TruthSim: the ROS-free truth simulation core, one lock-step cycle at a time.

Use::

    sim = TruthSim.from_inputs(inputs, seed)       # or TruthSim(env, vehicle, ...)
    while not sim.finished:
        truth, imu = sim.truth(), sim.imu()        # cycle k
        ...                                         # radar, flight software
        sim.apply(command_k)                        # pyros, RCS, engines take effect at t_k
        sim.advance()                               # integrate to cycle k + 1

Plain data in and out (edl_core.contract); the in-process runner and node.py drive
exactly this. The flight train is a typed value (train.Train) that the event functions
(events.py) take and return. Events that happen inside a cycle (line stretch, touchdown)
are located inside the integration step by bisection, and the configuration changes there.
"""

from __future__ import annotations

import copy
import math

import numpy as np

from edl_core.contract import Event, ImuSample, Touchdown
from edl_core.names import Ev, Source
from edl_core.rotation import norm

from . import dynamics as dyn
from . import events as ev
from . import ground
from .aero_tables import ParachuteAero, load_parachute_aero
from .assembly import pack, unpack
from .atmosphere import Atmosphere
from .commands import Commands
from .imu import ImuModel, ImuParams
from .initial import InitialState, initial_train
from .inputs import TruthInputs
from .integrator import (
    STOP_DISTANCE,
    STOP_GROUND,
    STOP_NONE,
    rk4_cycle,
    rk4_steps,
    stop_value,
)
from .sensing import Sensing
from .train import Environment, Train
from .vehicle import Vehicle
from .winds import Winds


class TruthSim(Sensing, Commands):
    """The multi-body truth, advanced one lock-step cycle per call (what it reports: the
    Sensing methods, sensing.py; how it carries out commands: Commands, commands.py)."""

    def __init__(
        self,
        env: Environment,
        vehicle: Vehicle,
        pc_aero: ParachuteAero,
        initial: InitialState,
        *,
        cycle: float,
        max_time: float,
        substeps_parachute: int,
        substeps_free: int,
        locate_taut: bool = True,
        parachute_model: str = "multibody",
        substeps_vacuum: int = 0,
        vacuum_dynamic_pressure: float = 0.0,
        substeps_fine: int = 0,
        fine_windows: tuple[float, float, float] = (0.0, 0.0, 0.0),
        imu: ImuParams | None = None,
        seed: int = 0,
    ):
        self.env = env
        self.vehicle: Vehicle = copy.deepcopy(vehicle)  # propellant burn changes its mass
        self.pc_aero = copy.deepcopy(pc_aero)
        D0 = self.vehicle.parachute["nominal_diameter"]
        self.pc_aero.reference_area = float(np.pi * D0 * D0 / 4.0)
        self.kind = initial.kind
        self.interface_radius = initial.values.get("interface_radius", math.nan)
        self.dt = float(cycle)
        self.n_max_cycles = int(np.ceil(max_time / cycle - 1e-9))
        self.substeps_parachute, self.substeps_free = int(substeps_parachute), int(substeps_free)
        # out of the atmosphere (every body below vacuum_dynamic_pressure at the end of the
        # last cycle, read off the integration itself: the same whoever reads the truth)
        self.substeps_vacuum = int(substeps_vacuum) or self.substeps_free
        self.vacuum_q = float(vacuum_dynamic_pressure)
        self._q_end = 0.0
        # fine windows under the parachute (the snatch at line stretch, a slack-to-taut
        # train, the separation): substeps_fine for so long after each event
        self.substeps_fine = int(substeps_fine) or self.substeps_parachute
        self.fine_windows = tuple(float(x) for x in fine_windows)
        self._t_fine = (-1e9, -1e9, -1e9)  # when each window last opened
        self.rk4_steps: dict[int, int] = {}  # RK4 steps taken, by number of bodies (benchmark)
        self._slack_seen = 0
        # integration calls also probe the carrier's Mach and height for the next cycle
        # (a scripted run reads them every cycle: sensing.probe)
        self.probe_ahead = False
        self._probed: tuple | None = None
        self._cand_key: tuple = ()  # (train, model) of the cached _cand (_candidates)
        self._cand = np.zeros(0, dtype=np.int64)
        self._jn_total = np.zeros(5, dtype=np.int64)  # junction counters of earlier trains
        self.locate_taut = bool(locate_taut)
        self.wrist = parachute_model == "wrist"
        self.seed = seed
        self.cycle, self.t = 0, 0.0
        self.finished, self.finish_reason = False, ""
        self.touchdown: Touchdown | None = None
        self.ground_contacts: list[ground.GroundContact] = []  # jettisoned bodies landed
        self.pending_events: list[Event] = []
        self.fired: set[str] = set()
        self.radar_power = False
        self.legs_deployed = initial.kind == "drop"
        self.t_leg_deploy = -1e9
        self.rcs_frac = np.zeros(self.vehicle.rcs.n)
        self.engine_duty = np.zeros(self.vehicle.engines.n)
        self._cmd_off = False  # rcs_frac and engine_duty known all zero (Commands.apply)
        self.propellant = self.vehicle.propellant
        self.entered = False
        self._last_imu = ImuSample(0, 0.0, 0.0, np.zeros(3), np.zeros(3), True)
        self.imu_model = ImuModel(imu, seed) if imu is not None else None
        train, aux = initial_train(env, self.vehicle, self.pc_aero, initial, self.wrist)
        self._repack(train, aux)

    @classmethod
    def from_inputs(cls, inputs: TruthInputs, seed: int = 0) -> TruthSim:
        """Build from parameter files (with any edits in force, edl_core.params.edited)."""
        from edl_core.frames import Planet, Site

        f = inputs.files
        planet = Planet.from_file(f["mars"])
        env = Environment(
            planet,
            Site.from_file(f["site"]),
            Atmosphere.from_file(f["atmosphere"], planet.gas_constant, planet.gamma),
            Winds.from_file(f["winds"]),
        )
        return cls(
            env,
            Vehicle.from_files(f["vehicle"], f["aero"]),
            load_parachute_aero(f["parachute_aero"]),
            InitialState.from_file(f["initial"]),
            cycle=inputs.cycle,
            max_time=inputs.max_time,
            substeps_parachute=inputs.substeps_parachute,
            substeps_free=inputs.substeps_free,
            locate_taut=inputs.locate_taut,
            parachute_model=inputs.parachute_model,
            substeps_vacuum=inputs.substeps_vacuum,
            vacuum_dynamic_pressure=inputs.vacuum_dynamic_pressure,
            substeps_fine=inputs.substeps_fine,
            fine_windows=inputs.fine_windows,
            imu=ImuParams.from_file(f["imu"]) if "imu" in f else None,
            seed=seed,
        )

    # ------------------------------------------------------------------ packing
    @property
    def configuration(self) -> str:
        return str(self.train.configuration)

    @property
    def junction_stats(self) -> dict[str, int]:
        """The massless junction's solver counters over the run (benchmark, docs/junction.md)."""
        tot = self._jn_total + (self.model.jn_stat if hasattr(self, "model") else 0)
        keys = ("solves", "newton_iterations", "clipped_lines", "unconverged", "slack")
        return {k: int(tot[i]) for i, k in enumerate(keys)}

    def _repack(self, train: Train, aux: np.ndarray) -> None:
        if hasattr(self, "model"):
            self._jn_total += self.model.jn_stat
        self.train = train
        self.y, self.model = pack(train, aux, self.env, self.vehicle, self.pc_aero)
        self._reset_solver()

    def _reset_solver(self) -> None:
        """What a new model starts from: no slack seen, no cached stop mode or wrench, the
        step's scratch and diagnostics zero. Its wrenches are set by the next apply(), or
        at the next advance() if none comes first (`_wrench_key` None): a burning cycle's
        model refresh is followed by the next cycle's command, which sets them anyway."""
        self._slack_seen = 0
        self._stop_cache = None
        self._wrench_key = None
        self.yprev = np.zeros_like(self.y)
        self.diag_b = np.zeros((len(self.train.bodies), dyn.N_DIAG_BODY))
        self.diag_l = np.zeros((len(self.train.lines), 3))

    def _unpacked(self) -> tuple[Train, np.ndarray]:
        """The train at the current state, and the IMU accumulators."""
        return unpack(self.y, self.model, self.train)

    # ------------------------------------------------------------------ commands
    def _event(self, name: str, reason: str, t: float | None = None) -> Event:
        e = Event(name, Source.SIM, self.cycle, self.t if t is None else t, reason)
        self.pending_events.append(e)
        return e

    # ------------------------------------------------------------------ stepping
    def _stop_mode(self) -> tuple[int, int, int, np.ndarray, float]:
        if self._stop_cache is None:
            self._stop_cache = self._stop_mode_now()
        return self._stop_cache

    def _stop_mode_now(self) -> tuple[int, int, int, np.ndarray, float]:
        train = self.train
        if train.has("parachute_bag"):
            ic, p_rel = ev.plate_point(train, self.vehicle)
            return (
                STOP_DISTANCE,
                ic,
                train.index("parachute_bag"),
                np.ascontiguousarray(p_rel[None, :]),
                ev.stow_length(self.vehicle),
            )
        i = train.carrier_of("lander")
        if i >= 0 and self.touchdown is None:
            return STOP_GROUND, i, -1, self._footpads(i), 0.0
        return STOP_NONE, -1, -1, np.zeros((1, 3)), 0.0

    def _fine(self, t: float) -> bool:
        return any(t - t0 < w for t0, w in zip(self._t_fine, self.fine_windows, strict=True))

    def _open_fine(self, which: int, t: float) -> None:
        tf = list(self._t_fine)
        tf[which] = t
        self._t_fine = tuple(tf)

    def _anchored(self) -> bool:
        """A line joins a body resting on the ground to one still in the air: the
        parachute on its lines with the backshell landed. With its anchor held by the
        ground, the light end of the train has modes that the 25 ms step does not resolve
        (without fine steps the parachute's state diverged in 21 of 2000 Monte Carlo cases
        of seed 1, all with a light parachute: docs/mc/README.md)."""
        g = self.train.grounded
        return bool(g) and any((ln.body_a in g) != (ln.body_b in g) for ln in self.train.lines)

    def _substeps(self, t: float | None = None) -> int:
        if self.train.lines:
            if self._fine(self.t if t is None else t) or self._anchored():
                return self.substeps_fine
            return self.substeps_parachute
        return self.substeps_vacuum if self._q_end < self.vacuum_q else self.substeps_free

    def advance(self) -> list[Event]:
        """Integrate from cycle k to k + 1; returns the truth events of the cycle."""
        if self.finished:
            raise RuntimeError("TruthSim.advance() after the run finished")
        n0 = len(self.pending_events)
        t, t_end = self.cycle * self.dt, (self.cycle + 1) * self.dt
        t_start, model_start = t, self.model
        cand = self._candidates()
        y_start = self.y.copy() if cand.shape[0] else None
        n = self._substeps()
        h = self.dt / n
        start = True  # rk4_cycle zeroes the IMU accumulators and the peak tensions first
        fresh = False  # the figures the last rk4_cycle returned are those of the end state
        nb = len(self.train.bodies)
        while n > 0:
            if self._wrench_key is None:  # a new model (a repack, a burn, a stop's repack)
                self._set_wrenches()  # that no command has set the wrenches of yet
            mode, sb, sb2, pts, dist = self._stop_mode()
            pb = self._carrier_index() if self.probe_ahead else -1
            t, done, stopped, q_end, slack, r0, below, mach, agl = rk4_cycle(
                t,
                self.y,
                h,
                n,
                self.model,
                self.diag_b,
                self.diag_l,
                mode,
                sb,
                sb2,
                pts,
                dist,
                self.locate_taut,
                self.yprev,
                start,
                cand,
                self.env.ground_radius,
                pb,
            )
            start, fresh = False, True
            n -= done
            self.rk4_steps[nb] = self.rk4_steps.get(nb, 0) + done
            if not stopped:
                break
            fresh = False
            t = self._locate(t - h, h, mode, sb, sb2, pts, dist)
            self._on_stop(mode, t)
            rem = t_end - t
            if rem <= 1e-12:
                break
            n = max(1, math.ceil(rem / (self.dt / self._substeps(t)) - 1e-9))
            h = rem / n
            cand = self._candidates()
            nb = len(self.train.bodies)
        if not fresh:  # the loop ended on a located stop: read them from the state
            q_end = _max_nan(self.diag_b[:, dyn.DB_QBAR].tolist())
            slack = int(self.model.jn_stat[dyn.JS_SLACK])
            r0, below = norm(self.y[0:3]), True
        self._q_end = q_end
        if y_start is not None and self.model is model_start and below:
            fresh = fresh and not self._settle(y_start, t_start, t_end)
        if slack > self._slack_seen and not self.train.grounded:
            self._open_fine(1, t_end)  # the train went slack in this cycle (in flight)
        self._slack_seen = slack
        self.cycle += 1
        self.t = self.cycle * self.dt
        burned = self._burn()
        # the next cycle's probe, if the state it reads is the one the last call ended on
        # (no located stop, no body settled, no burn refreshing the lander's model rows)
        ok = fresh and pb >= 0 and not burned
        self._probed = (self.cycle, self.train, mach, agl) if ok else None
        # ImuSample(cycle, t, dt, dv, dth, True) without the constructor's call
        ideal = object.__new__(ImuSample)
        ideal.__dict__.update(
            cycle=self.cycle,
            t=self.t,
            dt=self.dt,
            delta_v=self.y[-6:-3].copy(),
            delta_angle=self.y[-3:].copy(),
            valid=True,
        )
        self.ideal_imu = ideal
        self._last_imu = self.imu_model.measure(ideal) if self.imu_model else ideal
        self._check_entry(r0 if fresh else None)
        if self.touchdown is not None:
            self.finished, self.finish_reason = True, str(Ev.TOUCHDOWN)
        elif self.cycle >= self.n_max_cycles:
            self.finished, self.finish_reason = True, "max_time"
        return self.pending_events[n0:]

    def _candidates(self) -> np.ndarray:
        """The state offsets of the bodies that can land on their own (ground.candidates),
        kept while the train and the model are the same objects (trains are replaced,
        never edited)."""
        train, model = self.train, self.model
        key = self._cand_key
        if not key or key[0] is not train or key[1] is not model:
            idx = ground.candidates(train)
            self._cand = np.array([int(model.b_off[i]) for i in idx], dtype=np.int64)
            self._cand_key = (train, model)
        return self._cand

    def _locate(
        self, t0: float, h: float, mode: int, sb: int, sb2: int, pts: np.ndarray, dist: float
    ) -> float:
        """Bisect the stop event inside the step [t0, t0 + h]; leaves y at the event."""
        lo, hi = 0.0, h
        y_hi = self.y.copy()
        scratch = np.zeros_like(self.y)
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            yt = self.yprev.copy()
            rk4_steps(
                t0,
                yt,
                mid,
                1,
                self.model,
                self.diag_b,
                self.diag_l,
                STOP_NONE,
                -1,
                -1,
                pts,
                0.0,
                False,
                scratch,
            )
            if stop_value(self.model, yt, mode, sb, sb2, pts, dist) > 0.0:
                lo = mid
            else:
                hi, y_hi = mid, yt
        self.y[:] = y_hi
        return t0 + hi

    def _on_stop(self, mode: int, t: float) -> None:
        if mode == STOP_DISTANCE:
            tr, aux = self._unpacked()
            self._repack(ev.line_stretch(tr, self.vehicle, wrist=self.wrist), aux)
            self._open_fine(0, t)
            self._event(
                Ev.LINE_STRETCH,
                f"lines taut {t - self.train.t_mortar:.3f} s after mortar fire",
                t=t,
            )
        elif mode == STOP_GROUND:
            self.touchdown = td = self._touchdown_record(t)
            self._stop_cache = None
            self._event(
                Ev.TOUCHDOWN,
                f"footpad on the ground at {td.vertical_speed:.3f} m/s vertical, "
                f"{td.horizontal_speed:.3f} m/s horizontal",
                t=t,
            )

    def _settle(self, y_start: np.ndarray, t0: float, t1: float) -> bool:
        """Jettisoned bodies whose CG went below the ground come to rest on it (ground.py);
        True if any did."""
        self.train, contacts = ground.settle(
            self.train, self.y, y_start, self.model, self.env, t0, t1
        )
        for c in contacts:
            self.ground_contacts.append(c)
            e, n = float(c.position_enu[0]), float(c.position_enu[1])
            self._event(
                Ev.GROUND_CONTACT,
                f"{c.body}: on the ground at {c.speed:.2f} m/s, {e:.1f} m east and "
                f"{n:.1f} m north of the site origin",
                t=c.t,
            )
        return bool(contacts)

    def _check_entry(self, r: float | None = None) -> None:
        """The entry interface; `r`: |position of body 0| if the caller has it."""
        if self.entered or self.kind != "entry":
            return
        if r is None:
            r = norm(self.y[0:3])
        if r <= self.interface_radius:
            self.entered = True
            self._event(Ev.ENTRY, f"entry interface crossed (radius {r:.0f} m)")


def _max_nan(vals: list[float]) -> float:
    """max of a short list as np.maximum.reduce gives it: a NaN anywhere wins; 0 if empty."""
    if not vals:
        return 0.0
    m = vals[0]
    for v in vals[1:]:
        if v > m or v != v:
            m = v
    return m
