"""Live bridge node: every topic of the bench's table, taken raw from DDS, served to Foxglove
(edl_ros.live). The bench's `edl run --live` starts it beside the recorder.

Usage::

    python -m edl_ros.live_bridge [--port 8765] [--wait S] [--ready-file F] [--ros-args ...]

With `--wait S` it holds its ROS subscriptions (and so, through their min_subscribers, the
nodes' first cycle) until a Foxglove client subscribed, S seconds at most. It writes
`--ready-file` once subscribed, and runs until SIGINT/SIGTERM. Log times are chosen as the
recorder chooses them (edl_ros.recorder.LogClock), so the live view and the bag agree.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.utilities import remove_ros_args

from .live import DEFAULT_PORT, LiveView
from .node import msg_class, qos
from .recorder import LogClock, reader_qos, stamp_from_cdr
from .topics import TOPICS


class LiveBridge(Node):
    def __init__(self, view: LiveView):
        super().__init__("live_bridge")
        self.view = view
        self.times = LogClock()
        for t in TOPICS:
            view.add_topic(t.full, t.type, latched=t.qos.durability == "transient_local")
        self.subs = []
        self.counts: dict[str, int] = dict.fromkeys((t.full for t in TOPICS), 0)  # from DDS

    def subscribe(self) -> None:
        for t in TOPICS:
            self.subs.append(
                self.create_subscription(
                    msg_class(t.type),
                    t.name,
                    self._cb(t.full, t.type),
                    qos(reader_qos(t.qos)),  # as deep as the recorder's: no loss when behind
                    raw=True,
                )
            )
        self.get_logger().info(f"serving {len(TOPICS)} topics on {self.view.url}")

    def _cb(self, topic: str, msg_type: str):
        def cb(data: bytes) -> None:
            self.counts[topic] += 1
            if topic == "/clock":
                self.times.on_clock(stamp_from_cdr(data))
            t = self.times.log_time(topic, msg_type, data)
            self.view.log(topic, data, t if t > 0 else 1)

        return cb


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv if argv is None else argv)
    ap = argparse.ArgumentParser(prog="live_bridge", description=__doc__.split("\n")[0])
    ap.add_argument("--port", type=int, default=DEFAULT_PORT)
    ap.add_argument("--wait", type=float, default=0.0, help="s to wait for a Foxglove client")
    ap.add_argument("--ready-file", default="", help="written once the bridge is subscribed")
    args = ap.parse_args(remove_ros_args(args=argv)[1:])
    rclpy.init(args=argv)
    view = LiveView(args.port)
    node = LiveBridge(view)
    view.start()  # with every topic added (edl_ros.live.LiveView.start)
    try:
        print(f"live_bridge: Foxglove live view on {view.url}", flush=True)
        if args.wait > 0:
            print(f"live_bridge: waiting up to {args.wait:g} s for a client", flush=True)
            seen = view.wait_for_client(args.wait)
            print(f"live_bridge: {'client connected' if seen else 'no client; going on'}")
            subscribed = view.subscribed_topics()
            missing = sorted(t.full for t in TOPICS if t.full not in subscribed)
            print(f"live_bridge: the client took {len(subscribed)} channels; not {missing}")
        node.subscribe()
        if args.ready_file:
            Path(args.ready_file).write_text(view.url + "\n")
        # The global executor (not edl_ros.executors): with its own executor, of either
        # kind, the bridge served no /clock message in tests/bench/test_live_bench.py
        # while the recorder beside it recorded them all; not yet understood (it may have
        # been the channel race that LiveView.start now avoids: not tried again). The
        # bridge runs only with --live and is outside the lock-step loop.
        while rclpy.ok():
            rclpy.spin_once(node, timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        print(f"live_bridge: {view.messages} messages served", flush=True)
        print(f"live_bridge: received from DDS per topic: {node.counts}", flush=True)
        view.close()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
