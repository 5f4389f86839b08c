"""A bag's per-cycle flight-software inputs: grouping, decoding, stepping, writing.

`load_inputs` groups a bag's /clock, imu/increment, radar/measurement and
sensors/discrete by cycle as their recorded CDR bytes (`CycleInputs`); in a run with a
fault plan, `load_bus_inputs` groups what fsw_node read behind the injector (the faulted
inputs on fault/*, and each cycle's fault/frame tick) by frame (`BusFrame`); `decode` turns one
cycle into the contract types exactly as fsw_node decodes what it receives
(edl_ros.convert); `replay_inprocess` steps a flight-software core (any object with
fsw_node.core.FlightSoftware's `step`) through them; `write_inputs_bag` writes (crafted)
inputs back to a bag in the recorded layout, for a replay on the bench (edl_bench.replay,
edl_ros.player).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from edl_ros import convert
from edl_ros.topics import NAMESPACE, by_name

SENSORS = {
    "imu": ("imu/increment", "edl_msgs/msg/ImuIncrement"),
    "radar": ("radar/measurement", "edl_msgs/msg/RadarMeasurement"),
    "discrete": ("sensors/discrete", "edl_msgs/msg/DiscreteSensors"),
}


@dataclass
class CycleInputs:
    """The recorded inputs of one cycle: CDR bytes per sensor (None if absent)."""

    cycle: int
    stamp_ns: int  # sim time of the cycle as ROS time
    clock: bytes | None = None
    data: dict[str, bytes | None] = field(default_factory=dict)  # imu, radar, discrete


def load_inputs(bag: str | Path) -> list[CycleInputs]:
    """The bag's sensor inputs grouped by cycle (ascending), each with its /clock."""
    from edl_ros.bag import read_messages

    kinds = {f"{NAMESPACE}/{t}": (k, typ) for k, (t, typ) in SENSORS.items()}
    cycles: dict[int, CycleInputs] = {}
    clocks: dict[int, bytes] = {}
    for m in read_messages(bag, [*kinds, "/clock"], decode=False):
        if m.topic == "/clock":
            clocks[convert.clock_ns(m.data)] = m.data
            continue
        kind, typ = kinds[m.topic]
        msg, stamp = convert.decode_stamped(typ, m.data)
        ci = cycles.setdefault(int(msg.cycle), CycleInputs(int(msg.cycle), stamp))
        ci.data[kind] = m.data
    out = [cycles[k] for k in sorted(cycles)]
    for ci in out:
        ci.clock = clocks.get(ci.stamp_ns)
        for kind in SENSORS:
            ci.data.setdefault(kind, None)
    return out


BUS = {k: f"fault/{t}" for k, (t, _) in SENSORS.items()}  # edl_ros.topics.FAULT_BUS
FRAME = "fault/frame"


@dataclass
class BusFrame:
    """One frame of a faulted run as fsw_node read it: the faulted inputs delivered since
    the last frame (stream -> CDR bytes, in delivery order), the frame tick, its /clock."""

    cycle: int
    stamp_ns: int
    tick: bytes
    clock: bytes | None = None
    data: dict[str, list[bytes]] = field(default_factory=dict)


def has_bus(bag: str | Path) -> bool:
    """Whether the bag recorded the faulted inputs (a run with a fault plan)."""
    from edl_ros.bag import read_messages

    topic = f"{NAMESPACE}/{FRAME}"
    return any(True for _ in read_messages(bag, [topic], decode=False))


def load_bus_inputs(bag: str | Path) -> list[BusFrame]:
    """The faulted inputs of a run with a fault plan, frame by frame: frame k gets each
    stream's messages up to the count its tick says were delivered (fault_node.node), so
    the grouping does not depend on the order the recorder received topics in."""
    import json

    from edl_ros.bag import read_messages

    names = {f"{NAMESPACE}/{t}": k for k, t in BUS.items()}
    frame_topic = f"{NAMESPACE}/{FRAME}"
    msgs: dict[str, list[bytes]] = {k: [] for k in BUS}
    ticks: list[tuple[bytes, object, int]] = []
    clocks: dict[int, bytes] = {}
    for m in read_messages(bag, [*names, frame_topic, "/clock"], decode=False):
        if m.topic == "/clock":
            clocks[convert.clock_ns(m.data)] = m.data
        elif m.topic == frame_topic:
            ev, stamp = convert.decode_stamped("edl_msgs/msg/EdlEvent", m.data)
            ticks.append((m.data, ev, stamp))
        else:
            msgs[names[m.topic]].append(m.data)
    out, used = [], {k: 0 for k in BUS}
    for data, ev, stamp in ticks:
        counts = json.loads(ev.reason)
        f = BusFrame(int(ev.cycle), stamp, data, clocks.get(stamp))
        for k in BUS:
            n = int(counts.get(k, used[k]))
            f.data[k] = msgs[k][used[k] : n]
            used[k] = max(used[k], n)
        out.append(f)
    return out


def decode(ci: CycleInputs):
    """(ImuSample | None, RadarOut | None, DiscreteSample | None) of one cycle, decoded
    exactly as fsw_node decodes what it receives (edl_ros.convert)."""
    return tuple(
        None if ci.data.get(k) is None else convert.decode(SENSORS[k][1], ci.data[k])
        for k in ("imu", "radar", "discrete")
    )


def replay_inprocess(inputs: list[CycleInputs], fsw, on_cycle: Callable | None = None):
    """Step a FlightSoftware core through the inputs; returns its outputs in order.
    `on_cycle(ci, out, fsw)`, if given, is called after every cycle (records, checks)."""
    outs = []
    for ci in inputs:
        imu, radar, disc = decode(ci)
        if imu is None and radar is None and disc is None:
            continue
        out = fsw.step(imu, radar, disc)
        outs.append(out)
        if on_cycle is not None:
            on_cycle(ci, out, fsw)
    return outs


def write_inputs_bag(inputs: list[CycleInputs], out_dir: str | Path) -> Path:
    """A bag holding only the inputs (e.g. crafted ones), in the recorded layout."""
    from edl_ros.bag import BagWriter

    w = BagWriter(Path(out_dir))
    for name in ("/clock", *(t for t, _ in SENSORS.values())):
        t = by_name(name)
        w.add_topic(t.full, t.type, t.qos)
    for ci in inputs:
        if ci.clock is not None:
            w.write("/clock", ci.clock, ci.stamp_ns)
        for kind, (topic, _) in SENSORS.items():
            if ci.data.get(kind) is not None:
                w.write(f"{NAMESPACE}/{topic}", ci.data[kind], ci.stamp_ns)
    w.close()
    return Path(out_dir)
