"""What one DDS message costs on this host, with the bench's transport and QoS (imports
rclpy): `edl benchmark bench` runs it beside the bench, to say how much of the bench's CPU
its messages take.

One process publishes `--count` raw messages of `--size` bytes, one every `--period` s (so
each one wakes a reader that waits, as in the lock-step), on a reliable keep_last 1000
stream (edl_ros.topics.STREAM) to `--readers` reader processes, each spinning the loop
nodes' executor (edl_ros.executors). Each process prints one JSON line: the publisher its
CPU time per publish call (the call alone), a reader its CPU time per message taken (the
whole process, from its first message to its last). The environment gives the domain and
the DDS profile (edl_bench.harness.bench_env).

    python -m edl_ros.dds_probe pub --count 1500 --readers 2
    python -m edl_ros.dds_probe sub --count 1500
"""

from __future__ import annotations

import argparse
import faulthandler
import json
import sys
import time
from collections.abc import Sequence

TOPIC = "/edl_dds_probe"
TYPE = "std_msgs/msg/UInt8MultiArray"
WARM = 100  # messages sent before the timed ones (discovery settled, buffers allocated)
IDLE_S = 3.0  # [s] a reader that took messages and then none for this long stops
HANG_GRACE = 10.0  # [s] past its deadline, a reader dumps its stacks and exits 1


def _payload(size: int) -> bytes:
    """CDR of a UInt8MultiArray whose data is `size` bytes (an empty layout)."""
    # encapsulation, layout.dim (count 0), layout.data_offset, data (count, bytes)
    return (
        b"\x00\x01\x00\x00"
        + (0).to_bytes(4, "little") * 2
        + size.to_bytes(4, "little")
        + (b"\x01" * size)
    )


def _node(role: str):
    import rclpy

    from edl_ros import executors
    from edl_ros.node import msg_class, qos
    from edl_ros.topics import STREAM

    rclpy.init()
    node = rclpy.create_node(f"dds_probe_{role}")
    return node, executors.for_node(node), msg_class(TYPE), qos(STREAM)


def _sub(count: int, timeout: float) -> dict:
    # A reader that overruns its deadline by HANG_GRACE s (seen about once in ten probes:
    # a reader process still there 30 s after its deadline, its cause not caught) writes
    # every thread's stack to stderr and exits 1, so the caller's error shows where it
    # hung instead of waiting on it.
    faulthandler.dump_traceback_later(timeout + HANG_GRACE, exit=True)
    node, ex, cls, q = _node("sub")
    got, c0, c1, last = [0], [0.0], [0.0], [0.0]

    def cb(_data: bytes) -> None:
        got[0] += 1
        if got[0] == 1:
            c0[0] = time.process_time()
        c1[0] = time.process_time()
        last[0] = time.monotonic()

    node.create_subscription(cls, TOPIC, cb, q, raw=True)
    deadline = time.monotonic() + timeout
    while got[0] < count + WARM and time.monotonic() < deadline:
        ex.spin_once(timeout_sec=0.2)
        if got[0] and time.monotonic() - last[0] > IDLE_S:
            break  # the publisher is done (or gone): what was lost stays lost
    n = got[0]
    faulthandler.cancel_dump_traceback_later()
    return {"role": "sub", "taken": n, "cpu_us_per_msg": (c1[0] - c0[0]) / max(n - 1, 1) * 1e6}


def _pub(count: int, size: int, readers: int, period: float, timeout: float) -> dict:
    node, ex, cls, q = _node("pub")
    pub = node.create_publisher(cls, TOPIC, q)
    deadline = time.monotonic() + timeout
    while pub.get_subscription_count() < readers:
        if time.monotonic() > deadline:
            return {"role": "pub", "error": f"{pub.get_subscription_count()} of {readers} readers"}
        ex.spin_once(timeout_sec=0.05)
    time.sleep(0.5)  # the readers' side of the match settles
    data = _payload(size)
    for _ in range(WARM):
        pub.publish(data)
        time.sleep(period)
    cpu = 0.0
    for _ in range(count):
        a = time.process_time()
        pub.publish(data)
        cpu += time.process_time() - a
        time.sleep(period)
    time.sleep(0.5)  # the last messages reach the readers before this participant goes
    return {
        "role": "pub",
        "readers": readers,
        "bytes": len(data),
        "cpu_us_per_publish": cpu / count * 1e6,
    }


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m edl_ros.dds_probe", description=__doc__.split("\n")[0]
    )
    ap.add_argument("role", choices=("pub", "sub"))
    ap.add_argument("--count", type=int, default=1500, help="timed messages")
    ap.add_argument("--size", type=int, default=1000, help="payload bytes")
    ap.add_argument("--readers", type=int, default=1, help="(pub) reader processes to wait for")
    ap.add_argument("--period", type=float, default=0.0005, help="[s] between messages")
    ap.add_argument("--timeout", type=float, default=60.0, help="[s] give up after")
    a = ap.parse_args(argv)
    if a.count < 1 or a.size < 0 or a.readers < 1 or a.period < 0.0:
        ap.error("count and readers must be >= 1, size and period >= 0")
    if a.role == "sub":
        out = _sub(a.count, a.timeout)
    else:
        out = _pub(a.count, a.size, a.readers, a.period, a.timeout)
    print(json.dumps(out), flush=True)
    return 0 if "error" not in out else 1


if __name__ == "__main__":
    sys.exit(main())
