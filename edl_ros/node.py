"""The node base class the bench's adapters share (imports rclpy).

An `EdlNode` is one small rclpy node around one ROS-free core:
- parameters declared in the constructor with descriptions, read-only, read at once: the
  core's inputs (`files.<role>` and options, from the core's own *Inputs class), and the
  common ones below; parameter services stay on, so `ros2 param` tools can read them;
- the core is built inside the run's parameter edits (`edits_file`);
- publishers and subscriptions from the topic table (edl_ros.topics), carrying the exact
  CDR bytes of edl_ros.convert (raw publish / raw subscription), so the bench's payloads
  equal the in-process runner's byte for byte;
- `wait_for_peers`: spin until every endpoint it needs is matched, logging who is there
  and what is missing, with a hint of what to start; `discovery_timeout <= 0` waits forever
  (hand starts);
- its life logged at INFO through the ROS logger (parameters, waiting, running, finished or
  failed and why);
- `run_node`: init -> build -> run -> flush -> shutdown, SIGINT/SIGTERM handled;
- the sim clock of a node of the lock-step loop (`clock_from_cycles`): on use_sim_time its
  ROS clock is the sim time of the cycle it works on, set from that cycle's messages
  (`set_sim_time`), not from a /clock subscription of its own (rclpy's time source). Each
  node of the loop reads the cycle's time in the messages that start its cycle anyway; a
  /clock subscription cost the bench one more DDS delivery and Python callback per node
  and cycle (three of the four readers /clock had). /clock itself is still published every
  cycle, for the recorder and any other node (fault_node, the replay player and every
  outside tool keep rclpy's subscription).

Common parameters: seed, clock_epoch [s], edits_file, min_subscribers, discovery_timeout [s].
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import rclpy
import yaml
from rcl_interfaces.msg import ParameterDescriptor, ParameterType
from rclpy.clock import ClockType
from rclpy.executors import Executor, ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.time import Time

from edl_core.checkpoint import CheckpointError, read_part
from edl_core.params import ParameterError, edited

from . import convert, executors
from .bag.writer import QosSpec
from .topics import Topic, by_name

# The recorder's progress topic, relative to the bench's namespace (the recorder node
# publishes it as ~/progress: edl_ros.recorder)
RECORDER_PROGRESS = "recorder/progress"

_TYPES = {
    bool: ParameterType.PARAMETER_BOOL,
    int: ParameterType.PARAMETER_INTEGER,
    float: ParameterType.PARAMETER_DOUBLE,
    str: ParameterType.PARAMETER_STRING,
    list: ParameterType.PARAMETER_DOUBLE_ARRAY,
}
COMMON = {
    "seed": (0, "run seed: the cores' random streams derive from it (edl_core.seeds)"),
    "clock_epoch": (1.0, "[s] ROS time of sim time 0 (sim time never starts at zero)"),
    "edits_file": ("", "YAML of parameter edits (file -> {dotted key: value}), or empty"),
    "min_subscribers": (2, "readers each output topic waits for before the first cycle"),
    "discovery_timeout": (60.0, "[s] wait for peers this long; <= 0 waits forever"),
    "checkpoint": ("", "checkpoint directory to start from (edl_core.checkpoint), or empty"),
}
START_HINT = "start edl_recorder (or set min_subscribers:=1 to run without one)"
SAME_ENV_HINT = (
    "check that every process has the same ROS_DOMAIN_ID and DDS environment "
    "(by hand: each sourced the same env.sh of `edl params`)"
)
HINT_AFTER_S = 30.0  # a wait longer than this says what to check, once


def qos(spec: QosSpec) -> QoSProfile:
    return QoSProfile(
        reliability=ReliabilityPolicy.RELIABLE
        if spec.reliability == "reliable"
        else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL
        if spec.durability == "transient_local"
        else DurabilityPolicy.VOLATILE,
        history=HistoryPolicy.KEEP_LAST if spec.history == "keep_last" else HistoryPolicy.KEEP_ALL,
        depth=spec.depth,
    )


def msg_class(type_name: str) -> type:
    import importlib

    pkg, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), name)


def load_edits(path: str) -> dict:
    """The edits file the rig wrote for this run ({} when none)."""
    if not path:
        return {}
    p = Path(path)
    if not p.is_file():
        raise ParameterError(p, ["edits file not found"])
    data = yaml.safe_load(p.read_text()) or {}
    if not isinstance(data, dict):
        raise ParameterError(p, ["expected a mapping of parameter files to edits"])
    return data


def wait_for_progress(
    progress: Callable[[], int],
    target: int,
    timeout: float,
    spin: Callable[[], None],
    clock: Callable[[], float] = time.monotonic,
) -> bool:
    """Call `spin` until `progress()` reaches `target`; False once `timeout` s pass without
    it advancing (each advance restarts the timeout). The end-of-run waits of sim_node and
    the replay player for the recorder's last messages (sim_node.node: why)."""
    seen, deadline = progress(), clock() + timeout
    while seen < target:
        spin()
        now = progress()
        if now > seen:
            seen, deadline = now, clock() + timeout
        elif clock() > deadline:
            return False
    return True


class Out:
    """A publisher of contract objects on one topic (encoded once, published raw)."""

    def __init__(self, node: EdlNode, topic: Topic):
        self.topic = topic
        self.pub = node.create_publisher(msg_class(topic.type), topic.name, qos(topic.qos))
        self.epoch = node.epoch

    def publish(self, obj: Any, t: float | None = None) -> bytes:
        """Publish a contract object (a view without its own `t` is stamped at sim time t)."""
        data = convert.encode(self.topic.type, obj, self.epoch, t)
        self.pub.publish(data)
        return data

    def publish_raw(self, data: bytes) -> None:
        self.pub.publish(data)

    @property
    def readers(self) -> int:
        return self.pub.get_subscription_count()


class EdlNode(Node):
    """Base of sim_node, radar_node, fsw_node (and the replay player)."""

    inputs_class: Any = None  # the core's *Inputs (ros_parameters/from_ros_parameters)
    # A node of the lock-step loop: its sim clock is set from its cycles (module doc)
    clock_from_cycles = False

    def __init__(self, name: str, extra: dict[str, tuple[Any, str]] | None = None):
        super().__init__(name)
        self.interrupted_code = 130
        self.sim_clock_own = False
        if self.clock_from_cycles and self.get_parameter("use_sim_time").value:
            # rclpy's time source stops reading /clock (its subscription is destroyed); the
            # node's clock stays on ROS time, and set_sim_time moves it
            self._time_source.detach_node()
            self.sim_clock_own = True
        self._executor: Executor | None = None
        spec: dict[str, tuple[Any, str]] = dict(COMMON)
        if self.inputs_class is not None:
            probe = self.inputs_class.parameter_descriptions()
            spec.update({k: ("", v) for k, v in probe.items()})
            spec.update(self._option_defaults())
        spec.update(extra or {})
        self.params: dict[str, Any] = {}
        for key, (default, what) in spec.items():
            desc = ParameterDescriptor(description=what, read_only=True, type=_TYPES[type(default)])
            self.params[key] = self.declare_parameter(key, default, desc).value
        self.seed = int(self.params["seed"])
        self.epoch = float(self.params["clock_epoch"])
        self.edits = load_edits(self.params["edits_file"])
        self.inputs = None
        if self.inputs_class is not None:
            self.inputs = self.inputs_class.from_ros_parameters(self.params)
            files = ", ".join(f"{r}={Path(p).name}" for r, p in self.inputs.files.items())
            self.get_logger().info(
                f"parameters: seed {self.seed}, epoch {self.epoch:.3f} s, files {files}"
                + (f", {sum(len(v) for v in self.edits.values())} edits" if self.edits else "")
            )

    def set_sim_time(self, t: float) -> None:
        """The node's ROS clock to sim time t [s] (after clock_epoch), when it keeps its own
        sim clock (`clock_from_cycles` on use_sim_time); a non-finite t leaves it."""
        if self.sim_clock_own and math.isfinite(t):
            now = Time(nanoseconds=convert.stamp_ns(self.epoch, t), clock_type=ClockType.ROS_TIME)
            self.get_clock().set_ros_time_override(now)

    def _option_defaults(self) -> dict[str, tuple[Any, str]]:
        """Typed defaults of the core's non-file options (sim_node has some)."""
        return {}

    def build(self, make: Callable[[], Any]) -> Any:
        """Build the core inside the run's edits."""
        with edited(self.edits):
            return make()

    def core(self, role: str, make: Callable[[], Any]) -> Any:
        """The node's core: built (`build`), or this node's part of the checkpoint named by
        the `checkpoint` parameter (only that part is read: edl_core.checkpoint)."""
        path = self.params["checkpoint"]
        if not path:
            return self.build(make)
        obj, man = read_part(Path(path), role)
        self.checkpoint_manifest = man
        self.get_logger().info(
            f"from checkpoint {path}: {role} at cycle {man['cycle']} (t {man['t']:.3f} s)"
        )
        return obj

    # ------------------------------------------------------------ endpoints
    def output(self, name: str) -> Out:
        return Out(self, by_name(name))

    def input(self, name: str, on: Callable[[Any], None]):
        """Subscribe to a topic; `on` gets the decoded contract object."""
        t = by_name(name)

        def cb(data: bytes) -> None:
            on(convert.decode(t.type, data))

        return self.create_subscription(msg_class(t.type), t.name, cb, qos(t.qos), raw=True)

    def recorder_progress(self, on: Callable[[int], None]):
        """Subscribe to the recorder's progress (edl_ros.recorder, run with
        --progress-topic: how many messages of that topic it has taken, on
        recorder/progress); `on` gets the count."""
        from std_msgs.msg import UInt64

        def cb(msg: Any) -> None:
            on(int(msg.data))

        qos_rel = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        return self.create_subscription(UInt64, RECORDER_PROGRESS, cb, qos_rel)

    def input_raw(self, name: str, on: Callable[[bytes], None]):
        t = by_name(name)
        return self.create_subscription(msg_class(t.type), t.name, on, qos(t.qos), raw=True)

    def wait_for_peers(
        self,
        pubs: dict[str, tuple[Any, int]],
        subs: dict[str, tuple[Any, int]] | None = None,
        what: str = "",
    ) -> None:
        """Spin until each publisher has n readers and each subscription n writers.
        Logs what it waits for (every 5 s), raises TimeoutError naming what is missing."""
        subs = subs or {}
        timeout = float(self.params["discovery_timeout"])
        t0 = last = time.monotonic()

        def count(x: Any, pub: bool) -> int:
            if isinstance(x, Out):
                return x.readers
            return x.get_subscription_count() if pub else x.get_publisher_count()

        first, hinted = True, False
        while True:
            missing = [
                f"{k} has {count(p, True)}/{n} readers"
                for k, (p, n) in pubs.items()
                if count(p, True) < n
            ] + [
                f"{k} has {count(s, False)}/{n} publishers"
                for k, (s, n) in subs.items()
                if count(s, False) < n
            ]
            if not missing:
                self.get_logger().info(f"all peers matched{': ' + what if what else ''}")
                return
            now = time.monotonic()
            if first or now - last > 5.0:
                msg = "waiting for peers: " + "; ".join(missing)
                if not hinted and now - t0 > HINT_AFTER_S:
                    msg += f". Hint: {START_HINT}; {SAME_ENV_HINT}"
                    hinted = True
                self.get_logger().info(msg)
                first, last = False, now
            if timeout > 0 and now - t0 > timeout:
                raise TimeoutError(
                    f"discovery incomplete after {timeout:g} s: {'; '.join(missing)}. "
                    f"Hint: {START_HINT}; {SAME_ENV_HINT}"
                )
            self.spin_once(0.01)

    def spin_once(self, timeout_sec: float) -> None:
        """Run one ready callback, or wait up to timeout_sec for one, on this node's own
        executor, made once (edl_ros.executors: why, and which kind)."""
        if self._executor is None:
            self._executor = executors.for_node(self)
        self._executor.spin_once(timeout_sec=timeout_sec)

    def close_executor(self) -> None:
        if self._executor is not None:
            self._executor.shutdown(timeout_sec=1.0)
            self._executor = None

    def run(self) -> int:  # pragma: no cover - every node defines it
        raise NotImplementedError

    def on_exit(self) -> None:
        pass


def _flush_publishers(node: Node, timeout_s: float = 3.0) -> None:
    """Before a node exits, wait until every reader acknowledged what it published: a
    process that ends right after its last reliable publish (the final command, the
    touchdown event) otherwise takes those messages with it."""
    from rclpy.duration import Duration

    for pub in list(node.publishers):
        try:
            pub.wait_for_all_acked(Duration(seconds=timeout_s))
        except Exception:  # noqa: BLE001 - best effort at exit (context may be shutting down)
            pass


def run_node(make_node: Callable[[], EdlNode], args=None) -> int:
    """init -> build -> run -> shutdown. Returns an exit code (0 done, 2 bad parameters,
    4 discovery timeout, 130 interrupted)."""
    rclpy.init(args=args if args is not None else sys.argv)
    node = None
    code = 0
    try:
        node = make_node()
        code = node.run()
        node.get_logger().info(f"finished (exit {code})")
    except (KeyboardInterrupt, ExternalShutdownException):
        code = 130 if node is None else node.interrupted_code
    except ParameterError as exc:
        print(f"parameter error: {exc}", file=sys.stderr, flush=True)
        code = 2
    except CheckpointError as exc:
        print(f"checkpoint error: {exc}", file=sys.stderr, flush=True)
        code = 2
    except TimeoutError as exc:
        name = node.get_name() if node else "node"
        if node is not None:
            node.get_logger().error(str(exc))
        print(f"{name}: {exc}", file=sys.stderr, flush=True)
        code = 4
    finally:
        if node is not None:
            _flush_publishers(node)
            try:
                node.on_exit()
            except Exception as exc:  # noqa: BLE001 - report, but always shut down
                print(f"{node.get_name()}: error while exiting: {exc}", flush=True)
            try:
                node.close_executor()
            except Exception as exc:  # noqa: BLE001 - report, but always shut down
                print(f"{node.get_name()}: error while closing its executor: {exc}", flush=True)
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return int(code)
