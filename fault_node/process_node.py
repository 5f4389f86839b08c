"""The process-fault watcher: the part of the fault-insertion unit that pulls a box's
power, for a fault plan of process faults (fault_node.plan: `process_kill`) flown on the
bench in real time.

It follows the sim's cycles on imu/increment (cycle and time of each; it reads nothing
else of them) and the events on fsw/events and sim/events, evaluates the plan's triggers
with the injector's own rules (fault_node.injector: the same onsets as any other fault),
and at each fault's onset and end publishes its record on fault/records (latched,
recorded) and appends a request line (JSON: fault, node, state on|off, cycle, t) to
`request_file`. The bench's harness, which owns the processes, acts on each line: on, it
kills the node's process (SIGKILL); off, it starts the node again with its parameters
(edl_bench.launcher). A fault without a duration kills the node for the rest of the run.

Only in real time: in lock-step sim_node waits for each cycle's command and fsw_node for
each cycle's radar output, so a dead radar_node would stall the run by design (the stall
is reported), while in real time fsw_node runs on its own clock and flies on without it.
Exits when sim/status says FINISHED or FAILED. Parameters: plan_file, cycle [s],
request_file, and the common ones (edl_ros.node).
"""

from __future__ import annotations

import json

from edl_core.contract import ImuSample, Status
from edl_ros.node import EdlNode, run_node
from fault_node.injector import Injector
from fault_node.plan import load_plan


class ProcessFaultNode(EdlNode):
    def __init__(self):
        super().__init__(
            "process_faults",
            {
                "plan_file": ("", "the fault plan (YAML, fault_node.plan): process faults only"),
                "cycle": (0.05, "[s] the sim's cycle length"),
                "request_file": ("", "JSON lines for the harness: kill or restart a node"),
            },
        )
        self.plan = self.build(lambda: load_plan(self.params["plan_file"]))
        if not self.plan.process_only:
            raise ValueError(f"fault plan {self.plan.name}: not only process faults")
        self.inj = Injector(self.plan, self.seed, float(self.params["cycle"]))
        self.faults = {f.name: f for f in self.plan.faults}
        self.p_records = self.output("fault/records")
        self.done = False
        self.input("fsw/events", lambda e: self.inj.note_events([e]))
        self.input("sim/events", lambda e: self.inj.note_events([e]))
        self.input("sim/status", self._on_status)

    def _on_status(self, s: Status) -> None:
        if s.state in (Status.FINISHED, Status.FAILED):
            self.done = True

    def _on_imu(self, m: ImuSample) -> None:
        for rec in self.inj.tick(int(m.cycle), float(m.t)):
            self.p_records.publish(rec)
            body = json.loads(rec.reason)
            f = self.faults[body["fault"]]
            line = {
                "fault": f.name,
                "node": f.params["node"],
                "state": body["state"],
                "cycle": int(rec.cycle),
                "t": float(rec.t),
            }
            with open(self.params["request_file"], "a") as fh:
                fh.write(json.dumps(line) + "\n")
            what = f"{f.name}: {f.params['node']} {body['state']} at t {rec.t:.3f} s"
            self.get_logger().info(what)

    def run(self) -> int:
        self.wait_for_peers({"fault/records": (self.p_records, 1)}, what="the recorder")
        self.input("imu/increment", self._on_imu)
        self.get_logger().info(f"watching for {len(self.faults)} process fault(s)")
        while not self.done:
            self.spin_once(timeout_sec=0.1)
        return 0


def main(args=None) -> int:
    return run_node(ProcessFaultNode, args=args)


if __name__ == "__main__":
    import sys

    sys.exit(main())
