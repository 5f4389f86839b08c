"""The in-process runner: the three cores wired by direct calls, cycle by cycle.

Same cores, same order and same message contents as the ROS bench (cycle k: truth and
IMU, then the radar, then the flight software, then the sim applies command k and
integrates to k + 1), recorded to the same MCAP form with the same CDR bytes
(edl_ros.convert). It is the fast path for single runs and for Monte Carlo; tests hold it
equal to the bench byte for byte.

With a fault plan the injector (fault_node.injector) sits between the cores as fault_node
does on the bench, called in the same order: the radar faults of cycle k set before the
radar measures it, the inputs of cycle k passed through it to the flight software, which
then runs its cycle k from what reached it (FlightSoftware.receive / frame), the command
passed through it to the sim; its records go to fault/records, the command the vehicle
got to fault/command (both in the bag only).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from edl_bench import bagproc, cores
from edl_bench.bagdata import TraceSink
from edl_bench.checkpoints import Start, Writer
from edl_bench.scenario import RunSpec
from edl_core.contract import Event, Status
from edl_core.params import edited
from edl_ros import convert, odometry
from edl_ros.bag import BagWriter
from edl_ros.logclock import LogClock
from edl_ros.topics import FAULT_BUS, FAULT_TOPICS, TOPICS
from fault_node.injector import SOURCE, Injector
from fault_node.plan import FaultPlan
from fsw_node.core import FswOutput
from sim_node.views import SceneViews


class BagSink:
    """Writes contract objects to a bag exactly as the bench's nodes publish them (and the
    same bytes to a live view, edl_ros.live, when given one)."""

    def __init__(
        self,
        bag_dir: Path,
        epoch: float,
        custom_data: dict | None = None,
        live=None,
        compression: str | None = "zstd",
        topics=TOPICS,
    ):
        self.epoch = epoch
        self.writer = BagWriter(bag_dir, custom_data=custom_data, compression=compression)
        self.live = live
        self._log = LogClock()
        self._topics = {}
        for t in topics:
            self.writer.add_topic(t.full, t.type, t.qos)
            self._topics[t.name] = t
            if live is not None:
                live.add_topic(t.full, t.type, latched=t.qos.durability == "transient_local")

    def wants_truth(self, sim) -> bool:
        return True  # a bag holds every cycle

    def put(self, name: str, obj, t: float | None = None) -> None:
        """Write a contract object (stamped at its own `t`, or at `t` for a view)."""
        tp = self._topics[name]
        t = obj.t if t is None else t
        self._write(tp.full, convert.encode(tp.type, obj, self.epoch, t), t)

    def clock(self, t: float) -> None:
        self._write("/clock", convert.clock(self.epoch, t), t)
        self._log.on_clock(convert.stamp_ns(self.epoch, t))

    def put_views(self, views: SceneViews, truth, stamp: int, lines, t: float) -> None:
        """The cycle's tf frames and 3D markers, drawn from its truth."""
        self.put("/tf", views.frames(truth, stamp), t)
        self.put("viz/markers", views.markers(truth, stamp, lines), t)

    def put_bus(self, name: str, obj, frame_id: str | None = None) -> None:
        """What fault_node publishes (a faulted input, a frame tick), logged by the
        recorder's own rule (edl_ros.logclock.LogClock: the stamp, never going back on a
        topic): a delay or a reorder delivers inputs out of stamp order."""
        tp = self._topics[name]
        data = convert.encode(tp.type, obj, self.epoch, frame_id=frame_id)
        ns = self._log.log_time(tp.full, tp.type, data)
        self.writer.write(tp.full, data, ns)
        if self.live is not None:
            self.live.log(tp.full, data, ns)

    def _write(self, topic: str, data: bytes, t: float) -> None:
        ns = convert.stamp_ns(self.epoch, t)
        self.writer.write(topic, data, ns)
        if self.live is not None:
            self.live.log(topic, data, ns)

    def close(self) -> None:
        self.writer.close()


class _Sinks:
    """The bag and/or the trace of a run, fed the same objects in the same order (the
    views, which only a bag records, go to the bag alone: `bag`)."""

    def __init__(self, sinks: list, bag: BagSink | None):
        self.sinks = sinks
        self.bag = bag
        if len(sinks) == 1:  # one sink (a bag, or a Monte Carlo case's trace): its own methods
            self.put, self.clock = sinks[0].put, sinks[0].clock

    def __bool__(self) -> bool:
        return bool(self.sinks)

    def wants_truth(self, sim) -> bool:
        return any(s.wants_truth(sim) for s in self.sinks)

    def put(self, name: str, obj) -> None:
        for s in self.sinks:
            s.put(name, obj)

    def clock(self, t: float) -> None:
        for s in self.sinks:
            s.clock(t)

    def close(self) -> None:
        for s in self.sinks:
            s.close()


def run_inprocess(
    spec: RunSpec,
    seed: int,
    bag_dir: Path | None,
    progress=None,
    custom_data=None,
    live=None,
    live_wait_s: float = 0.0,
    trace=None,
    compression: str | None = "zstd",
    plan: FaultPlan | None = None,
    checkpoints: Writer | None = None,
    start: Start | None = None,
    bag_process: bool | None = None,
) -> dict:
    """Fly the run; returns {'wall_time_s', 'sim_time_s', 'sim_start_s', 'cycles',
    'finish_reason'}.

    `bag_dir`: record the bag there (chunks `compression`ed: None, 'zstd' or 'lz4');
    `live`: a live view (edl_ros.live.LiveView) fed every recorded message (the run waits
    up to `live_wait_s` for its first client); `trace`: a further sink
    (edl_bench.bagdata.TraceSink) fed the same contract objects, which asks for the truth
    snapshot only at the cycles it keeps; `plan`: a fault plan (fault_node.plan) flown
    with the injector between the cores; `checkpoints`: write the checkpoints it asks
    for (edl_bench.checkpoints.Writer: into its own directory, with or without a bag);
    `start`: fly on from a checkpoint (its cores, spec and seed; edl_bench.checkpoints.load);
    `bag_process`: write the bag from a second process (edl_bench.bagproc: the same bytes;
    None, the default: wherever it can be, without a live view), or in this one (False);
    without a bag, the same for a trace's truth rows (a trace from the run's start or from
    entry: the same data)."""
    if start is not None:
        spec, seed = start.spec, start.seed
        sim, radar = start.sim, start.radar
        script = start.commander if spec.commander == "scripted" else None
        fsw = start.commander if script is None else None
    else:
        sim = cores.make_sim(spec, seed)
        radar = cores.make_radar(spec, seed)
        script = cores.make_commander(spec, sim)
        fsw = cores.make_fsw(spec, seed) if script is None else None
    if plan is not None and script is not None:
        raise ValueError(f"fault plan {plan.name}: a scripted run has no flight software")
    if plan is not None and (checkpoints is not None or start is not None):
        raise ValueError(f"fault plan {plan.name}: not with checkpoints (not yet)")
    inj = Injector(plan, seed, sim.dt) if plan is not None else None
    delivered = {s: 0 for s in FAULT_BUS}  # messages delivered so far, per stream
    topics = TOPICS if inj is None else (*TOPICS, *FAULT_TOPICS)
    bag = views = None
    if bag_dir is not None:
        bag = BagSink(bag_dir, spec.clock_epoch, custom_data, live, compression, topics)
        with edited(spec.edits):
            views = SceneViews.from_files(sim.env, sim.vehicle, spec.truth.files.get("radar"))
        if live is None and (bagproc.available() if bag_process is None else bag_process):
            bag = bagproc.RemoteBag(bag, sim, views)  # the bag on the second core
    elif (
        isinstance(trace, TraceSink)
        and trace.start in ("run", "entry")
        and (bagproc.available() if bag_process is None else bag_process)
    ):
        trace = bagproc.RemoteTrace(trace, sim)  # the trace's truth rows on the second core
    sink = _Sinks([x for x in (bag, trace) if x is not None], bag)
    if live is not None and live_wait_s > 0:
        live.wait_for_client(live_wait_s)
    touchdown_sent = bool(start.rig.get("touchdown_sent", False)) if start else False
    ckw = checkpoints

    def records() -> None:
        for rec in inj.take_records():
            if bag:
                bag.put("fault/records", rec)

    t_start = sim.t
    t0 = time.perf_counter()
    try:
        if bag:
            bag.put("/tf_static", views.static(convert.stamp_ns(spec.clock_epoch, sim.t)), sim.t)
        if sink:
            sink.put(
                "sim/status", Status(Status.RUNNING, sim.cycle, sim.t, sim.dt, "lock-step running")
            )
        while True:
            for when in ckw.due(sim.cycle) if ckw is not None else ():
                ckw.write(when, sim, radar, fsw or script, {"touchdown_sent": touchdown_sent})
            # the snapshot is built only when someone reads it: a sink, or a powered radar
            # (which reads the bodies' motion alone: TruthSim.motion, the same figures)
            want = bool(sink) and sink.wants_truth(sim)
            truth = sim.truth() if want else sim.motion() if sim.radar_power else None
            imu, disc = sim.imu(), sim.discrete()
            if inj is not None and not inj.started:
                radar.set_injected(inj.start(sim.cycle, imu.t))  # as fault_node, on imu 0
                records()
            if sink:
                sink.clock(sim.t)
                if want:
                    sink.put("truth/state", truth)
                sink.put("imu/increment", imu)
                sink.put("sensors/discrete", disc)
                if bag:
                    stamp = convert.stamp_ns(spec.clock_epoch, sim.t)
                    bag.put_views(views, truth, stamp, sim.train.lines, sim.t)
                evs = sim.take_events()
                for ev in evs:
                    sink.put("sim/events", ev)
                if ckw is not None:
                    ckw.seen([e.name for e in evs], sim.cycle)
                if inj is not None:
                    inj.note_events(evs)
                if sim.touchdown is not None and not touchdown_sent:
                    sink.put("sim/touchdown", sim.touchdown)
                    touchdown_sent = True
            elif ckw is not None:  # no sink: the events only for the checkpoints
                ckw.seen([e.name for e in sim.take_events()], sim.cycle)
            r = radar.measure(truth) if truth is not None else radar.off(sim.cycle, sim.t)
            if script is not None:
                mach, agl = sim.probe()
                out = FswOutput(script.command_at(sim.cycle, sim.t, mach, agl), [], None)
            elif inj is None:
                out = fsw.step(imu, r, disc)
            else:
                for d in inj.inputs(sim.cycle, imu, r, disc):
                    fsw.receive(d.stream, d.msg, d.frame_id)
                    delivered[d.stream] += 1
                    if bag:  # as fault_node publishes it
                        bag.put_bus(FAULT_BUS[d.stream], d.msg, d.frame_id)
                if bag:
                    tick = Event("frame", SOURCE, sim.cycle, float(imu.t), json.dumps(delivered))
                    bag.put_bus("fault/frame", tick)
                out = fsw.frame(sim.cycle, imu.t)
                records()
            if sink:
                sink.put("radar/measurement", r)
                if out.phase is not None:
                    sink.put("fsw/phase", out.phase)
                for ev in out.events:
                    sink.put("fsw/events", ev)
                if out.nav is not None and bag:
                    bag.put("fsw/nav", out.nav)
                    if odometry.due(out.nav.cycle):
                        bag.put("fsw/odom", odometry.odometry(out.nav), out.nav.t)
                sink.put("fsw/command", out.command)
            if ckw is not None:
                ckw.seen([e.name for e in out.events], sim.cycle)
            cmd = out.command
            if inj is not None:
                inj.note_events(out.events)
                cmd = inj.command(out.command)
                if bag:
                    bag.put("fault/command", cmd)
                records()
                # as fault_node: the radar faults of the next cycle right after the command
                radar.set_injected(inj.next_radar(sim.cycle + 1, cmd.t + sim.dt))
                records()
            if sim.finished:
                break
            sim.apply(cmd)
            if sink or inj is not None or ckw is not None:
                evs = sim.take_events()
                for ev in evs if sink else ():
                    sink.put("sim/events", ev)
                if ckw is not None:
                    ckw.seen([e.name for e in evs], sim.cycle)
                if inj is not None:
                    inj.note_events(evs)
            sim.advance()
            if progress is not None and sim.cycle % 1000 == 0:
                progress(sim)
        if sink:
            sink.put(
                "sim/status", Status(Status.FINISHED, sim.cycle, sim.t, sim.dt, sim.finish_reason)
            )
    finally:
        if sink:
            sink.close()
    return {
        "wall_time_s": time.perf_counter() - t0,
        "sim_time_s": sim.t,
        "sim_start_s": t_start,
        "cycles": sim.cycle,
        "finish_reason": sim.finish_reason,
    }
