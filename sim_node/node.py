"""sim_node: rclpy adapter of the truth core. Owns /clock; runs the lock-step.

Cycle k: publish /clock, truth/state, imu/increment, sensors/discrete, /tf and viz/markers
of k (/tf_static once, before the first cycle; sim_node.views); wait for
fsw/command stamped k; apply it (pyros), publish the resulting sim/events; integrate to
k + 1. At the end it publishes sim/status FINISHED (transient-local) and exits 0; if no
command for the cycle arrives within `stall_timeout` it publishes FAILED naming the topic
and exits 3. With a scripted timeline (`files.timeline`) the truth commands itself and
waits for no flight software.

Before cycle 0 it waits until each stream has `min_subscribers` readers (the recorder and
the node that consumes it) and /clock the recorder's, so a recorder started before or
after the nodes gets every message from the first cycle on. The nodes of the loop do not
read /clock: on use_sim_time each sets its ROS clock from the cycle it works on
(edl_ros.node, clock_from_cycles); this one to the time of each cycle it publishes.
In lock-step with `recorder_lag` L > 0 (the launcher's runs: edl_bench.launcher), it also
holds cycle k back until the recorder has taken all but L of the cycles published so far,
on the slowest of the streams published every cycle (it reports that count on
recorder/progress: edl_ros.recorder, which says why the slowest): a lock-step
runs as fast as its nodes answer, and a recorder starved for seconds on a loaded machine
would otherwise fall more than the streams' writer history (keep_last 1000) behind, and the
reliable writers would drop what it had not yet taken. After the last cycle it waits until
the recorder has taken every cycle of every such stream (up to stall_timeout without
progress) before it publishes FINISHED and the nodes exit: a stream held back by a message
the transport dropped is repaired only at its writer's next heartbeat (up to 3 s), and a
run that ended first lost its last cycles (every radar measurement from cycle 1172 of the
drop's 1540, with the recorder stopped twelve times for 1.5 s).

Real time (`pacing: realtime`, `rate` R): cycle k starts at wall time t0 + k dt / R; the
sim publishes it, gives the flight software until the next cycle's start for command k,
and then applies the newest command it holds (the pyros of any command it never applied
included): a command that came late acts one cycle or more late, as on a real rig. It
counts late commands (deadline misses; `deadline_policy`: count, warn (log each) or fail
(the run fails at the first)), overruns (a cycle that started more than half a cycle
behind its wall time: the schedule is then re-based on it, so the lost time is not made up
by sprinting through cycles the flight software gets no time in), missing commands (a cycle
with no new command at all: the last one holds), the
cycle period and its jitter, and the sensor-to-command latency, and publishes them on
/diagnostics (diagnostic_msgs/DiagnosticArray) every second and at the end.

Parameters: the truth core's inputs (sim_node.inputs: files.<role>, cycle, max_time,
substeps_*, locate_taut, parachute_model), the common ones (edl_ros.node), stall_timeout
[s], result_file (JSON with the finish reason, timing and, in lock-step, the
truth/state messages published, the cycles held for the recorder, with the time
held, and each topic's readers at cycle 0 in the DDS graph, for the launcher), command_topic
(fsw/command, or fault/command behind fault_node in a run with a fault plan),
recorder_lag (lock-step: cycles the recorder may be behind; 0: no wait).
"""

from __future__ import annotations

import json
import time
from dataclasses import replace

from edl_core.contract import Command, Status
from edl_ros import convert, timing
from edl_ros.node import EdlNode, run_node, wait_for_progress
from edl_ros.topics import TOPICS
from sim_node.core import TruthSim
from sim_node.inputs import TruthInputs
from sim_node.scripted import load_commander
from sim_node.views import SceneViews

_OPTIONS = {
    "cycle": (0.05, "[s] lock-step cycle length"),
    "max_time": (1400.0, "[s] sim time at which the run ends if nothing ends it before"),
    "substeps_parachute": (50, "RK4 steps per cycle while lines join bodies"),
    "substeps_free": (10, "RK4 steps per cycle with no lines"),
    "locate_taut": (True, "split an RK4 step where a line goes taut"),
    "parachute_model": ("multibody", "multibody (parachute body on its lines) or wrist"),
    "substeps_vacuum": (0, "RK4 steps per cycle out of the atmosphere (0: substeps_free)"),
    "vacuum_dynamic_pressure": (0.0, "[Pa] out of the atmosphere below this (every body)"),
    "substeps_fine": (0, "RK4 steps per cycle in the fine windows (0: none)"),
    "fine_windows": ([0.0, 0.0, 0.0], "[s] fine windows after line stretch, slack, separation"),
}


class SimNode(EdlNode):
    clock_from_cycles = True
    inputs_class = TruthInputs

    def __init__(self):
        super().__init__(
            "sim_node",
            {
                "stall_timeout": (10.0, "[s] without the cycle's fsw/command: the run failed"),
                "result_file": ("", "JSON result for the launcher, or empty"),
                "command_topic": ("fsw/command", "commands in: fsw/command, or fault/command"),
                "pacing": ("lockstep", "lockstep (wait for each command) or realtime"),
                "rate": (1.0, "realtime: sim seconds per wall-clock second"),
                "deadline_policy": ("count", "realtime, a late command: count, warn or fail"),
                "recorder_lag": (0, "lockstep: cycles the recorder may lag; 0: any"),
            },
        )
        self.stall_timeout = float(self.params["stall_timeout"])
        self.sim: TruthSim = self.core("sim", lambda: TruthSim.from_inputs(self.inputs, self.seed))
        self.script = None
        if "timeline" in self.inputs.files:
            self.script = self.core(
                "script", lambda: load_commander(self.inputs.files["timeline"], self.sim.vehicle)
            )
        self.p_clock = self.output("/clock")
        self.p_truth = self.output("truth/state")
        self.p_imu = self.output("imu/increment")
        self.p_disc = self.output("sensors/discrete")
        self.p_events = self.output("sim/events")
        self.p_touchdown = self.output("sim/touchdown")
        self.p_status = self.output("sim/status")
        self.p_tf = self.output("/tf")
        self.p_tf_static = self.output("/tf_static")
        self.p_markers = self.output("viz/markers")
        self.views: SceneViews = self.build(
            lambda: SceneViews.from_files(
                self.sim.env, self.sim.vehicle, self.inputs.files.get("radar")
            )
        )
        self.commands: dict[int, Command] = {}
        self.command_topic = str(self.params["command_topic"])
        self.s_cmd = None if self.script else self.input(self.command_topic, self._on_cmd)
        self.pacing = str(self.params["pacing"])
        self.rate = float(self.params["rate"])
        self.policy = str(self.params["deadline_policy"])
        if self.pacing not in ("lockstep", "realtime") or self.rate <= 0.0:
            raise ValueError(f"pacing {self.pacing!r} at rate {self.rate:g}: lockstep or realtime")
        if self.policy not in ("count", "warn", "fail"):
            raise ValueError(f"deadline_policy {self.policy!r}: count, warn or fail")
        self.p_diag = self.output("/diagnostics") if self.pacing == "realtime" else None
        self.recorder_lag = int(self.params["recorder_lag"]) if self.pacing == "lockstep" else 0
        if not 0 <= self.recorder_lag < 1000:
            raise ValueError(f"recorder_lag {self.recorder_lag}: 0..999 (writers keep 1000)")
        self.n_published = self.recorded = 0
        self.recorder_holds, self.recorder_wait_s = 0, 0.0  # cycles held for it, and how long
        self.recorder_end_wait_s = 0.0  # after the last cycle, for its last messages
        self.s_rec = self.recorder_progress(self._on_rec) if self.recorder_lag else None
        self.result = {"finish_reason": "interrupted"}
        rig = getattr(self, "checkpoint_manifest", {}).get("rig", {})
        self._touchdown_sent = bool(rig.get("touchdown_sent", False))

    def _option_defaults(self):
        return dict(_OPTIONS)

    def _on_cmd(self, cmd: Command) -> None:
        self.commands[int(cmd.cycle)] = cmd

    def _on_rec(self, n: int) -> None:
        self.recorded = max(self.recorded, n)

    def _wait_recorder(self, lag: int | None = None) -> bool:
        """Spin until the recorder is at most `lag` (recorder_lag) cycles behind on its
        slowest stream; False if it makes no progress within stall_timeout. A wait within
        the run counts in recorder_holds and recorder_wait_s, the one at the end (lag 0)
        in recorder_end_wait_s."""
        end = lag == 0
        lag = self.recorder_lag if lag is None else lag
        if self.recorded >= self.n_published - lag:
            return True
        t0 = time.monotonic()
        self.recorder_holds += not end
        try:
            return wait_for_progress(
                lambda: self.recorded,
                self.n_published - lag,
                self.stall_timeout,
                lambda: self.spin_once(timeout_sec=0.01),
            )
        finally:
            if end:
                self.recorder_end_wait_s += time.monotonic() - t0
            else:
                self.recorder_wait_s += time.monotonic() - t0

    def _status(self, state: int, detail: str) -> None:
        s = self.sim
        self.p_status.publish(Status(state, s.cycle, s.t, s.dt, detail))

    def _publish_cycle(self) -> None:
        s = self.sim
        self.set_sim_time(s.t)
        self.p_clock.publish_raw(convert.clock(self.epoch, s.t))
        truth = s.truth()
        self.p_truth.publish(truth)
        self.n_published += 1
        self.p_imu.publish(s.imu())
        self.p_disc.publish(s.discrete())
        stamp = convert.stamp_ns(self.epoch, s.t)
        self.p_tf.publish(self.views.frames(truth, stamp))
        self.p_markers.publish(self.views.markers(truth, stamp, s.train.lines))
        self._publish_events()

    def _publish_events(self) -> None:
        for ev in self.sim.take_events():
            self.p_events.publish(ev)
        if self.sim.touchdown is not None and not self._touchdown_sent:
            self.p_touchdown.publish(self.sim.touchdown)
            self._touchdown_sent = True

    def _wait_command(self, k: int) -> Command | None:
        deadline = time.monotonic() + self.stall_timeout
        while k not in self.commands:
            if time.monotonic() > deadline:
                return None
            self.spin_once(timeout_sec=0.05)
        return self.commands.pop(k)

    def _stalled(self, why: str) -> int:
        """The lock-step cannot go on: log it, publish FAILED naming why, exit code 3."""
        self.get_logger().error(why)
        self._status(Status.FAILED, why)
        self.result = {"finish_reason": "stalled", "detail": why}
        self._linger()
        return 3

    def clock_readers(self, n: int) -> int:
        """Readers /clock waits for: the n - 1 that are not nodes of the loop (the
        recorder; fault_node in a run with a fault plan). The nodes of the loop, this one
        included, do not read /clock: each sets its sim clock from its cycles
        (edl_ros.node, clock_from_cycles)."""
        return max(0, n - 1)

    def run(self) -> int:
        n = int(self.params["min_subscribers"])
        subs = {} if self.script else {self.command_topic: (self.s_cmd, 1)}
        if self.s_rec is not None:
            subs["recorder/progress"] = (self.s_rec, 1)
        rec = max(0, n - 1)  # the topics only the recorder reads: none without one (n = 1)
        n_fsw = rec if self.script else n  # no flight software reads them
        diag = {"/diagnostics": (self.p_diag, rec)} if self.p_diag is not None else {}
        self.wait_for_peers(
            {
                **diag,
                "truth/state": (self.p_truth, n),
                "imu/increment": (self.p_imu, n_fsw),
                "sensors/discrete": (self.p_disc, n_fsw),
                "/clock": (self.p_clock, self.clock_readers(n)),
                "/tf": (self.p_tf, rec),
                "/tf_static": (self.p_tf_static, rec),
                "viz/markers": (self.p_markers, rec),
            },
            subs,
            what="recorder, radar_node and fsw_node" if not self.script else "recorder, radar",
        )
        # the readers of every topic at cycle 0, from the DDS graph (in the result: the
        # launcher's callers count a cycle's deliveries with them: edl benchmark bench)
        self.readers = {t.full: self.count_subscribers(t.full) for t in TOPICS}
        self.get_logger().info(
            "readers at cycle 0: " + ", ".join(f"{k} {n}" for k, n in self.readers.items() if n)
        )
        sim = self.sim
        self.p_tf_static.publish(self.views.static(convert.stamp_ns(self.epoch, sim.t)))
        self._status(Status.RUNNING, "lock-step running")
        self.get_logger().info(
            f"running: {sim.n_max_cycles} cycles at most of {sim.dt:g} s"
            + (" (scripted timeline)" if self.script else " (lock-step with fsw_node)")
            + (f", paced in real time x{self.rate:g}" if self.pacing == "realtime" else "")
        )
        self.t_start = sim.t
        t0 = time.perf_counter()
        if self.pacing == "realtime":
            return self._run_realtime(t0)
        while True:
            self._publish_cycle()
            if self.recorder_lag and not self._wait_recorder():
                return self._stalled(
                    f"lock-step stalled: the recorder made no progress for "
                    f"{self.stall_timeout:.1f} s while {self.n_published - self.recorded} "
                    f"cycles behind on its slowest stream (allowed: {self.recorder_lag})"
                )
            if self.script is not None:
                mach, agl = sim.probe()
                cmd = self.script.command_at(sim.cycle, sim.t, mach, agl)
                self.spin_once(timeout_sec=0.0)
            else:
                cmd = self._wait_command(sim.cycle)
            if cmd is None:
                return self._stalled(
                    f"lock-step stalled: no {self.command_topic} for cycle {sim.cycle} within "
                    f"{self.stall_timeout:.1f} s (fsw_node or radar_node not answering)"
                )
            if sim.finished:
                break
            sim.apply(cmd)
            self._publish_events()
            sim.advance()
            for old in [c for c in self.commands if c < sim.cycle]:
                del self.commands[old]
        wall = time.perf_counter() - t0
        if self.recorder_lag and not self._wait_recorder(0):
            self.get_logger().warning(
                f"the recorder has {self.recorded} of {self.n_published} cycles on its slowest "
                f"stream after {self.stall_timeout:.1f} s without progress; finishing"
            )
        self._status(Status.FINISHED, sim.finish_reason)
        self.result = {
            "finish_reason": sim.finish_reason,
            "cycles": sim.cycle,
            "published": self.n_published,
            "recorder_holds": self.recorder_holds,
            "recorder_wait_s": self.recorder_wait_s,
            "recorder_end_wait_s": self.recorder_end_wait_s,
            "sim_time_s": sim.t,
            "sim_start_s": self.t_start,
            "wall_time_s": wall,
            "readers": self.readers,
        }
        self.get_logger().info(
            f"{sim.finish_reason}: {sim.t:.2f} s of sim time in {wall:.2f} s "
            f"({sim.t / wall if wall > 0 else 0:.1f}x real time)"
        )
        self._linger()
        return 0

    def _run_realtime(self, t0: float) -> int:
        """The cycles paced on the wall clock (module doc)."""
        sim, period = self.sim, self.sim.dt / self.rate
        k0, start = sim.cycle, time.monotonic()
        stats = {n: timing.Stats() for n in ("period", "jitter", "latency")}
        counts = {"late_commands": 0, "overruns": 0, "missing_commands": 0}
        applied = -1
        last_start = None
        while True:
            due = start + (sim.cycle - k0) * period
            now = time.monotonic()
            if now > due + 0.5 * period:  # behind the wall clock: count it and re-base (a
                counts["overruns"] += 1  # rig that sprinted to catch up would starve the FSW)
                start += now - due
                due = now
            if last_start is not None:
                stats["period"].add(now - last_start)
                stats["jitter"].add(now - due)
            last_start = now
            t_pub = time.monotonic()
            self._publish_cycle()
            k = sim.cycle
            deadline = due + period
            got = None
            while time.monotonic() < deadline:
                if got is None and k in self.commands:
                    got = time.monotonic()
                    stats["latency"].add(got - t_pub)
                self.spin_once(timeout_sec=max(0.0, min(0.002, deadline - time.monotonic())))
            if got is None and k not in self.commands:
                counts["late_commands"] += 1
                if self.policy == "warn":
                    self.get_logger().warning(f"command of cycle {k} late (deadline missed)")
                elif self.policy == "fail":
                    why = f"deadline missed: no {self.command_topic} for cycle {k} in {period:g} s"
                    self.get_logger().error(why)
                    self._status(Status.FAILED, why)
                    self.result = {"finish_reason": "deadline", "detail": why}
                    self._publish_timing(stats, counts)
                    self._linger()
                    return 3
            cmd = self._newest_command(applied, k)
            if cmd is None:
                counts["missing_commands"] += 1
            if (k - k0) % max(1, round(1.0 / sim.dt)) == 0:
                self._publish_timing(stats, counts)
            if sim.finished:
                break
            if cmd is not None:
                applied = int(cmd.cycle)
                sim.apply(cmd)
            self._publish_events()
            sim.advance()
        wall = time.perf_counter() - t0
        self._publish_timing(stats, counts)
        self._status(Status.FINISHED, sim.finish_reason)
        self.result = {
            "finish_reason": sim.finish_reason,
            "cycles": sim.cycle,
            "sim_time_s": sim.t,
            "sim_start_s": self.t_start,
            "wall_time_s": wall,
            "readers": self.readers,
            **counts,
        }
        self.get_logger().info(
            f"{sim.finish_reason} (real time x{self.rate:g}): {sim.t:.2f} s of sim time in "
            f"{wall:.2f} s; {counts}"
        )
        self._linger()
        return 0

    def _newest_command(self, applied: int, k: int) -> Command | None:
        """The newest command of a cycle after `applied` and up to k, carrying the pyros of
        the older ones it replaces (none is lost); None if none came."""
        new = sorted(c for c in self.commands if applied < c <= k)
        if not new:
            return None
        cmds = [self.commands.pop(c) for c in new]
        for c in [c for c in self.commands if c <= k]:  # older than one applied: too late
            del self.commands[c]
        pyro = [p for c in cmds for p in c.pyro]
        return replace(cmds[-1], pyro=list(dict.fromkeys(pyro)))

    def _publish_timing(self, stats: dict, counts: dict) -> None:
        period = self.sim.dt / self.rate
        vals = {"rate": self.rate, "cycle_budget_ms": period * 1e3, "cycles": self.sim.cycle}
        vals.update(stats["period"].summary("period"))
        vals.update(stats["jitter"].summary("jitter"))
        vals.update(stats["latency"].summary("sensor_to_command"))
        vals.update(counts)
        level = timing.WARN if counts["late_commands"] or counts["overruns"] else timing.OK
        msg = "on time" if level == timing.OK else "deadlines missed or cycles overran"
        self.p_diag.publish(timing.diagnostics("sim_node", self.sim.t, vals, level, msg))

    def _linger(self, seconds: float = 0.5) -> None:
        """Keep serving the latched status for late readers before exiting."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.spin_once(timeout_sec=0.05)

    def on_exit(self) -> None:
        path = self.params["result_file"]
        if path:
            with open(path, "w") as f:
                json.dump(self.result, f)


def main(args=None) -> int:
    return run_node(SimNode, args=args)


if __name__ == "__main__":
    import sys

    sys.exit(main())
