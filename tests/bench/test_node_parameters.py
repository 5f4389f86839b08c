"""Node parameters as ROS 2 users expect them: a running node answers the standard
parameter services, every parameter it declares has a description and a type, all but
use_sim_time are read-only, and a set is refused.

radar_node's real process is started with its inputs (it builds its core, then waits for
peers that never come) and queried from this process over DDS."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest
from _bench import call_service as _call

from edl_bench.scenario import load_scenario

BIN = Path(sys.executable).parent


def test_a_node_declares_described_read_only_parameters(dds_domain):
    import rclpy
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import DescribeParameters, ListParameters, SetParameters

    spec = load_scenario("drop")
    proc = None
    try:
        cmd = [str(BIN / "radar_node"), "--ros-args", "-r", "__ns:=/edl"]
        for k, v in spec.radar.ros_parameters().items():
            cmd += ["-p", f"{k}:={v}"]
        cmd += ["-p", "discovery_timeout:=60.0"]
        proc = subprocess.Popen(
            cmd, env=dds_domain, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
        )
        rclpy.init()
        node = rclpy.create_node("param_probe")
        try:
            names = _call(node, ListParameters, "/edl/radar_node/list_parameters",
                          ListParameters.Request()).result.names  # fmt: skip
            assert {"seed", "clock_epoch", "files.radar", "min_subscribers"} <= set(names)
            req = DescribeParameters.Request(names=list(names))
            desc = _call(node, DescribeParameters, "/edl/radar_node/describe_parameters", req)
            for d in desc.descriptors:
                assert d.type != ParameterType.PARAMETER_NOT_SET, d.name
                if d.name == "use_sim_time":
                    continue
                assert d.description and d.read_only, d.name
            req = SetParameters.Request(
                parameters=[
                    Parameter(
                        name="seed",
                        value=ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=7),
                    )
                ]
            )
            res = _call(node, SetParameters, "/edl/radar_node/set_parameters", req)
            assert not res.results[0].successful  # read-only
        finally:
            node.destroy_node()
            rclpy.shutdown()
    finally:
        if proc is not None:
            proc.terminate()
            try:
                proc.wait(10)
            except subprocess.TimeoutExpired:
                proc.kill()
    time.sleep(0.1)


pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")
