"""The fault injector: a fault-insertion unit between the vehicle and the flight software.

ROS-free. The same object runs inside `fault_node` (the bench: a process between the
publishers and fsw_node) and inside the in-process runner, called in the same order with
the same messages, so both give the same faulted inputs, commands and records:

    start()                        -> the radar faults of the first cycle
    inputs(k, imu, radar, disc)    -> the deliveries to the flight software in cycle k
    command(cmd)                   -> the command the vehicle gets (actuator faults)
    next_radar(k + 1, t)           -> the radar faults of cycle k + 1 (after command k)
    note_events(events)            -> fsw and sim events, for event triggers
    take_records()                 -> fault records (onset, end) since the last call

Activity. A fault is evaluated once per cycle (at `next_radar` for that cycle, or at
`inputs` for the first). Its onset is the first cycle c that meets its trigger: `cycle`
(c >= cycle), `time` (t_c >= time) or `event` (c >= e + EVENT_LAG and t_c >= t_e + delay,
e and t_e the cycle and time of the first event of that name): the lag of two cycles is
what a fault-insertion unit between the flight software and the vehicle is sure to have
seen on either bus (fsw events of cycle e precede command e; sim events of cycle e precede
the inputs of e + 1), so the onset does not depend on delivery order, on the bench or in
process. It stays active for `duration` (ceil(duration / cycle) cycles) or to the end.

Message faults (per cycle, on the one message of the stream): drop (with a probability,
one draw per message from the fault's own stream of the run seed), delay (delivered the
first cycle at or after t + delay), stale (the last message delivered before the onset,
again), duplicate, reorder (held one cycle, delivered after its successor), corrupt (a
field set to NaN/Inf/a value), wrong_frame (header.frame_id replaced). Sensor faults:
imu_bias (accel/gyro bias integrated over the sample), imu_saturation (increments clipped
at limit * dt per axis), leg_switch_stuck; the radar's act in the radar model (this object
only says which are active). Actuator faults: pyro_fail (a pyro removed from the
command), engine_stuck_off, engine_stuck_at (the engines' duty replaced).
"""

from __future__ import annotations

import copy
import json
import math
from dataclasses import dataclass, replace

import numpy as np

from edl_core.contract import Command, DiscreteSample, Event, ImuSample, RadarOut
from edl_core.seeds import sub_rng

from .plan import Fault, FaultPlan, parse_field

SOURCE = "injector"  # Event.source of the fault records
EVENT_LAG = 2  # cycles from an event to the first cycle a trigger on it can act in
TIME_EPS = 1e-6  # [s]
STREAMS = ("imu", "radar", "discrete")


@dataclass
class Delivery:
    stream: str  # imu, radar or discrete
    msg: ImuSample | RadarOut | DiscreteSample
    frame_id: str | None = None  # None: the topic's own


class Injector:
    def __init__(self, plan: FaultPlan, seed: int, cycle: float):
        self.plan, self.dt = plan, float(cycle)
        self.faults = list(plan.faults)
        self._rng = {f.name: sub_rng(seed, "faults", i) for i, f in enumerate(self.faults)}
        self._first: dict[tuple[str, str], tuple[int, float]] = {}  # (name, source) -> (e, t)
        self._onset: dict[str, tuple[int, float]] = {}
        self._end: dict[str, int] = {}  # first cycle no longer active
        self._active: dict[str, bool] = {f.name: False for f in self.faults}
        self._evaluated = -1
        self.started = False
        self._records: list[Event] = []
        self._last: dict[str, object] = {}  # stream -> last message delivered
        self._stale: dict[str, object] = {}  # fault -> message it repeats
        self._delayed: list[tuple[float, int, Delivery]] = []  # (due t, order, delivery)
        self._held: dict[str, Delivery] = {}  # reorder: fault -> held delivery
        self._n_delayed = 0
        # messages or commands changed (radar-model faults: cycles active)
        self.counts: dict[str, int] = {f.name: 0 for f in self.faults}

    # ------------------------------------------------------------------ triggers
    def note_events(self, events) -> None:
        for e in events:
            key = (str(e.name), str(e.source))
            if key not in self._first:
                self._first[key] = (int(e.cycle), float(e.t))

    def _event(self, name: str, source: str | None) -> tuple[int, float] | None:
        hits = [v for (n, s), v in self._first.items() if n == name and source in (None, s)]
        return min(hits) if hits else None

    def _meets(self, f: Fault, k: int, t: float) -> bool:
        tr = f.trigger
        if tr.cycle is not None:
            return k >= tr.cycle
        if tr.time is not None:
            return t >= tr.time - TIME_EPS
        e = self._event(tr.event, tr.source)
        return e is not None and k >= e[0] + EVENT_LAG and t >= e[1] + tr.delay - TIME_EPS

    def _evaluate(self, k: int, t: float) -> None:
        if k <= self._evaluated:
            return
        self._evaluated = k
        for f in self.faults:
            was = self._active[f.name]
            if f.name not in self._onset and self._meets(f, k, t):
                self._onset[f.name] = (k, t)
                n = None if f.duration is None else math.ceil(f.duration / self.dt - 1e-9)
                self._end[f.name] = k + n if n is not None else -1
            on = f.name in self._onset and (self._end[f.name] < 0 or k < self._end[f.name])
            if on and f.where in ("radar", "process"):
                self.counts[f.name] += 1  # the radar model's or a process's: cycles active
            if on != was:
                self._active[f.name] = on
                self._record(f, k, t, on)

    def _record(self, f: Fault, k: int, t: float, on: bool) -> None:
        body = {
            "fault": f.name,
            "kind": f.kind,
            "class": f.cls,
            "state": "on" if on else "off",
            "topic": f.topic,
            "trigger": f.trigger.describe(),
            "duration_s": f.duration,
            "params": f.params,
        }
        if not on:
            body["affected"] = self.counts[f.name]
        self._records.append(
            Event(f"{f.name}:{'on' if on else 'off'}", SOURCE, k, t, json.dumps(body))
        )

    def tick(self, k: int, t: float) -> list[Event]:
        """Evaluate the faults for cycle k at time t on their own (a process-fault watcher,
        fault_node.process_node, which sees the clock but no bus); the records since the
        last call."""
        self.started = True
        self._evaluate(k, t)
        return self.take_records()

    def active(self, name: str) -> bool:
        return self._active[name]

    def onset(self, name: str) -> tuple[int, float] | None:
        return self._onset.get(name)

    def take_records(self) -> list[Event]:
        out, self._records = self._records, []
        return out

    # ------------------------------------------------------------------ radar model
    def _radar_active(self) -> list[list]:
        return [
            [f.name, f.kind, f.params]
            for f in self.faults
            if f.where == "radar" and self._active[f.name]
        ]

    def start(self, k: int, t: float) -> list[list]:
        """The radar faults active in the first cycle k (at time t)."""
        self.started = True
        self._evaluate(k, t)
        return self._radar_active()

    def next_radar(self, k: int, t: float) -> list[list]:
        """The radar faults active in cycle k (after command k - 1): [name, kind, params]."""
        self._evaluate(k, t)
        return self._radar_active()

    # ------------------------------------------------------------------ the bus
    def inputs(
        self, k: int, imu: ImuSample, radar: RadarOut, disc: DiscreteSample
    ) -> list[Delivery]:
        """What reaches the flight software in cycle k (in delivery order)."""
        self._evaluate(k, float(imu.t))
        t = float(imu.t)
        out: list[Delivery] = []
        due = sorted(d for d in self._delayed if d[0] <= t + TIME_EPS)
        self._delayed = [d for d in self._delayed if d[0] > t + TIME_EPS]
        out += [d[2] for d in due]
        for stream, msg in (("imu", imu), ("radar", radar), ("discrete", disc)):
            out += self._stream(stream, msg, t)
        for d in out:
            self._last[d.stream] = d.msg
        return out

    def _stream(self, stream: str, msg, t: float) -> list[Delivery]:
        faults = [f for f in self.faults if f.stream == stream and f.where == "bus"]
        d = Delivery(stream, msg)
        copied = False
        for f in faults:
            if not self._active[f.name]:
                self._stale.pop(f.name, None)
                continue
            if f.kind in ("corrupt", "imu_bias", "imu_saturation", "leg_switch_stuck"):
                if not copied:
                    d.msg, copied = copy.deepcopy(d.msg), True
                self._modify(f, stream, d.msg)
                self.counts[f.name] += 1
            elif f.kind == "wrong_frame":
                d.frame_id = f.params["frame_id"]
                self.counts[f.name] += 1
            elif f.kind == "drop":
                if self._rng[f.name].random() < f.params["probability"]:
                    self.counts[f.name] += 1
                    return []
            elif f.kind == "stale":
                if f.name not in self._stale:
                    self._stale[f.name] = self._last.get(stream)
                old = self._stale[f.name]
                self.counts[f.name] += 1
                return [] if old is None else [Delivery(stream, old, d.frame_id)]
            elif f.kind == "delay":
                self._delayed.append((t + f.params["delay"], self._n_delayed, d))
                self._n_delayed += 1
                self.counts[f.name] += 1
                return []
            elif f.kind == "duplicate":
                self.counts[f.name] += 1
                return [d, Delivery(stream, d.msg, d.frame_id)]
            elif f.kind == "reorder":
                held = self._held.pop(f.name, None)
                self.counts[f.name] += 1
                if held is None:
                    self._held[f.name] = d
                    return []
                return [d, held]
        for f in faults:  # a reorder that ended with a message held: deliver it now
            if f.kind == "reorder" and not self._active[f.name] and f.name in self._held:
                return [self._held.pop(f.name), d]
        return [d]

    def _modify(self, f: Fault, stream: str, m) -> None:
        p = f.params
        if f.kind == "corrupt":
            beam, name, elem = parse_field(stream, p["field"])
            target = m.beams[beam] if beam is not None else m
            value = p["value"]
            cur = getattr(target, name)
            if isinstance(cur, np.ndarray):
                arr = np.array(cur, float)
                if elem is None:
                    arr[:] = value
                else:
                    arr[elem] = value
                setattr(target, name, arr)
            else:
                setattr(target, name, type(cur)(value) if isinstance(cur, bool) else value)
        elif f.kind == "imu_bias":
            m.delta_v = np.asarray(m.delta_v, float) + np.asarray(p["accel"]) * m.dt
            m.delta_angle = np.asarray(m.delta_angle, float) + np.asarray(p["gyro"]) * m.dt
        elif f.kind == "imu_saturation":
            lim_v, lim_a = p["accel_limit"] * m.dt, p["rate_limit"] * m.dt
            m.delta_v = np.clip(np.asarray(m.delta_v, float), -lim_v, lim_v)
            m.delta_angle = np.clip(np.asarray(m.delta_angle, float), -lim_a, lim_a)
        elif f.kind == "leg_switch_stuck":
            legs = list(m.leg_contact)
            for i in p["legs"]:
                legs[i] = p["state"] == "closed"
            m.leg_contact = legs

    # ------------------------------------------------------------------ actuators
    def command(self, cmd: Command) -> Command:
        """The command the vehicle gets in the cycle of `cmd`."""
        out = cmd
        for f in self.faults:
            if f.where != "command" or not self._active[f.name]:
                continue
            if out is cmd:
                out = replace(cmd, pyro=list(cmd.pyro), engine_duty=list(cmd.engine_duty))
            if f.kind == "pyro_fail":
                if f.params["pyro"] in out.pyro:
                    out.pyro = [x for x in out.pyro if x != f.params["pyro"]]
                    self.counts[f.name] += 1
            else:
                n = len(out.engine_duty)
                engines = range(n) if f.params["engines"] == "all" else f.params["engines"]
                duty = 0.0 if f.kind == "engine_stuck_off" else float(f.params["duty"])
                for i in engines:
                    if i < n:
                        out.engine_duty[i] = duty
                self.counts[f.name] += 1
        return out
