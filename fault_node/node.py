"""fault_node: rclpy adapter of the fault injector (fault_node.injector), the bench's
fault-insertion unit between the vehicle and the flight software.

In a run with a fault plan, fsw_node reads its inputs behind this node (`fault_bus`) and
sim_node its commands (`command_topic: fault/command`); radar_node waits for the radar
faults of each cycle (`fault_bus`). Per cycle k, in lock-step:

1. imu/increment, sensors/discrete (sim_node) and radar/measurement (radar_node) of k in:
   the injector's deliveries published on fault/imu/increment, fault/radar/measurement,
   fault/sensors/discrete (what the flight software gets, faulted), then fault/frame
   (cycle k, and how many messages of each stream were delivered so far: fsw_node runs
   its cycle k once it holds them all, so delivery order between topics does not matter);
2. fsw/command of k in: the command after actuator faults on fault/command (what the
   vehicle gets), then the radar faults of cycle k + 1 on fault/radar;
3. the fault records (onset and end of each fault, with its parameters) on fault/records
   (latched, recorded in the bag).

fsw/events and sim/events feed the event triggers. Exits when sim/status says FINISHED
or FAILED. Parameters: plan_file, cycle [s], and the common ones (edl_ros.node).
"""

from __future__ import annotations

import json

from edl_core.contract import Command, DiscreteSample, Event, ImuSample, RadarOut, Status
from edl_ros.node import EdlNode, run_node
from edl_ros.topics import FAULT_BUS
from fault_node.injector import SOURCE, Injector
from fault_node.plan import load_plan


class FaultNode(EdlNode):
    def __init__(self):
        super().__init__(
            "fault_node",
            {
                "plan_file": ("", "the fault plan (YAML, fault_node.plan)"),
                "cycle": (0.05, "[s] lock-step cycle length"),
            },
        )
        self.dt = float(self.params["cycle"])
        self.plan = self.build(lambda: load_plan(self.params["plan_file"]))
        self.inj = Injector(self.plan, self.seed, self.dt)
        self.p_bus = {s: self.output(FAULT_BUS[s]) for s in ("imu", "radar", "discrete")}
        self.p_frame = self.output("fault/frame")
        self.p_radar = self.output("fault/radar")
        self.p_cmd = self.output("fault/command")
        self.p_records = self.output("fault/records")
        self.s_status = self.input("sim/status", self._on_status)
        self.imu: dict[int, ImuSample] = {}
        self.radar: dict[int, RadarOut] = {}
        self.disc: dict[int, DiscreteSample] = {}
        self.cmds: dict[int, Command] = {}
        self.delivered = {s: 0 for s in self.p_bus}
        self.next_k: int | None = None  # the cycle whose inputs are awaited
        self.awaiting_command: int | None = None
        self.done = False
        # inputs from the start (the peers wait for this node's readers; what arrives
        # before this node's own wait is over is kept, and published after it)
        self.input("imu/increment", lambda m: self.imu.__setitem__(int(m.cycle), m))
        self.input("radar/measurement", lambda m: self.radar.__setitem__(int(m.cycle), m))
        self.input("sensors/discrete", lambda m: self.disc.__setitem__(int(m.cycle), m))
        self.input("fsw/command", lambda m: self.cmds.__setitem__(int(m.cycle), m))
        self.input("fsw/events", lambda e: self.inj.note_events([e]))
        self.input("sim/events", lambda e: self.inj.note_events([e]))

    def _on_status(self, s: Status) -> None:
        if s.state in (Status.FINISHED, Status.FAILED):
            self.done = True

    def _start(self) -> None:
        """On the first IMU sample: the radar faults of its cycle."""
        if self.inj.started or not self.imu:
            return
        k = min(self.imu)
        t = float(self.imu[k].t)
        self.next_k = k
        self._publish_radar(k, t, self.inj.start(k, t))

    def _publish_radar(self, k: int, t: float, active: list) -> None:
        self.p_radar.publish(Event("radar_faults", SOURCE, k, t, json.dumps(active)))
        for rec in self.inj.take_records():
            self.p_records.publish(rec)

    def _step(self) -> None:
        self._start()
        k = self.next_k
        if k is None:
            return
        if self.awaiting_command is None:
            if k not in self.imu or k not in self.radar or k not in self.disc:
                return
            imu, radar, disc = self.imu.pop(k), self.radar.pop(k), self.disc.pop(k)
            for d in self.inj.inputs(k, imu, radar, disc):
                out = self.p_bus[d.stream]
                out.publish_raw(self._encode(out, d))
                self.delivered[d.stream] += 1
            self.p_frame.publish(
                Event("frame", SOURCE, k, float(imu.t), json.dumps(self.delivered))
            )
            for rec in self.inj.take_records():
                self.p_records.publish(rec)
            self.awaiting_command = k
        if k not in self.cmds:
            return
        cmd = self.inj.command(self.cmds.pop(k))
        self.p_cmd.publish(cmd)
        for rec in self.inj.take_records():
            self.p_records.publish(rec)
        self._publish_radar(k + 1, cmd.t + self.dt, self.inj.next_radar(k + 1, cmd.t + self.dt))
        self.awaiting_command = None
        self.next_k = k + 1

    def _encode(self, out, d) -> bytes:
        from edl_ros import convert

        return convert.encode(out.topic.type, d.msg, self.epoch, frame_id=d.frame_id)

    def run(self) -> int:
        n = int(self.params["min_subscribers"])
        self.wait_for_peers(
            {
                # fsw_node and the recorder (the faulted inputs are recorded)
                **{FAULT_BUS[s]: (p, n) for s, p in self.p_bus.items()},
                "fault/frame": (self.p_frame, n),
                "fault/radar": (self.p_radar, 1),
                "fault/command": (self.p_cmd, n),
                "fault/records": (self.p_records, max(1, n - 1)),
            },
            what="fsw_node, radar_node, sim_node and the recorder",
        )
        self.get_logger().info(
            f"running: fault plan {self.plan.name} ({len(self.plan.faults)} faults)"
        )
        while not self.done:
            self.spin_once(timeout_sec=0.05)
            self._step()
        self.get_logger().info(f"sim finished; delivered {self.delivered}")
        return 0


def main(args=None) -> int:
    return run_node(FaultNode, args=args)


if __name__ == "__main__":
    import sys

    sys.exit(main())
