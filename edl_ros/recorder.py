"""Bag recorder node: raw (CDR) subscriptions written to a rosbag2-layout MCAP bag.

Usage::

    python -m edl_ros.recorder --bag-dir bags/run1 --topics topics.yaml [--ros-args ...]

``topics.yaml`` (YAML or JSON) is a list, or a mapping with key ``topics`` holding the list,
of ``{topic: /ns/name, type: pkg/msg/Type, qos: {reliability, durability, history, depth}}``
(``qos`` optional: reliable, volatile, keep_last, 10). In Python, pass the same list (dicts or
``(topic, type, qos)`` tuples) to :class:`Recorder`.

Log time (sim time, nanoseconds), chosen per message:

1. the message's own stamp when the type's first field is ``std_msgs/Header`` or
   ``builtin_interfaces/Time`` (e.g. ``rosgraph_msgs/Clock``): read from the CDR bytes at
   offset 4 (sec, nanosec), no full decode; exact even if /clock arrives later; when the
   first field is a sequence of such stamped messages (``tf2_msgs/TFMessage``,
   ``visualization_msgs/MarkerArray``), the first element's stamp (offset 8, after the
   count), if the sequence is not empty;
2. otherwise, or when that stamp is zero, the latest ``/clock`` the recorder has received;
3. never below the topic's previous log time (kept non-decreasing per topic); messages that
   arrive before any time is known wait and are written with the first known time.

The current chunk is flushed to the file once a second (wall clock), so a SIGKILLed recorder
leaves a file readable (``tolerant=True``) up to the last second. The bag is closed cleanly
on SIGINT/SIGTERM (rclpy raises ExternalShutdownException out of ``spin_once``), on the
``~/shutdown`` service (std_srvs/srv/Trigger) and on :meth:`Recorder.request_shutdown`.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
import time
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import rclpy
import yaml
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.utilities import remove_ros_args
from std_srvs.srv import Trigger

from edl_ros import executors
from edl_ros.bag import BagWriter, QosSpec, normalize_type
from edl_ros.logclock import CLOCK_TYPE, LogClock, stamp_from_cdr

__all__ = ["LogClock", "Recorder", "load_topic_list", "main"]


def load_topic_list(spec: str | Path | Iterable[Any]) -> list[tuple[str, str, QosSpec]]:
    """(topic, pkg/msg/Type, QosSpec) list from a YAML/JSON file path or a Python list."""
    if isinstance(spec, (str, Path)):
        data = yaml.safe_load(Path(spec).read_text(encoding="utf-8"))
        if isinstance(data, Mapping):
            data = data.get("topics")
        if not isinstance(data, list):
            raise ValueError(f"{spec}: expected a list of topics (or a mapping 'topics: [...]')")
    else:
        data = list(spec)
    out = []
    for i, item in enumerate(data):
        if isinstance(item, Mapping):
            topic = item.get("topic", item.get("name"))
            mtype, qos = item.get("type"), item.get("qos")
        else:
            topic, mtype, qos = (list(item) + [None])[:3]
        if not topic or not mtype:
            raise ValueError(f"topic entry {i} needs a topic and a type: {item!r}")
        out.append((str(topic), normalize_type(str(mtype)), QosSpec.coerce(qos)))
    return out


def bench_topics() -> list[tuple[str, str, QosSpec]]:
    """Every topic of the bench's table (edl_ros.topics), as the recorder takes them."""
    from edl_ros.topics import TOPICS

    return [(t.full, t.type, t.qos) for t in TOPICS]


# The recorder's own history depth (its subscriptions only; the bag keeps the offered QoS):
# a reliable reader acknowledges what reaches its history, so a keep_last reader that falls
# behind by more than its depth loses the oldest unread samples. A replay runs as fast as
# the flight software answers, not as fast as the recorder writes; on a busy machine the
# recorder can lag by more than the streams' depth of 1000, so it keeps ten times that.
READER_DEPTH = 10_000


# With progress topics (``--progress-topic``, repeatable), the recorder publishes on
# ~/progress (std_msgs/UInt64) how many messages it has taken of the one it is furthest
# behind on: every PROGRESS_EVERY messages of each, and on each flush. A producer that can
# wait (sim_node in lock-step, the replay player) holds back while the recorder lags, so a
# starved recorder never falls further behind a writer than the writer's own history
# (keep_last 1000 on the streams): past that, a reliable keep_last writer drops its oldest
# unacknowledged samples, whatever the reader's depth. The slowest topic, not one of them:
# a reliable reader hands its messages over in order, so one message that the transport
# dropped while the recorder was stopped holds every later one of its topic back until the
# writer repairs it, at its next heartbeat (3 s by default: about 1000 cycles of the bench
# in lock-step). A producer waiting on another topic ran on meanwhile, and the writer's
# history could lose that message for good: the likely cause of the 2 or 3 imu increments a
# recorder stopped once for 4 s lost in 2 of 11 runs beside other bench tests, while
# truth/state, the topic waited on, never lost one.
PROGRESS_EVERY = 20

# How the recorder spins (spin_until_shutdown, on the wait-set executor): the executor
# wakes it on the first message to arrive; it then takes what every subscription holds
# directly (Recorder.drain: at most DRAIN_LIMIT, round the subscriptions one message of
# each in turn, as the wait-set executor goes, so no stream waits behind another's
# backlog), and after a wake that found messages it pauses BATCH_S, so that the next
# wake finds a few lock-step cycles' messages waiting. The wait-set executor rebuilds its
# wait set in Python for every callback it runs, and a lock-step cycle brings about a
# dozen messages on as many topics, one at a time: woken for each, the recorder took 1.9-
# 2.1 ms of CPU a cycle through the nominal on the bench, more than any node of the loop
# (sim_node 1.3, fsw_node 1.1, radar_node 0.6), on two cores; with the direct takes alone
# as much (one message waits at each wake), with the pause 0.68-0.69 ms, and `edl
# benchmark bench` went from x18.7-x20.5 to x18.9-x26.2 (paired 1.01, 1.28, 1.24). The
# pause holds nothing back: the recorder stays a couple of cycles behind, far inside
# the sim's RECORDER_LAG (edl_bench.launcher), and its progress goes out as before, and
# also whenever a wake finds nothing more waiting: at a run's end the sim waits for the
# last count (sim_node.node), which would otherwise wait for the next flush, 0.5 s on
# average.
DRAIN_LIMIT = 1000
BATCH_S = 0.005  # [s] wall-clock pause after a wake that found messages


def reader_qos(q: QosSpec) -> QosSpec:
    if q.history != "keep_last" or q.depth >= READER_DEPTH or q.durability != "volatile":
        return q
    return QosSpec(q.reliability, q.durability, q.history, READER_DEPTH)


def _rclpy_qos(q: QosSpec) -> QoSProfile:
    return QoSProfile(
        history=HistoryPolicy[q.history.upper()],
        depth=q.depth,
        reliability=ReliabilityPolicy[q.reliability.upper()],
        durability=DurabilityPolicy[q.durability.upper()],
    )


def _msg_class(msg_type: str) -> type:
    pkg, _, name = normalize_type(msg_type).split("/")
    try:
        return getattr(importlib.import_module(f"{pkg}.msg"), name)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"message type {msg_type} is not installed ({exc})") from None


class Recorder(Node):
    """Subscribes raw to every listed topic and writes each message to a :class:`BagWriter`."""

    def __init__(
        self,
        bag_dir: str | Path,
        topics: str | Path | Iterable[Any],
        *,
        run_name: str | None = None,
        clock_topic: str = "/clock",
        node_name: str = "recorder",
        flush_period_s: float = 1.0,
        share_roots: Any = None,
        custom_data: Mapping[str, str] | None = None,
        progress_topic: str | Iterable[str] | None = None,
        **node_kwargs: Any,
    ) -> None:
        super().__init__(node_name, **node_kwargs)
        self.shutdown_requested = False
        self._progress_pub = None
        names = [progress_topic] if isinstance(progress_topic, str) else progress_topic or []
        self._progress: dict[str, int] = {self.resolve_topic_name(n): 0 for n in names}
        self.progress_count = 0  # messages taken of the progress topic furthest behind
        self._times = LogClock(share_roots)
        self._pending: list[tuple[str, str, bytes]] = []
        self._clock_topic_name = self.resolve_topic_name(clock_topic)
        entries = [
            (self.resolve_topic_name(t), m, q, _msg_class(m)) for t, m, q in load_topic_list(topics)
        ]
        self.bag = BagWriter(
            bag_dir, run_name=run_name, share_roots=share_roots, custom_data=custom_data
        )
        try:
            self._setup(entries, flush_period_s)
        except Exception:
            self.bag.close()  # leave a finished (empty) bag, not a half-written file
            raise
        self.get_logger().info(f"recording {len(entries)} topics to {self.bag.path}")

    def _setup(self, entries: list[tuple[str, str, QosSpec, type]], flush_period_s: float) -> None:
        for name, mtype, qos, _cls in entries:
            self.bag.add_topic(name, mtype, qos)
            self._times.stamped(mtype)  # fail now, not in a callback, on a bad definition
        self._subs = [
            self.create_subscription(
                cls, name, self._make_cb(name, mtype), _rclpy_qos(reader_qos(q)), raw=True
            )
            for name, mtype, q, cls in entries
        ]
        self._drained = list(self._subs)  # the subscriptions drain() takes from
        if self._clock_topic_name not in {e[0] for e in entries}:
            # only for timing; best effort matches reliable and best-effort publishers
            qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
            clock_cls = _msg_class(CLOCK_TYPE)
            self._subs.append(
                self.create_subscription(
                    clock_cls, self._clock_topic_name, self._on_clock_raw, qos, raw=True
                )
            )
            self._drained.append(self._subs[-1])
        if self._progress:
            missing = sorted(set(self._progress) - {e[0] for e in entries})
            if missing:
                raise ValueError(f"progress topic {', '.join(missing)} is not recorded")
            from std_msgs.msg import UInt64

            self._progress_msg = UInt64()
            self._progress_pub = self.create_publisher(
                UInt64, "~/progress", QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
            )
        self.create_service(Trigger, "~/shutdown", self._on_shutdown)
        if flush_period_s > 0:  # wall-clock timer: bounds what a SIGKILL can lose
            self.create_timer(flush_period_s, self._flush)

    def _make_cb(self, topic: str, mtype: str) -> Any:
        def cb(data: bytes) -> None:
            if topic == self._clock_topic_name:
                self._on_clock_raw(data)
            self._record(topic, mtype, data)
            n = self._progress.get(topic)
            if n is not None:
                self._progress[topic] = n + 1
                if (n + 1) % PROGRESS_EVERY == 0:
                    self._publish_progress(changed_by=PROGRESS_EVERY)

        return cb

    def drain(self, limit: int = DRAIN_LIMIT) -> int:
        """Take and record what the subscriptions hold, one message of each in turn (every
        stream's own order kept), until none holds one or `limit` are taken; returns how
        many were taken. Each take is rclpy's own, as its executors make it
        (Subscription.handle.take_message; tests/bench/test_recorder_drain.py holds it)."""
        n, subs = 0, self._drained
        while n < limit:
            got = 0
            for sub in subs:
                with sub.handle:
                    info = sub.handle.take_message(sub.msg_type, True)
                if info is not None:
                    sub.callback(info[0])
                    got += 1
            if not got:
                break
            n += got
        return n

    def _publish_progress(self, changed_by: int = 0) -> None:
        """Publish the slowest progress topic's count; with `changed_by`, only if it moved
        on by that much since the last one published (about one message every
        PROGRESS_EVERY cycles, however many progress topics)."""
        if self._progress_pub is not None:
            n = min(self._progress.values())
            if changed_by and n < self.progress_count + changed_by:
                return
            self.progress_count = n
            self._progress_msg.data = n
            self._progress_pub.publish(self._progress_msg)

    def _on_clock_raw(self, data: bytes) -> None:
        self._times.on_clock(stamp_from_cdr(data))
        if self._pending and self._times.clock_ns > 0:
            pending, self._pending = self._pending, []
            for item in pending:
                self._record(*item)

    def _record(self, topic: str, mtype: str, data: bytes) -> None:
        if self.bag.closed:
            return
        t = self._times.log_time(topic, mtype, data)
        if t <= 0:
            self._pending.append((topic, mtype, bytes(data)))
            return
        self.bag.write(topic, data, t)

    def _flush(self) -> None:
        if not self.bag.closed:
            self.bag.flush()
        self._publish_progress()

    def _on_shutdown(self, request: Any, response: Any) -> Any:
        self.request_shutdown()
        response.success = True
        response.message = f"closing {self.bag.path}"
        return response

    def request_shutdown(self) -> None:
        self.shutdown_requested = True

    def close(self) -> None:
        """Write what is pending and finish the bag (idempotent)."""
        if not self.bag.closed and self._pending:
            self.get_logger().warning(
                f"{len(self._pending)} messages arrived before any sim time; "
                "writing them at log time 1 ns"
            )
            self._times.on_clock(1)
            pending, self._pending = self._pending, []
            for item in pending:
                self._record(*item)
        self.bag.close()


def spin_until_shutdown(rec: Recorder, period_s: float = 0.05) -> None:
    """Spin until a signal, an rclpy shutdown or a shutdown request; then close the bag."""
    ex = None
    try:
        # the wait-set executor unless told otherwise: why, in edl_ros.executors
        which = executors.recorder_kind()
        ex = executors.for_node(rec, which)
        while rclpy.ok() and not rec.shutdown_requested:
            ex.spin_once(timeout_sec=period_s)
            # woken by the first message: the rest taken directly, then a pause so that
            # the next wake finds a few cycles' messages waiting (DRAIN_LIMIT: why)
            if which != "single":
                continue
            if rec.drain():
                time.sleep(BATCH_S)
            else:  # nothing more waiting (the streams idle, as at a run's end): report
                rec._publish_progress(changed_by=1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        try:  # what arrived since the last wake (a SIGINT leaves no context to take with)
            if ex is not None and which == "single":
                rec.drain()
        except Exception:  # noqa: BLE001 - the bag is closed below, whatever this raised
            pass
        rec.close()
        if ex is not None:
            try:
                ex.shutdown(timeout_sec=1.0)
            except Exception:  # noqa: BLE001 - the bag is closed; the context may be gone
                pass


def _progress_topics(topics: list[str] | None, nodes: str | None) -> list[str]:
    """--progress-topic's names, then those of the streams --progress-of's nodes publish
    every cycle (edl_ros.topics.per_cycle)."""
    from edl_ros.topics import TOPICS, per_cycle

    publishers = tuple(n.strip() for n in (nodes or "").split(",") if n.strip())
    unknown = sorted(set(publishers) - {t.publisher for t in TOPICS})
    if unknown:
        raise ValueError(f"--progress-of {', '.join(unknown)}: no such node in the topic table")
    names = list(topics or [])
    return names + [t for t in per_cycle(publishers) if t not in names]


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv if argv is None else argv)
    ap = argparse.ArgumentParser(prog="edl-recorder", description=__doc__.split("\n")[0])
    ap.add_argument("--bag-dir", required=True, help="bag directory to create")
    ap.add_argument(
        "--topics", default=None, help="YAML/JSON file with the topic list (default: the bench's)"
    )
    ap.add_argument("--custom", default=None, help="JSON file of bag custom metadata")
    ap.add_argument("--run-name", default=None, help="file stem (default: bag dir name)")
    ap.add_argument("--clock-topic", default="/clock")
    ap.add_argument("--flush-period", type=float, default=1.0, help="s of wall time; 0: off")
    ap.add_argument(
        "--progress-topic",
        action="append",
        default=None,
        help="publish on ~/progress how many messages were taken of the slowest of these "
        "recorded topics (repeatable)",
    )
    ap.add_argument(
        "--progress-of",
        default=None,
        help="comma-separated nodes (e.g. fsw_node,radar_node,sim_node): the progress topics "
        "are the streams the bench's topic table has them publish every cycle",
    )
    args = ap.parse_args(remove_ros_args(args=argv)[1:])
    try:
        progress = _progress_topics(args.progress_topic, args.progress_of)
    except ValueError as exc:
        ap.error(str(exc))
    rclpy.init(args=argv)
    rec = None
    try:
        rec = Recorder(
            args.bag_dir,
            args.topics or bench_topics(),
            run_name=args.run_name,
            custom_data=json.loads(Path(args.custom).read_text()) if args.custom else None,
            clock_topic=args.clock_topic,
            flush_period_s=args.flush_period,
            progress_topic=progress,
        )
        spin_until_shutdown(rec)
        print(f"recorder: wrote {rec.bag.message_count} messages to {rec.bag.path}", flush=True)
    finally:
        if rec is not None:
            rec.close()
            rec.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
