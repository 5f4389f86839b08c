"""fsw_node: rclpy adapter of the flight-software core.

Subscribes imu/increment, radar/measurement and sensors/discrete (flight hardware only;
never truth). When all three of cycle k are in, it runs the core once and publishes
fsw/phase (on change) and fsw/events (the cycle's, if any), then fsw/command stamped k (the
lock-step handshake: the sim waits for it alone), then the navigation solution (fsw/nav,
and as odometry on fsw/odom) while the sim steps. Inputs are
buffered by cycle: if cycle k completes while an earlier cycle is still incomplete (a
sample that never came), the earlier one is run first with what it has (the core reports
the missing input), so every cycle gets its command and the node keeps running; an
exception in the core is reported as fault_fsw_exception with a safe command (the previous
one, without pyros). Exits when sim/status says FINISHED or FAILED
(the sim at the end of a run, the replay player at the end of a bag).

Behind a fault injector (`fault_bus` true, a run with a fault plan) it reads its inputs on
fault/imu/increment, fault/radar/measurement and fault/sensors/discrete as they come
(FlightSoftware.receive) and runs cycle k on the injector's fault/frame tick of k
(FlightSoftware.frame), once it holds every message the tick says was delivered, and
hands the core exactly those (a message that came early, for a later tick, waits for it:
a replay runs ahead of the flight software); so a dropped, late, repeated or corrupted
input reaches the core exactly as in process.

With `own_clock` (a real-time run) it is a flight computer on its own clock: it takes
inputs as they come (FlightSoftware.receive) and runs its frames on its own wall-clock
timer, from whatever it holds then (FlightSoftware.frame: the newest IMU samples summed,
the newest radar and discrete sample). The frame is slaved to the IMU's sample clock, as
flight computers commonly are: it runs `frame_phase` of a period (cycle/rate s of wall
time) after each new IMU sample arrives, stamped with that sample's cycle; with no new
sample for a period it free-runs, one frame per period stamped with the next cycle and
flown without one (the core reports the missing sample). A radar output that comes after
the frame is stale in the next one (reported); a frame the node was a whole period late
for is skipped, not made up. Nothing waits for anything: a sensor that dies, or a
radar_node that is restarted, leaves the frames running.

With `warm_store` (a path; a run whose fault plan kills fsw_node) the node keeps its
core's state there as a flight computer keeps it in memory that survives a processor reset:
rewritten atomically after every frame (edl_core.checkpoint.write_warm). Started again with
`warm_start` (the harness's restart after a `process_kill`), it resumes from that record
instead of from its parameters: the core reports fault_warm_restart in its first frame, and
the navigation dead-reckons over the cycles whose inputs it never received. While it is
down no command comes; the sim holds the last one it applied (sim_node.node), as actuator
drivers hold their state: harmless under the parachute, where the command carries no
thruster or engine firing, and not a model of a restart in powered descent, which the
vehicle's drivers would have to answer with their own watchdog.

With `diagnostics` (a real-time run) it publishes its compute time per cycle (p50, p99,
max) and, on its own clock, its frame counts (frames, frames_without_new_imu,
frames_skipped) on /diagnostics every 20 cycles and at the end.

Parameters: the flight software's inputs (fsw_node.inputs: files.fsw), fault_bus,
diagnostics, and the common ones (edl_ros.node). This process loads nothing of the truth
side (a test checks).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from edl_core.checkpoint import CheckpointError, read_warm, write_warm
from edl_core.contract import Command, DiscreteSample, Event, ImuSample, RadarOut, Status
from edl_core.names import Source, fault
from edl_ros import convert, odometry, timing
from edl_ros.node import EdlNode, run_node
from edl_ros.topics import FAULT_BUS, by_name
from fsw_node.core import FlightSoftware, FswOutput
from fsw_node.inputs import FswInputs
from fsw_node.kernels import warm_up


class FswNode(EdlNode):
    inputs_class = FswInputs
    clock_from_cycles = True  # on sim time, its clock is that of the cycle it runs

    def __init__(self):
        super().__init__(
            "fsw_node",
            {
                "fault_bus": (False, "read the inputs behind fault_node (fault plans)"),
                "diagnostics": (False, "publish compute-time statistics on /diagnostics"),
                "own_clock": (False, "real time: frames on this node's own timer (module doc)"),
                "cycle": (0.05, "[s] own_clock: the frame period in sim time"),
                "rate": (1.0, "own_clock: sim seconds per wall-clock second (the rig's pacing)"),
                "frame_phase": (0.4, "own_clock: first frame this part of a period after IMU 1"),
                "warm_store": ("", "own_clock: keep the core's state in this file every frame"),
                "warm_start": (False, "resume from the warm_store record (a restart)"),
            },
        )
        self.compute = timing.Stats()
        self.p_diag = self.output("/diagnostics") if self.params["diagnostics"] else None
        self.fault_bus = bool(self.params["fault_bus"])
        self.received = {s: 0 for s in FAULT_BUS}
        self.bus_held: dict[str, list] = {s: [] for s in FAULT_BUS}  # (msg, frame) not yet taken
        self.taken = {s: 0 for s in FAULT_BUS}
        self.ticks: list[tuple[int, float, dict]] = []
        warm_up()  # the compiled kernels now, not in the first frame
        self.warm_store = str(self.params["warm_store"])
        if self.params["warm_start"]:
            if not self.warm_store:
                raise ValueError("warm_start: needs warm_store, the record to resume from")
            self.fsw: FlightSoftware = self._warm_core()
        else:
            self.fsw = self.core("fsw", lambda: FlightSoftware.from_inputs(self.inputs))
        self.p_cmd = self.output("fsw/command")
        self.p_events = self.output("fsw/events")
        self.p_phase = self.output("fsw/phase")
        self.p_nav = self.output("fsw/nav")
        self.p_odom = self.output("fsw/odom")
        self.s_status = self.input("sim/status", self._on_status)
        self.imu: dict[int, ImuSample] = {}
        self.radar: dict[int, RadarOut] = {}
        self.disc: dict[int, DiscreteSample] = {}
        self.last_cmd: Command | None = None
        self.done = False
        self.cycles = 0
        self.own_clock = bool(self.params["own_clock"])
        self.period = float(self.params["cycle"]) / float(self.params["rate"])
        self.phase = float(self.params["frame_phase"])
        if self.warm_store and not self.own_clock:
            raise ValueError("warm_store: a flight computer on its own clock only (own_clock)")
        if self.own_clock and (self.fault_bus or not self.period > 0 or not 0 <= self.phase < 1):
            raise ValueError(
                f"own_clock: needs a positive cycle/rate ({self.period:g} s), frame_phase in "
                f"[0, 1) ({self.phase:g}) and no fault_bus"
            )
        self.frames = {"frames": 0, "frames_without_new_imu": 0, "frames_skipped": 0}
        self._newest_imu: tuple[int, float] | None = None  # (cycle, t) of the newest received
        self._imu_wall = 0.0  # monotonic time the newest IMU sample arrived

    def _warm_core(self) -> FlightSoftware:
        """The core from its warm-restart record (CheckpointError naming what is wrong)."""
        fsw, head = read_warm(Path(self.warm_store), "fsw")
        if int(head.get("seed", -1)) != self.seed:
            raise CheckpointError(
                f"warm record {self.warm_store}: of seed {head.get('seed')}, not {self.seed}"
            )
        fsw.warm_restarted()
        self.get_logger().info(
            f"warm restart from {self.warm_store}: cycle {head['cycle']} (t {head['t']:.3f} s)"
        )
        return fsw

    def _on_status(self, s: Status) -> None:
        if s.state in (Status.FINISHED, Status.FAILED):
            self.done = True

    def _on_imu(self, m: ImuSample) -> None:
        self.imu[int(m.cycle)] = m
        self._try(int(m.cycle))

    def _on_radar(self, m: RadarOut) -> None:
        self.radar[int(m.cycle)] = m
        self._try(int(m.cycle))

    def _on_disc(self, m: DiscreteSample) -> None:
        self.disc[int(m.cycle)] = m
        self._try(int(m.cycle))

    def _try(self, k: int) -> None:
        if k not in self.imu or k not in self.radar or k not in self.disc:
            return
        older = sorted(c for c in {*self.imu, *self.radar, *self.disc} if c < k)
        for c in [*older, k]:
            self._run_cycle(c)

    def _on_bus(self, stream: str):
        topic = by_name(FAULT_BUS[stream])

        def cb(data: bytes) -> None:
            self.bus_held[stream].append(convert.decode_framed(topic.type, data))
            self.received[stream] += 1
            self._try_frames()

        return cb

    def _on_frame(self, ev: Event) -> None:
        self.ticks.append((int(ev.cycle), float(ev.t), json.loads(ev.reason)))
        self._try_frames()

    def _try_frames(self) -> None:
        while self.ticks and all(self.received[s] >= n for s, n in self.ticks[0][2].items()):
            k, t, counts = self.ticks.pop(0)
            for s in FAULT_BUS:  # exactly the messages delivered up to this tick
                n = int(counts.get(s, self.taken[s])) - self.taken[s]
                for msg, frame in self.bus_held[s][:n]:
                    self.fsw.receive(s, msg, frame)
                del self.bus_held[s][:n]
                self.taken[s] += max(n, 0)
            self._run_cycle(k, lambda k=k, t=t: self.fsw.frame(k, t), t)

    def _run_cycle(self, k: int, run=None, t_frame: float | None = None) -> None:
        if run is None:
            imu, radar, disc = (
                self.imu.pop(k, None),
                self.radar.pop(k, None),
                self.disc.pop(k, None),
            )
            given = (imu, radar, disc)
            run = lambda: self.fsw.step(imu, radar, disc)  # noqa: E731
        else:
            given = ()
        c0 = time.perf_counter()
        try:
            out = run()
            self.compute.add(time.perf_counter() - c0)
        except Exception as exc:  # noqa: BLE001 - the node keeps running, and says why
            t = t_frame if t_frame is not None else next(x.t for x in given if x is not None)
            self.get_logger().error(f"flight software exception in cycle {k}: {exc!r}")
            prev = self.last_cmd
            cmd = (
                Command(k, t, [], prev.radar_power, list(prev.rcs_on_time), list(prev.engine_duty))
                if prev is not None
                else Command(k, t)
            )
            reason = f"{type(exc).__name__}: {exc}; holding the previous command without pyros"
            out = FswOutput(cmd, [Event(fault("fsw_exception"), Source.FSW, k, t, reason)], None)
        self.last_cmd = out.command
        self.set_sim_time(out.command.t)  # on sim time, its clock is that of the cycle
        # The cycle's phase change and events (rare) before its command: the sim's events
        # that the command causes (a pyro fired) then come after them, on the wire and in
        # the bag, as in process (published after the command, a sim event of the same
        # cycle and time was recorded before the flight software's own in one nominal on
        # the bench). Then the command: in lock-step the sim waits for nothing else, so the
        # navigation solution and its odometry, every cycle, are encoded and published
        # while the vehicle moves on, not before it may.
        if out.phase is not None:
            self.p_phase.publish(out.phase)
            self.get_logger().info(f"phase {out.phase.phase} at cycle {k}")
        for ev in out.events:
            self.p_events.publish(ev)
        self.p_cmd.publish(out.command)
        if out.nav is not None:
            self.p_nav.publish(out.nav)
            if odometry.due(out.nav.cycle):
                self.p_odom.publish(odometry.odometry(out.nav), out.nav.t)
        if self.warm_store:
            meta = {"cycle": k, "t": out.command.t, "seed": self.seed}
            write_warm(Path(self.warm_store), "fsw", self.fsw, meta)
        self.cycles += 1
        if self.p_diag is not None and self.cycles % 20 == 0:
            self._publish_timing(out.command.t)

    def _on_own(self, kind: str):
        def cb(m) -> None:
            self.fsw.receive(kind, m)
            if kind == "imu" and (self._newest_imu is None or m.cycle > self._newest_imu[0]):
                self._newest_imu = (int(m.cycle), float(m.t))
                self._imu_wall = time.monotonic()

        return cb

    def _run_own_clock(self) -> None:
        """Frames on this node's own wall-clock timer (module doc)."""
        used = None  # the newest IMU cycle a frame has used
        last: tuple[int, float] | None = None  # the last frame's (k, t)
        last_wall = 0.0
        dt = float(self.params["cycle"])
        while not self.done:
            new = self._newest_imu
            fresh = new is not None and (used is None or new[0] > used)
            if new is None:
                self.spin_once(timeout_sec=0.05)
                continue
            due = self._imu_wall + self.phase * self.period if fresh else last_wall + self.period
            now = time.monotonic()
            if now < due:
                self.spin_once(timeout_sec=min(0.002, due - now))
                continue
            behind = int((now - due) // self.period)  # whole frames missed: not made up
            self.frames["frames_skipped"] += behind
            if fresh:
                k, t = new
                used = k
            else:  # no new IMU sample for a period: the next cycle, from what it holds
                k, t = last[0] + 1, last[1] + dt
                self.frames["frames_without_new_imu"] += 1
            self._run_cycle(k, lambda k=k, t=t: self.fsw.frame(k, t), t)
            self.frames["frames"] += 1
            last, last_wall = (k, t), max(due, now - self.period)

    def _publish_timing(self, t: float) -> None:
        vals = {"cycles": self.cycles, **self.compute.summary("compute")}
        if self.own_clock:
            vals.update(self.frames, frame_period_ms=self.period * 1e3)
        self.p_diag.publish(timing.diagnostics("fsw_node", t, vals, timing.OK, "running"))

    def run(self) -> int:
        n = int(self.params["min_subscribers"])
        rec = max(0, n - 1)  # the topics only the recorder reads: none without one (n = 1)
        self.wait_for_peers(
            {
                "fsw/command": (self.p_cmd, n),
                "fsw/events": (self.p_events, rec),
                "fsw/phase": (self.p_phase, rec),
                "fsw/nav": (self.p_nav, rec),
                "fsw/odom": (self.p_odom, rec),
                **({"/diagnostics": (self.p_diag, rec)} if self.p_diag is not None else {}),
            },
            what="sim_node and the recorder",
        )
        if self.fault_bus:
            self.s_bus = [self.input_raw(FAULT_BUS[s], self._on_bus(s)) for s in FAULT_BUS]
            self.s_frame = self.input("fault/frame", self._on_frame)
            self.get_logger().info("running behind fault_node: one cycle per fault/frame tick")
        elif self.own_clock:
            self.s_imu = self.input("imu/increment", self._on_own("imu"))
            self.s_radar = self.input("radar/measurement", self._on_own("radar"))
            self.s_disc = self.input("sensors/discrete", self._on_own("discrete"))
            self.get_logger().info(
                f"running on its own clock: a frame every {self.period * 1e3:g} ms of wall time"
            )
        else:
            self.s_imu = self.input("imu/increment", self._on_imu)
            self.s_radar = self.input("radar/measurement", self._on_radar)
            self.s_disc = self.input("sensors/discrete", self._on_disc)
            self.get_logger().info("running: one flight-software cycle per complete input set")
        if self.own_clock:
            self._run_own_clock()
        while not self.done:
            self.spin_once(timeout_sec=0.1)
        if self.p_diag is not None and self.last_cmd is not None:
            self._publish_timing(self.last_cmd.t)
        self.get_logger().info(f"sim finished: {self.cycles} cycles flown")
        return 0


def main(args=None) -> int:
    return run_node(FswNode, args=args)


if __name__ == "__main__":
    import sys

    sys.exit(main())
