"""The replay player node: publishes a bag's per-cycle inputs with flow control.

    python -m edl_ros.player --bag BAG [--window W] [--timeout S] [--result FILE]
        --ros-args -r __ns:=/edl

Per cycle, in order: /clock, imu/increment, radar/measurement, sensors/discrete, each as
the recorded CDR bytes (bit-exact). A bag of a run with a fault plan is replayed as the
flight software read it behind the injector (edl_ros.cycles.load_bus_inputs; fsw_node with
`fault_bus`): per frame, /clock, the faulted inputs delivered since the last frame on
fault/*, then the frame tick on fault/frame. Cycle k goes out only once the command of a cycle
>= k - W has come back on fsw/command (W = 1: strict lock-step); a cycle whose command
never comes (e.g. a crafted missing IMU sample the node skips) does not block, since any
later command counts. With `--recorder-lag L`, it also waits for the recorder (run with
`--progress-of` the node: edl_ros.recorder) to have taken all but L of the commands back
so far, on the slowest of the streams the node publishes every cycle: the player runs as
fast as the node answers, and a recorder starved for a few seconds would otherwise fall
more than the writers' history (keep_last 1000) behind, and the node's reliable writers
would drop what it had not yet taken.
After the last cycle it waits for the commands to come back (or for `timeout` s without
progress), and for the recorder, if it waits on one, to have taken them all (as sim_node
does at the end: sim_node.node), publishes sim/status FINISHED (transient local: the node
exits on it) and writes a JSON result. Started and watched by edl_bench.replay
(through edl_bench.harness).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from rclpy.utilities import remove_ros_args

from edl_core.contract import Command, Status
from edl_ros import convert
from edl_ros.cycles import BUS, FRAME, decode, has_bus, load_bus_inputs, load_inputs
from edl_ros.node import EdlNode, run_node, wait_for_progress

# Subscribers each input stream must have before the first cycle: the node (the replay's
# recorder records only the node's outputs; the inputs are in the bag already).
READERS = 1
# Idle time [s] after the last cycle before the commands still missing are given up.
END_IDLE = 3.0


class Player(EdlNode):
    def __init__(self, args: argparse.Namespace):
        super().__init__("player")
        self.args = args
        self.bus = has_bus(args.bag)
        self.inputs = load_bus_inputs(args.bag) if self.bus else load_inputs(args.bag)
        topics = {**BUS, "frame": FRAME} if self.bus else {
            "imu": "imu/increment", "radar": "radar/measurement", "discrete": "sensors/discrete"
        }  # fmt: skip
        self.pubs = {"clock": self.output("/clock")}
        self.pubs.update({k: self.output(t) for k, t in topics.items()})
        self.p_status = self.output("sim/status")
        self.last_cmd = -1
        self.n_cmd = 0
        self.t_progress = time.monotonic()
        self.s_cmd = self.input("fsw/command", self._on_cmd)
        self.recorded = 0
        self.s_rec = self.recorder_progress(self._on_rec) if args.recorder_lag else None

    def _on_rec(self, n: int) -> None:
        self.recorded = max(self.recorded, n)
        self.t_progress = time.monotonic()

    def _on_cmd(self, cmd: Command) -> None:
        self.n_cmd += 1
        self.last_cmd = max(self.last_cmd, int(cmd.cycle))
        self.t_progress = time.monotonic()

    def _wait(self, cycle: int, timeout: float) -> bool:
        """Spin until a command of a cycle >= `cycle` is back (and the recorder, if it is
        waited on, is close enough behind); False on a stall."""
        lag = self.args.recorder_lag
        while self.last_cmd < cycle or (lag and self.recorded < self.n_cmd - lag):
            if time.monotonic() - self.t_progress > timeout:
                return False
            self.spin_once(timeout_sec=0.01)
        return True

    def _wait_recorder(self, timeout: float) -> None:
        """Spin until the recorder has taken every command's cycle on the node's slowest
        stream, or `timeout` s pass without its progress (sim_node.node: why at the end)."""
        wait_for_progress(
            lambda: self.recorded, self.n_cmd, timeout, lambda: self.spin_once(timeout_sec=0.01)
        )

    def run(self) -> int:
        self.wait_for_peers(
            {
                **{k: (p, READERS) for k, p in self.pubs.items() if k != "clock"},
                "clock": (self.pubs["clock"], 1),
            },
            {"fsw/command": (self.s_cmd, 1)}
            | ({} if self.s_rec is None else {"recorder/progress": (self.s_rec, 1)}),
            what="the node under replay",
        )
        t0 = time.perf_counter()
        fed, stalled = 0, False
        for ci in self.inputs:
            if not self._wait(ci.cycle - self.args.window, self.args.timeout):
                stalled = True
                break
            if ci.clock is not None:
                self.pubs["clock"].publish_raw(ci.clock)
            for kind in ("imu", "radar", "discrete"):
                for data in self._data(ci, kind):
                    self.pubs[kind].publish_raw(data)
            if self.bus:
                self.pubs["frame"].publish_raw(ci.tick)
            fed += 1
            self.spin_once(timeout_sec=0.0)
        last = self.inputs[fed - 1].cycle if fed else -1
        self.t_progress = time.monotonic()
        complete = not stalled and self._wait(last, END_IDLE)
        if self.s_rec is not None and not stalled:
            self._wait_recorder(self.args.timeout)
        self.p_status.publish(self._status(fed, stalled))
        end = time.monotonic() + 1.0
        while time.monotonic() < end:
            self.spin_once(timeout_sec=0.05)
        res = {
            "cycles_fed": fed,
            "cycles_in_bag": len(self.inputs),
            "commands": self.n_cmd,
            "last_command_cycle": self.last_cmd,
            "complete": bool(complete),
            "stalled": stalled,
            "feed_wall_time_s": time.perf_counter() - t0,
        }
        if self.args.result:
            Path(self.args.result).write_text(json.dumps(res))
        if stalled:
            print(
                f"player: no command back for {self.args.timeout} s after cycle {self.last_cmd}"
                + (
                    f" (the recorder has taken {self.recorded} of {self.n_cmd})"
                    if self.recorded < self.n_cmd - (self.args.recorder_lag or self.n_cmd)
                    else ""
                ),
                file=sys.stderr,
                flush=True,
            )
            return 3
        return 0

    def _data(self, ci, kind: str) -> list[bytes]:
        if self.bus:
            return ci.data.get(kind, [])
        return [] if ci.data.get(kind) is None else [ci.data[kind]]

    def _status(self, fed: int, stalled: bool) -> Status:
        state = Status.FAILED if stalled else Status.FINISHED
        detail = "replay stalled" if stalled else "replay input ended"
        if not fed:
            return Status(state, 0, 0.0, 0.0, detail)
        ci = self.inputs[fed - 1]
        if self.bus:
            tick = convert.decode("edl_msgs/msg/EdlEvent", ci.tick)
            return Status(state, ci.cycle, float(tick.t), 0.0, detail)
        first = next(x for x in decode(ci) if x is not None)
        return Status(state, ci.cycle, float(first.t), 0.0, detail)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv if argv is None else argv)
    ap = argparse.ArgumentParser(prog="edl_ros.player")
    ap.add_argument("--bag", required=True)
    ap.add_argument("--window", type=int, default=50)
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--result", default=None)
    ap.add_argument("--recorder-lag", type=int, default=0, help="0: do not wait on a recorder")
    args = ap.parse_args(remove_ros_args(argv)[1:])
    if not 1 <= args.window < 1000:
        ap.error("--window must be 1..999 (below the topics' keep_last depth of 1000)")
    if args.recorder_lag and not 1 <= args.window + args.recorder_lag < 1000:
        ap.error("--window plus --recorder-lag must stay below the keep_last depth of 1000")
    return run_node(lambda: Player(args), args=argv)


if __name__ == "__main__":
    sys.exit(main())
