"""radar_node: rclpy adapter of the landing-radar core.

Subscribes truth/state, publishes radar/measurement for every cycle (sim time). Any
failure inside the model for one message yields an invalid measurement with the reason
in `detail`; the node keeps running. Exits when sim/status says FINISHED or FAILED.

In a run with a fault plan (`fault_bus` true) it measures cycle k once it has both
truth/state of k and fault_node's radar faults of k (fault/radar: which injected faults of
the radar model are active, Radar.set_injected), so the faults act from the same cycle
as in process.

Parameters: the radar core's inputs (radar_node.inputs: files.radar, files.mars,
files.site), fault_bus, and the common ones (edl_ros.node).
"""

from __future__ import annotations

import json
import math

from edl_core.contract import Event, RadarBeamOut, RadarOut, Status, Truth
from edl_core.names import RadarMode
from edl_ros.node import EdlNode, run_node
from radar_node.core import Radar
from radar_node.inputs import RadarInputs


class RadarNode(EdlNode):
    inputs_class = RadarInputs
    clock_from_cycles = True  # on sim time, its clock is that of the truth it measures

    def __init__(self):
        super().__init__(
            "radar_node", {"fault_bus": (False, "wait for fault_node's radar faults (fault plans)")}
        )
        self.fault_bus = bool(self.params["fault_bus"])
        self.truths: dict[int, Truth] = {}
        self.fault_states: dict[int, list] = {}
        if self.fault_bus:  # before the wait: fault_node waits for this reader
            self.s_faults = self.input("fault/radar", self._on_fault_state)
        self.radar: Radar = self.core("radar", lambda: Radar.from_inputs(self.inputs, self.seed))
        self.pub = self.output("radar/measurement")
        self.done = False
        self.s_status = self.input("sim/status", self._on_status)
        self.cycles = 0

    def _on_status(self, s: Status) -> None:
        if s.state in (Status.FINISHED, Status.FAILED):
            self.done = True

    def _on_truth_faulted(self, truth: Truth) -> None:
        self.truths[int(truth.cycle)] = truth
        self._try_faulted()

    def _on_fault_state(self, ev: Event) -> None:
        self.fault_states[int(ev.cycle)] = json.loads(ev.reason)
        self._try_faulted()

    def _try_faulted(self) -> None:
        for k in sorted(self.truths):
            if k not in self.fault_states:
                return
            self.radar.set_injected(self.fault_states.pop(k))
            self._on_truth(self.truths.pop(k))

    def _on_truth(self, truth: Truth) -> None:
        self.set_sim_time(truth.t)
        try:
            out = self.radar.measure(truth)
        except Exception as exc:  # noqa: BLE001 - a bad input must not kill the radar
            self.get_logger().error(f"radar model failed on cycle {truth.cycle}: {exc}")
            beams = [RadarBeamOut(i, d.copy(), math.nan) for i, d in enumerate(self.radar.p.beams)]
            out = RadarOut(
                int(truth.cycle),
                truth.t,
                bool(truth.radar_power),
                RadarMode.LOST,
                beams,
                detail=f"radar model error: {exc}",
            )
        self.pub.publish(out)
        self.cycles += 1

    def run(self) -> int:
        n = int(self.params["min_subscribers"])
        self.wait_for_peers({"radar/measurement": (self.pub, n)}, what="recorder and fsw_node")
        if self.fault_bus:
            self.s_truth = self.input("truth/state", self._on_truth_faulted)
        else:
            self.s_truth = self.input("truth/state", self._on_truth)
        self.get_logger().info("running: measuring every truth/state cycle")
        while not self.done:
            self.spin_once(timeout_sec=0.1)
        self.get_logger().info(f"sim finished: {self.cycles} measurements published")
        return 0


def main(args=None) -> int:
    return run_node(RadarNode, args=args)


if __name__ == "__main__":
    import sys

    sys.exit(main())
