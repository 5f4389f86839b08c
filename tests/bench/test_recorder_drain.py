"""The recorder's direct takes (edl_ros.recorder: Recorder.drain) lose nothing and keep each
stream's order: a real publisher and the real Recorder in one process on a leased DDS
domain, 150 messages on one topic and 100 on another published before any take, then a
drain of at most 20 (round the two subscriptions, one message of each in turn: 10 and
10, in that order), then the rest; the bag, closed, is read back by mcap-ros2-support:
every message, in its stream's order."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from edl_bench.harness import DomainLease, bench_env

SCRIPT = r"""
import json, sys, time
import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Header
from edl_ros.recorder import Recorder

bag = sys.argv[1]
rclpy.init()
topics = [{"topic": t, "type": "std_msgs/msg/Header",
           "qos": {"reliability": "reliable", "durability": "volatile",
                   "history": "keep_last", "depth": 1000}} for t in ("/a", "/b")]
rec = Recorder(bag, topics)
taken, write = [], rec.bag.write
rec.bag.write = lambda topic, data, t: (taken.append(topic), write(topic, data, t))
pub = rclpy.create_node("drain_pub")
qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
pubs = {t: pub.create_publisher(Header, t, qos) for t in ("/a", "/b")}
deadline = time.monotonic() + 30
while any(p.get_subscription_count() < 1 for p in pubs.values()):
    assert time.monotonic() < deadline, "the recorder never matched"
    time.sleep(0.05)
for topic, n in (("/a", 150), ("/b", 100)):
    for i in range(1, n + 1):
        h = Header(frame_id=f"{topic}{i}")
        h.stamp.sec, h.stamp.nanosec = i, 0
        pubs[topic].publish(h)
time.sleep(2.0)  # all of it delivered into the recorder's reader histories
first = rec.drain(limit=20)
rest = 0
deadline = time.monotonic() + 30
while first + rest < 250 and time.monotonic() < deadline:
    rest += rec.drain()
    time.sleep(0.01)
rec.close()
print(json.dumps({"first": first, "rest": rest, "takes": taken[:20]}))
"""


def test_drain_takes_round_the_streams_and_loses_nothing(tmp_path):
    from mcap_ros2.reader import read_ros2_messages

    lease = DomainLease()
    try:
        out = subprocess.run(
            [sys.executable, "-c", SCRIPT, str(tmp_path / "bag")],
            env=bench_env(lease.domain_id),
            capture_output=True,
            text=True,
            timeout=120,
        )
    finally:
        lease.release()
    assert out.returncode == 0, out.stderr[-3000:]
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert got["first"] == 20 and got["rest"] == 230
    assert got["takes"] == ["/a", "/b"] * 10  # one of each in turn, not /a's backlog first
    seen: dict[str, list[str]] = {"/a": [], "/b": []}
    for m in read_ros2_messages(str(next(Path(tmp_path / "bag").glob("*.mcap")))):
        seen[m.channel.topic].append(m.ros_msg.frame_id)
    assert seen["/a"] == [f"/a{i}" for i in range(1, 151)]
    assert seen["/b"] == [f"/b{i}" for i in range(1, 101)]
