"""Fault plans: which faults to inject, when, and what the run is then expected to show.

A plan is a parameter file (YAML; every physical number with its unit and source tag, as
everywhere in config/), named by a scenario (`faults:`) or given with `edl run --faults`:

    name: radar-beam-2-lost
    description: "beam 2's receiver dies at radar power-on"
    faults:
      - name: beam2                       # unique in the plan; names the fault's records
        kind: radar_beam_lost             # see KINDS
        trigger: {event: radar_on, delay: {value: 2.0, unit: s, source: "E: ..."}}
        duration: {value: 30.0, unit: s, source: "E: ..."}   # optional: to the end
        params: {beam: 2}
    expect:
      - {event: fault_radar_rejected, after: beam2, within: {value: 2.0, unit: s, source: "E: ..."}}
      - {no_event: fault_fsw_exception}
      - {figure: separation_agl_m, max: {value: 990.0, unit: m, source: "S: 940 m separation"}}
      - {finish: touchdown}

`checkpoint: EVENT` (a plan of process faults only): the campaign (`edl faults`) first flies
the scenario in process to a checkpoint after EVENT and flies the plan on the bench from it
(`edl run --from`), so a real-time run covers only the minutes that matter.

Triggers (exactly one of): `time` (sim time [s]), `cycle`, `event` (the first event of that
name, from `source` fsw or sim if given; `delay` [s] after it). A fault is active in
cycle c from its onset cycle for `duration` (rounded up to whole cycles), or to the end.
The onset of an event trigger, deterministic in lock-step and the same on the bench and in
process: an event of cycle e acts from cycle e + 2 (fault_node.injector.EVENT_LAG), and
`delay` seconds after the event.

Classes and kinds (KINDS): message faults on one FSW sensor topic (`topic`:
imu/increment, radar/measurement or sensors/discrete); sensor faults (the IMU's and the
leg switches' act on their messages, the radar's in the radar model); actuator faults on
the command between the flight software and the vehicle; process faults (`process_kill`,
params {node: radar_node or fsw_node}) kill a node's process at the onset and start it
again after `duration` (fsw_node warm, from its warm-restart record), on the bench in
real time only (in lock-step the sim would wait for the dead node's answer:
fault_node.process_node). Expected outcomes (`expect`)
are checked against the recorded run (edl_bench.faults) and written to the summary as
pass or fail with the evidence.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from edl_core.names import Pyro
from edl_core.params import ListOf, Opt, ParameterError, Qty, read_yaml, to_si, validate

SENSOR_TOPICS = {
    "imu/increment": "imu",
    "radar/measurement": "radar",
    "sensors/discrete": "discrete",
}
_P = {"min": 0.0, "min_exclusive": True}
# nodes a process fault may kill: the radar restarts from its parameters as a powered-up
# radar does; fsw_node restarts warm, from the state it keeps every frame in its
# warm-restart record (fsw_node.node: a flight computer's memory that survives a reset)
PROCESS_NODES = ("radar_node", "fsw_node")


@dataclass(frozen=True)
class Kind:
    cls: str  # message, sensor, actuator
    where: str  # bus (the injector, on a message), radar (the radar model), command
    params: dict
    topic: str | None = None  # the topic a sensor fault acts on (message faults: any)


# Fields a `corrupt` fault may set, with their units (SI), per topic.
CORRUPTIBLE = {
    "imu": {"delta_v": "m/s", "delta_angle": "rad", "dt": "s", "t": "s", "valid": "bool"},
    "radar": {
        "altitude": "m",
        "altitude_sigma": "m",
        "altitude_valid": "bool",
        "velocity": "m/s",
        "velocity_sigma": "m/s",
        "velocity_valid": "bool",
        "range": "m",  # beams[i].range
        "doppler_velocity": "m/s",  # beams[i].doppler_velocity
        "valid": "bool",  # beams[i].valid
    },
    "discrete": {"leg_contact": "bool"},
}

KINDS: dict[str, Kind] = {
    # message faults
    "drop": Kind("message", "bus", {"probability": Qty("-", min=0.0, max=1.0, optional=True)}),
    "delay": Kind("message", "bus", {"delay": Qty("s", **_P)}),
    "stale": Kind("message", "bus", {}),
    "duplicate": Kind("message", "bus", {}),
    "reorder": Kind("message", "bus", {}),
    "corrupt": Kind("message", "bus", {"field": Opt(str), "value": Opt((str, bool, dict))}),
    "wrong_frame": Kind("message", "bus", {"frame_id": Opt(str)}),
    # sensor faults
    "imu_bias": Kind(
        "sensor",
        "bus",
        {
            "accel": Qty("m/s^2", shape=(3,), optional=True),
            "gyro": Qty("deg/s", shape=(3,), optional=True),
        },
        "imu/increment",
    ),
    "imu_saturation": Kind(
        "sensor",
        "bus",
        {
            "accel_limit": Qty("m/s^2", optional=True, **_P),
            "rate_limit": Qty("deg/s", optional=True, **_P),
        },
        "imu/increment",
    ),
    "leg_switch_stuck": Kind(
        "sensor",
        "bus",
        {"legs": Opt(list), "state": Opt(str, choices=("closed", "open"))},
        "sensors/discrete",
    ),
    "radar_beam_lost": Kind("sensor", "radar", {"beam": Opt(int, min=0)}),
    "radar_beam_stuck": Kind("sensor", "radar", {"beam": Opt(int, min=0)}),
    "radar_lock_heatshield": Kind("sensor", "radar", {"radius": Qty("m", **_P)}),
    "radar_power_loss": Kind("sensor", "radar", {}),
    # actuator faults
    "pyro_fail": Kind(
        "actuator", "command", {"pyro": Opt(str, choices=tuple(str(p) for p in Pyro))}
    ),
    "engine_stuck_off": Kind("actuator", "command", {"engines": Opt((list, str))}),
    "engine_stuck_at": Kind(
        "actuator", "command", {"engines": Opt((list, str)), "duty": Qty("-", min=0.0, max=1.0)}
    ),
    # process faults (bench, real time): the node's process killed (SIGKILL) at the onset
    # and started again after `duration` (none: not restarted): radar_node fresh from its
    # parameters, fsw_node warm from its warm-restart record
    "process_kill": Kind("process", "process", {"node": Opt(str, choices=PROCESS_NODES)}),
}
CLASSES = ("message", "sensor", "actuator", "process")

# figure name suffix -> unit of the figure (summary.json names carry their unit)
FIGURE_UNITS = {"_mps": "m/s", "_dps": "deg/s", "_deg": "deg", "_m": "m", "_s": "s", "_n": "N"}


@dataclass(frozen=True)
class Trigger:
    time: float | None = None  # [s] sim time
    cycle: int | None = None
    event: str | None = None
    source: str | None = None  # fsw, sim or either
    delay: float = 0.0  # [s] after the event

    def describe(self) -> str:
        if self.time is not None:
            return f"at t = {self.time:g} s"
        if self.cycle is not None:
            return f"at cycle {self.cycle}"
        src = f" ({self.source})" if self.source else ""
        return (
            f"{self.delay:g} s after {self.event}{src}" if self.delay else f"on {self.event}{src}"
        )


@dataclass(frozen=True)
class Fault:
    name: str
    kind: str
    trigger: Trigger
    duration: float | None  # [s]; None: to the end of the run
    params: dict[str, Any]  # SI
    topic: str | None = None  # the sensor topic it acts on (bus faults)

    @property
    def cls(self) -> str:
        return KINDS[self.kind].cls

    @property
    def where(self) -> str:
        return KINDS[self.kind].where

    @property
    def stream(self) -> str | None:
        """imu, radar or discrete: the input it acts on (bus faults)."""
        return SENSOR_TOPICS.get(self.topic) if self.topic else None


@dataclass(frozen=True)
class Expectation:
    kind: str  # event, no_event, figure, finish
    name: str  # event name, figure name or finish reason
    source: str | None = None
    after: str | None = None  # fault name whose onset starts the window
    within: float | None = None  # [s]
    min: float | None = None  # figure bounds, in the figure's unit
    max: float | None = None
    text: str = ""  # as the plan states it

    def describe(self) -> str:
        return self.text


@dataclass(frozen=True)
class FaultPlan:
    name: str
    description: str
    path: Path
    faults: tuple[Fault, ...]
    expect: tuple[Expectation, ...] = field(default_factory=tuple)
    scenario: str | None = None  # the scenario a campaign flies it on
    # the event after which a campaign takes a checkpoint in process and flies the plan
    # from it (process faults only: real time from the interesting minutes)
    checkpoint: str | None = None

    @property
    def classes(self) -> list[str]:
        return sorted({f.cls for f in self.faults}, key=CLASSES.index)

    @property
    def process_only(self) -> bool:
        """Only process faults (a plan for the bench in real time)."""
        return bool(self.faults) and all(f.cls == "process" for f in self.faults)

    def needs(self, where: str) -> bool:
        return any(f.where == where for f in self.faults)


_TRIGGER = {
    "time": Qty("s", min=0.0, optional=True),
    "cycle": Opt(int, min=0, optional=True),
    "event": Opt(str, optional=True),
    "source": Opt(str, choices=("fsw", "sim"), optional=True),
    "delay": Qty("s", min=0.0, optional=True, default=0.0),
}
_FAULT = {
    "name": Opt(str, optional=True),
    "kind": Opt(str, choices=tuple(KINDS)),
    "topic": Opt(str, choices=tuple(SENSOR_TOPICS), optional=True),
    "trigger": Opt(dict),
    "duration": Qty("s", optional=True, **_P),
    "params": Opt(dict, optional=True, default=None),
}
_QTY_ANY = Opt(dict)
_EXPECT = {
    "event": Opt(str, optional=True),
    "no_event": Opt(str, optional=True),
    "figure": Opt(str, optional=True),
    "finish": Opt(str, optional=True),
    "source": Opt(str, choices=("fsw", "sim"), optional=True),
    "after": Opt(str, optional=True),
    "within": Qty("s", min=0.0, optional=True),
    "min": Opt(dict, optional=True),
    "max": Opt(dict, optional=True),
}
SCHEMA = {
    "name": Opt(str),
    "description": Opt(str, optional=True, default=""),
    "scenario": Opt(str, optional=True),
    "checkpoint": Opt(str, optional=True),
    "faults": ListOf(_FAULT, min_len=1),
    "expect": ListOf(_EXPECT, optional=True),
}
_FIELD_RE = re.compile(r"^(?:beams\[(\d+)\]\.)?([a-z_]+)(?:\[(\d+)\])?$")


def figure_unit(name: str) -> str | None:
    for suffix, unit in FIGURE_UNITS.items():
        if name.endswith(suffix):
            return unit
    return None


def parse_field(stream: str, spec: str) -> tuple[int | None, str, int | None]:
    """(beam index, field, element index) of a `corrupt` field such as `delta_v[2]`,
    `altitude` or `beams[1].range`; ValueError naming what is wrong."""
    m = _FIELD_RE.match(spec)
    known = CORRUPTIBLE[stream]
    if m is None or m.group(2) not in known:
        raise ValueError(f"field {spec!r}: not one of {sorted(known)} of {stream}")
    beam, name, elem = m.group(1), m.group(2), m.group(3)
    per_beam = name in ("range", "doppler_velocity", "valid") and stream == "radar"
    if per_beam != (beam is not None):
        raise ValueError(
            f"field {spec!r}: per-beam fields are beams[i].<field>, the others have no beams[i]"
        )
    return (None if beam is None else int(beam)), name, (None if elem is None else int(elem))


def _corrupt_value(stream: str, spec: str, value: Any, where: str, problems: list[str]) -> Any:
    try:
        _b, name, _e = parse_field(stream, spec)
    except ValueError as exc:
        problems.append(f"{where}.field: {exc}")
        return None
    unit = CORRUPTIBLE[stream][name]
    if unit == "bool":
        if not isinstance(value, bool):
            problems.append(f"{where}.value: {name} is a boolean; give true or false")
            return None
        return value
    if isinstance(value, str):
        special = {"nan": math.nan, "inf": math.inf, "-inf": -math.inf}
        if value.lower() not in special:
            problems.append(f"{where}.value: nan, inf, -inf or {{value, unit, source}}")
            return None
        return special[value.lower()]
    if isinstance(value, dict):
        return validate({"v": Qty(unit)}, {"v": value}, where, problems).get("v")
    problems.append(f"{where}.value: nan, inf, -inf or {{value, unit: {unit}, source}}")
    return None


def _fault(i: int, d: dict, problems: list[str]) -> Fault | None:
    where = f"faults[{i}]"
    kind = KINDS[d["kind"]]
    name = d["name"] or f"{d['kind']}_{i}"
    topic = d["topic"]
    if kind.cls == "message" and topic is None:
        problems.append(f"{where}.topic: a message fault needs one of {sorted(SENSOR_TOPICS)}")
    if kind.cls != "message" and topic is not None and topic != kind.topic:
        problems.append(f"{where}.topic: {d['kind']} acts on {kind.topic or 'no topic'}")
    topic = topic or kind.topic
    tr = validate(_TRIGGER, d["trigger"], f"{where}.trigger", problems) or {}
    given = [k for k in ("time", "cycle", "event") if tr.get(k) is not None]
    if len(given) != 1:
        problems.append(f"{where}.trigger: give exactly one of time, cycle, event (got {given})")
    if tr.get("source") and not tr.get("event"):
        problems.append(f"{where}.trigger.source: only with event")
    raw = dict(d["params"] or {})
    pspec = dict(kind.params)
    if d["kind"] == "corrupt":
        pspec["value"] = Opt((str, bool, dict))
    params = validate(pspec, raw, f"{where}.params", problems) or {}
    if d["kind"] == "corrupt" and topic in SENSOR_TOPICS and params.get("field"):
        params["value"] = _corrupt_value(
            SENSOR_TOPICS[topic], params["field"], raw.get("value"), f"{where}.params", problems
        )
    if d["kind"] == "drop" and params.get("probability") is None:
        params["probability"] = 1.0
    if d["kind"] == "imu_bias":
        for k in ("accel", "gyro"):
            params[k] = [0.0] * 3 if params.get(k) is None else [float(x) for x in params[k]]
    if d["kind"] == "imu_saturation":
        params = {k: (math.inf if params.get(k) is None else params[k]) for k in
                  ("accel_limit", "rate_limit")}  # fmt: skip
    if d["kind"] == "leg_switch_stuck":
        legs = params.get("legs")
        if not (isinstance(legs, list) and legs and all(x in (0, 1, 2) for x in legs)):
            problems.append(f"{where}.params.legs: a list of leg indices 0..2, got {legs!r}")
    if d["kind"] in ("engine_stuck_off", "engine_stuck_at"):
        e = params.get("engines")
        ok = e == "all" or (
            isinstance(e, list) and e and all(isinstance(x, int) and x >= 0 for x in e)
        )
        if not ok:
            problems.append(f"{where}.params.engines: 'all' or a list of engine indices")
    return Fault(
        name=name,
        kind=d["kind"],
        trigger=Trigger(
            time=tr.get("time"),
            cycle=tr.get("cycle"),
            event=tr.get("event"),
            source=tr.get("source"),
            delay=float(tr.get("delay") or 0.0),
        ),
        duration=d["duration"],
        params=params,
        topic=topic,
    )


def _expectation(i: int, d: dict, names: set[str], problems: list[str]) -> Expectation | None:
    where = f"expect[{i}]"
    kinds = [k for k in ("event", "no_event", "figure", "finish") if d.get(k) is not None]
    if len(kinds) != 1:
        problems.append(f"{where}: give exactly one of event, no_event, figure, finish")
        return None
    kind = kinds[0]
    if d["after"] is not None and d["after"] not in names:
        problems.append(f"{where}.after: no fault named {d['after']!r} (faults: {sorted(names)})")
    bounds: dict[str, float | None] = {"min": None, "max": None}
    if kind == "figure":
        unit = figure_unit(d["figure"])
        if unit is None:
            problems.append(
                f"{where}.figure: {d['figure']!r} carries no unit in its name "
                f"(summary figures end in {sorted(FIGURE_UNITS)})"
            )
        for b in ("min", "max"):
            if d[b] is not None and unit is not None:
                v = validate({"v": Qty(unit)}, {"v": d[b]}, f"{where}.{b}", problems).get("v")
                bounds[b] = None if v is None else v / to_si(unit)  # in the figure's unit
        if bounds["min"] is None and bounds["max"] is None and unit is not None:
            problems.append(f"{where}: a figure needs min or max")
    elif d["min"] is not None or d["max"] is not None:
        problems.append(f"{where}: min/max only with figure")
    text = f"{kind} {d[kind]}"
    if kind == "figure":
        unit = figure_unit(d["figure"]) or ""
        lim = [f">= {bounds['min']:g}" if bounds["min"] is not None else "",
               f"<= {bounds['max']:g}" if bounds["max"] is not None else ""]  # fmt: skip
        text = f"{d['figure']} {' and '.join(x for x in lim if x)} {unit}".strip()
    elif kind in ("event", "no_event"):
        text = ("event " if kind == "event" else "no event ") + d[kind]
        if d["source"]:
            text += f" ({d['source']})"
        if d["within"] is not None:
            text += f" within {d['within']:g} s of {d['after'] or 'the first fault'}'s onset"
        elif d["after"]:
            text += f" after {d['after']}'s onset"
    else:
        text = f"run finishes with {d['finish']}"
    return Expectation(
        kind=kind,
        name=d[kind],
        source=d["source"],
        after=d["after"],
        within=d["within"],
        min=bounds["min"],
        max=bounds["max"],
        text=text,
    )


PLAN_DIR = Path(__file__).resolve().parent.parent / "config" / "faults"


def known_plans() -> list[str]:
    return sorted(q.stem for q in PLAN_DIR.glob("*.yaml"))


def plan_path(name_or_path: str | Path) -> Path:
    """A plan's file: a path if it is a file (or ends in .yaml), else a name in config/faults."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or p.is_file():
        return p
    return PLAN_DIR / f"{name_or_path}.yaml"


def load_plan(path: str | Path) -> FaultPlan:
    """Load and validate a fault plan; ParameterError naming file, key and reason."""
    p = Path(path)
    if not p.is_file():
        raise ParameterError(p, [f"no such fault plan (known: {', '.join(known_plans())})"])
    raw = read_yaml(p)
    problems: list[str] = []
    d = validate(SCHEMA, raw, "", problems)
    if problems:
        raise ParameterError(p, problems)
    faults = [f for i, fd in enumerate(d["faults"]) if (f := _fault(i, fd, problems))]
    names = [f.name for f in faults]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        problems.append(f"faults: names used more than once: {dup}")
    expect = [
        e
        for i, ed in enumerate(d["expect"] or [])
        if (e := _expectation(i, ed, set(names), problems))
    ]
    plan = FaultPlan(
        d["name"],
        d["description"],
        p.resolve(),
        tuple(faults),
        tuple(expect),
        d["scenario"],
        d["checkpoint"],
    )
    if plan.checkpoint is not None and faults and not plan.process_only:
        problems.append("checkpoint: a plan of process faults only flies from a checkpoint")
    if problems:
        raise ParameterError(p, problems)
    return plan
