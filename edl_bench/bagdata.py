"""One decoding pass over a run's bag: the series and records that the summary, the report
and the navigation-error record all read (so a bag is decoded once, by one decoder): the
truth, the radar, the events and phases, the flight software's navigation (fsw/nav) and
the fixed frames (/tf_static).

Decoding is the bench's own codec (edl_ros.convert) into the contract dataclasses; the
independent readers (rosbags, mcap-ros2-support) check the same files in the tests.
Series are numpy arrays, one row per truth/state message (cycle order). The "carrier" is
the body that carries the lander (the capsule, then the backshell+lander, then the lander).

`TraceSink` builds the same RunData during an in-process run, from the contract objects the
cores hand over (no bag, no codec): the Monte Carlo computes its figures from it, and a
case re-run with its bag computes them from `read_run`, through the same rows.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from edl_core.contract import Event, NavSolution, Phase, RadarOut, Status, Touchdown, Truth
from edl_core.names import Ev
from edl_core.views import TransformStamped
from edl_ros import convert
from edl_ros.bag import read_messages
from edl_ros.cycles import SENSORS, CycleInputs
from edl_ros.topics import NAMESPACE, TOPICS


def _topic(name: str) -> str:
    return f"{NAMESPACE}/{name}"


@dataclass
class TruthSeries:
    cycle: np.ndarray
    t: np.ndarray
    configuration: list[str]
    carrier: list[str]
    agl: np.ndarray  # [m] carrier CG above ground
    r_mci: np.ndarray  # [n, 3] carrier CG, MCI
    v_mci: np.ndarray  # [n, 3]
    q_mci: np.ndarray  # [n, 4] carrier body -> MCI
    w: np.ndarray  # [n, 3] rad/s carrier body rates
    cg_station: np.ndarray  # [n, 3] carrier CG, structural frame
    r_enu: np.ndarray  # [n, 3]
    v_enu: np.ndarray  # [n, 3] ground-relative
    q_enu: np.ndarray  # [n, 4] carrier body -> ENU
    aoa: np.ndarray  # [rad] carrier total angle of attack
    mach: np.ndarray
    qbar: np.ndarray  # [Pa]
    chute_aoa: np.ndarray  # [rad] (nan without a parachute body)
    chute_q_enu: np.ndarray  # [n, 4]
    chute_drag: np.ndarray  # [N] |aero force| of the parachute body
    line_peak: dict[str, np.ndarray]  # line name -> [N] peak tension over each cycle
    wind_enu: np.ndarray  # [n, 3]
    radar_power: np.ndarray  # [n] bool, the radar power relay as last commanded

    def __len__(self) -> int:
        return len(self.t)

    def index_of_cycle(self, cycle: int) -> int:
        return int(np.searchsorted(self.cycle, cycle))


@dataclass
class RunData:
    bag: Path
    events: list[Event] = field(default_factory=list)  # fsw and sim, by time
    phases: list[Phase] = field(default_factory=list)
    touchdown: Touchdown | None = None
    status: list[Status] = field(default_factory=list)
    truth: TruthSeries | None = None
    radar: list[RadarOut] = field(default_factory=list)
    inputs: list[CycleInputs] = field(default_factory=list)  # the FSW's inputs, raw
    nav: list[NavSolution] = field(default_factory=list)  # fsw/nav, by cycle
    static_frames: dict[str, TransformStamped] = field(default_factory=dict)  # by child frame
    last_truth: Truth | None = None
    bodies_last: dict[str, tuple[float, float, np.ndarray]] = field(default_factory=dict)
    counts: dict[str, int] = field(default_factory=dict)

    def event(self, name: str, source: str | None = None) -> Event | None:
        """The first event of that name (and source)."""
        return next(
            (e for e in self.events if e.name == name and (source is None or e.source == source)),
            None,
        )


_NAN3 = np.full(3, np.nan)
# views for other tools, not needed here (their content is in truth/state and fsw/nav)
_NOT_READ = frozenset({"/tf", _topic("viz/markers"), _topic("fsw/odom")})
_NAN4 = np.full(4, np.nan)


class _Rows:
    """Accumulates the per-cycle truth rows and the records of one run (read_run and
    TraceSink share it, so a bag and a trace give the same RunData)."""

    def __init__(self, data: RunData):
        self.data = data
        self.rows: dict[str, list] = {
            k: [] for k in TruthSeries.__dataclass_fields__ if k != "line_peak"
        }
        self.peaks: dict[str, dict[int, float]] = {}

    def truth(self, obj: Truth) -> None:
        self.data.last_truth = obj
        _truth_row(obj, self.rows, self.peaks, len(self.rows["t"]), self.data.bodies_last)

    def arrays(self) -> dict | None:
        """The truth rows as TruthSeries' fields (None without a row)."""
        rows = self.rows
        n = len(rows["t"])
        if not n:
            return None
        arr = {
            k: (v if k in ("configuration", "carrier") else np.array(v)) for k, v in rows.items()
        }
        arr["line_peak"] = {
            k: np.array([d.get(i, np.nan) for i in range(n)]) for k, d in self.peaks.items()
        }
        return arr

    def finish(self, arrays: dict | None = None) -> RunData:
        """The RunData: its truth from the rows (or from `arrays`, rows made elsewhere)."""
        data = self.data
        data.events.sort(key=lambda e: (e.t, e.cycle))
        arr = self.arrays() if arrays is None else arrays
        if arr is not None:
            data.truth = TruthSeries(**arr)
        return data


def read_run(bag: str | Path) -> RunData:
    """Decode the bag once (see the module doc)."""
    bag = Path(bag)
    data = RunData(bag)
    acc = _Rows(data)
    types = {t.full: t.type for t in TOPICS}
    sensors = {_topic(t): (k, typ) for k, (t, typ) in SENSORS.items()}
    cycles: dict[int, CycleInputs] = {}
    clocks: dict[int, bytes] = {}
    for m in read_messages(bag, decode=False):
        data.counts[m.topic] = data.counts.get(m.topic, 0) + 1
        typ = types.get(m.topic)
        if typ is None or m.topic in _NOT_READ:
            continue
        if m.topic == "/clock":
            clocks[convert.clock_ns(m.data)] = m.data
            continue
        if m.topic in sensors:
            kind, _ = sensors[m.topic]
            obj, stamp = convert.decode_stamped(typ, m.data)
            ci = cycles.setdefault(int(obj.cycle), CycleInputs(int(obj.cycle), stamp))
            ci.data[kind] = m.data
            if kind == "radar":
                data.radar.append(obj)
            continue
        obj = convert.decode(typ, m.data)
        if m.topic == _topic("truth/state"):
            acc.truth(obj)
        elif m.topic in (_topic("fsw/events"), _topic("sim/events")):
            data.events.append(obj)
        elif m.topic == _topic("fsw/phase"):
            data.phases.append(obj)
        elif m.topic == _topic("sim/touchdown"):
            data.touchdown = obj
        elif m.topic == _topic("sim/status"):
            data.status.append(obj)
        elif m.topic == _topic("fsw/nav"):
            data.nav.append(obj)
        elif m.topic == "/tf_static":
            data.static_frames.update({x.child_frame_id: x for x in obj.transforms})
    data.events.sort(key=lambda e: (e.t, e.cycle))
    data.inputs = [cycles[k] for k in sorted(cycles)]
    for ci in data.inputs:
        ci.clock = clocks.get(ci.stamp_ns)
        for kind in SENSORS:
            ci.data.setdefault(kind, None)
    return acc.finish()


class TraceSink:
    """A sink for edl_bench.inprocess.run_inprocess that keeps, instead of a bag, what
    read_run would decode from one: the truth rows (from the cycle `start` names on; the
    truth snapshot is built only for the cycles it wants), the events, phases, touchdown,
    status and radar outputs. `data()` is the RunData (bag None).

    `start`: "run" (every cycle), "entry" (from the entry interface on), or "mortar_fire"
    (from the cycle in which the flight software fires the mortar: every figure of a Monte
    Carlo case is of the flight from there on, edl_bench.mc_case.case_figures). The fire
    cycle's snapshot is built when the flight software's event arrives, before the sim
    carries out the command, so it is the cycle's truth as a bag holds it. A run whose
    sim fires the mortar with no flight-software event of that cycle before it (a command
    a fault plan delayed) cannot be traced from there: that is an error naming the cycle.
    A run that starts inside the atmosphere (the drop) is traced whole from any start."""

    STARTS = ("run", "entry", "mortar_fire")

    def __init__(self, start: str = "entry"):
        self._data = RunData(Path())
        self._rows = _Rows(self._data)
        self.start = start
        if self.start not in self.STARTS:
            raise ValueError(f"TraceSink start {self.start!r}: one of {self.STARTS}")
        self._on = self.start == "run"
        self._sim = None
        self._arrays = None  # truth rows made by a second process (adopt_rows), if any

    def wants_truth(self, sim) -> bool:
        if not self._on:
            if sim.kind != "entry":  # a run that starts inside the atmosphere: all of it
                self._on = True
            elif self.start == "entry":
                self._on = sim.entered
            else:
                self._sim = sim  # the truth of the cycle the mortar fires in, from it
        return self._on

    def put(self, name: str, obj) -> None:
        d = self._data
        if name == "truth/state":
            self._rows.truth(obj)
        elif name in ("fsw/events", "sim/events"):
            if not self._on and obj.name == Ev.MORTAR_FIRE:
                self._start_at_mortar(name, obj)
            d.events.append(obj)
        elif name == "fsw/phase":
            d.phases.append(obj)
        elif name == "sim/touchdown":
            d.touchdown = obj
        elif name == "sim/status":
            d.status.append(obj)
        elif name == "radar/measurement":
            d.radar.append(obj)

    def _start_at_mortar(self, name: str, ev) -> None:
        sim = self._sim
        if name == "sim/events" or sim is None or sim.cycle != ev.cycle:
            raise ValueError(
                f"trace from mortar fire: the sim fired the mortar at cycle {ev.cycle} with "
                "no flight-software event of that cycle before it (a delayed command?): "
                "trace this run from entry"
            )
        self._rows.truth(sim.truth())  # the cycle's start: the sim has not yet fired it
        self._on = True

    def clock(self, t: float) -> None:
        pass

    def close(self) -> None:
        pass

    def adopt_rows(self, arrays: dict | None, last_truth, bodies_last: dict) -> None:
        """Take the truth rows a second process built (edl_bench.bagproc.RemoteTrace)."""
        self._arrays = arrays
        self._data.last_truth = last_truth
        self._data.bodies_last.update(bodies_last)

    def data(self) -> RunData:
        return self._rows.finish(self._arrays)


def _truth_row(tr: Truth, rows: dict, peaks: dict, i: int, last: dict) -> None:
    c = next((b for b in tr.bodies if "lander" in b.parts), None)
    ch = next((b for b in tr.bodies if b.name == "parachute"), None)
    rows["cycle"].append(int(tr.cycle))
    rows["t"].append(tr.t)
    rows["configuration"].append(tr.configuration)
    rows["carrier"].append(c.name if c else "")
    rows["agl"].append(c.altitude_agl if c else np.nan)
    rows["r_mci"].append(c.position if c else _NAN3)
    rows["v_mci"].append(c.velocity if c else _NAN3)
    rows["q_mci"].append(c.orientation if c else _NAN4)
    rows["w"].append(c.angular_velocity if c else _NAN3)
    rows["cg_station"].append(c.cg_station if c else _NAN3)
    rows["r_enu"].append(c.position_enu if c else _NAN3)
    rows["v_enu"].append(c.velocity_enu if c else _NAN3)
    rows["q_enu"].append(c.orientation_enu if c else _NAN4)
    rows["aoa"].append(c.total_aoa if c else np.nan)
    rows["mach"].append(c.mach if c else np.nan)
    rows["qbar"].append(c.dynamic_pressure if c else np.nan)
    rows["chute_aoa"].append(ch.total_aoa if ch else np.nan)
    rows["chute_q_enu"].append(ch.orientation_enu if ch else _NAN4)
    rows["chute_drag"].append(float(np.linalg.norm(ch.aero_force)) if ch else np.nan)
    rows["wind_enu"].append(tr.wind_enu)
    rows["radar_power"].append(bool(tr.radar_power))
    for ln in tr.lines:
        peaks.setdefault(ln.name, {})[i] = ln.peak_tension
    for b in tr.bodies:
        last[b.name] = (tr.t, b.altitude_agl, np.asarray(b.position_enu, float))


def nadir_angle(q_enu: np.ndarray, axis_up: bool = False) -> np.ndarray:
    """Angle [rad] of each body's x axis (or, axis_up, of -x: the parachute's canopy axis)
    from the local nadir; q_enu [n, 4] body -> ENU (x, y, z, w)."""
    q = np.atleast_2d(q_enu)
    up_of_x = 2.0 * (q[:, 0] * q[:, 2] - q[:, 1] * q[:, 3])  # ENU up component of body x
    c = up_of_x if axis_up else -up_of_x
    return np.arccos(np.clip(c, -1.0, 1.0))
