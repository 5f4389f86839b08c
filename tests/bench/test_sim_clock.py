"""The sim clock of the lock-step loop's nodes (edl_ros.node, clock_from_cycles).

On use_sim_time, rclpy's time source subscribes a node to /clock and sets its ROS clock
from each message. sim_node, radar_node and fsw_node set their clocks from the cycle they
work on instead, and do not read /clock. Checked here:
- in this process: a loop node on use_sim_time has no /clock subscription while a node
  without the flag has rclpy's (the premise that makes the first check fail if rclpy
  changed), its clock is on ROS time and set_sim_time moves it to epoch + t, a NaN leaves
  it; without use_sim_time nothing changes;
- radar_node's real process started on use_sim_time, seen over DDS from here: it answers
  its parameter services, says use_sim_time is true, and holds no /clock subscription.
The bench's runs (tests/bench) show the rest: sim_node waits for the recorder's /clock
reader alone, and the bytes of every stream are the in-process runner's."""

from __future__ import annotations

import math
import subprocess
import sys
import time
from pathlib import Path

import pytest
from _bench import call_service

from edl_bench.scenario import load_scenario

BIN = Path(sys.executable).parent


def _clock_readers(node, timeout: float = 10.0, want: set[str] | None = None) -> set[str]:
    """Names of the nodes subscribed to /clock, once the graph shows `want` (or at the
    timeout)."""
    import rclpy

    deadline = time.monotonic() + timeout
    names: set[str] = set()
    while time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
        names = {i.node_name for i in node.get_subscriptions_info_by_topic("/clock")}
        if want is not None and want <= names:
            break
    return names


def test_a_loop_node_keeps_its_own_sim_clock_and_reads_no_clock_topic(dds_domain):
    import rclpy

    from edl_ros.convert import stamp_ns
    from edl_ros.node import EdlNode

    class LoopNode(EdlNode):
        clock_from_cycles = True

    class OtherNode(EdlNode):
        pass

    args = ["--ros-args", "-p", "use_sim_time:=true", "-p", "clock_epoch:=100.0"]
    args += ["-p", "loop_wall:use_sim_time:=false"]
    rclpy.init(args=args)
    nodes = []
    try:
        loop, other, wall = LoopNode("loop_sim"), OtherNode("other_sim"), LoopNode("loop_wall")
        nodes = [loop, other, wall]
        # the premise: rclpy's time source on use_sim_time reads /clock
        readers = _clock_readers(other, want={"other_sim"})
        assert "other_sim" in readers, readers
        assert "loop_sim" not in readers and "loop_wall" not in readers, readers
        clock = loop.get_clock()
        assert clock.ros_time_is_active and loop.sim_clock_own
        loop.set_sim_time(12.5)
        assert clock.now().nanoseconds == stamp_ns(100.0, 12.5) == 112_500_000_000
        loop.set_sim_time(1020.296)
        assert clock.now().nanoseconds == stamp_ns(100.0, 1020.296)
        loop.set_sim_time(math.nan)  # a corrupt time leaves the clock where it was
        assert clock.now().nanoseconds == stamp_ns(100.0, 1020.296)
        # without use_sim_time: wall time, and set_sim_time does nothing
        assert not wall.get_clock().ros_time_is_active and not wall.sim_clock_own
        before = time.time_ns()
        wall.set_sim_time(12.5)
        assert wall.get_clock().now().nanoseconds >= before
    finally:
        for n in nodes:
            n.destroy_node()
        rclpy.shutdown()


def test_radar_node_on_sim_time_holds_no_clock_subscription(dds_domain):
    import rclpy
    from rcl_interfaces.srv import GetParameters

    spec = load_scenario("drop")
    cmd = [str(BIN / "radar_node"), "--ros-args", "-r", "__ns:=/edl"]
    for k, v in spec.radar.ros_parameters().items():
        cmd += ["-p", f"{k}:={v}"]
    cmd += ["-p", "discovery_timeout:=60.0", "-p", "use_sim_time:=true"]
    proc = subprocess.Popen(cmd, env=dds_domain, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    rclpy.init()
    node = rclpy.create_node("clock_probe")
    try:
        req = GetParameters.Request(names=["use_sim_time"])
        got = call_service(node, GetParameters, "/edl/radar_node/get_parameters", req, 30.0)
        assert got.values[0].bool_value is True
        # discovery has carried its subscriptions here once its sim/status one is seen
        deadline, seen = time.monotonic() + 30.0, set()
        while "radar_node" not in seen and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.05)
            seen = {i.node_name for i in node.get_subscriptions_info_by_topic("/edl/sim/status")}
        assert "radar_node" in seen, "radar_node's subscriptions never reached the graph"
        readers = _clock_readers(node, timeout=1.0)
        assert "radar_node" not in readers, readers
        assert proc.poll() is None, proc.stderr.read().decode()[-2000:]
    finally:
        node.destroy_node()
        rclpy.shutdown()
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()


pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")
