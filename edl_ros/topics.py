"""The bench's topics: one table that the nodes, the recorder and the report share.

Names are relative (the launcher puts every node in the namespace /edl); /clock is
absolute. Lock-step streams are reliable with a deep history (a drop would break the
lock-step and replay equality); events, phase and status are reliable + transient-local
so a late joiner still gets them. The views for standard tools (/tf, /tf_static, fsw/odom,
viz/markers) follow the same rules; /tf_static is latched with depth 1, as tf2's static
broadcaster offers it.
"""

from __future__ import annotations

from dataclasses import dataclass

from edl_ros.bag.writer import QosSpec

NAMESPACE = "/edl"

STREAM = QosSpec(reliability="reliable", durability="volatile", history="keep_last", depth=1000)
LATCHED = QosSpec(
    reliability="reliable", durability="transient_local", history="keep_last", depth=1000
)
STATIC = QosSpec(reliability="reliable", durability="transient_local", history="keep_last", depth=1)


@dataclass(frozen=True)
class Topic:
    name: str  # relative to the namespace, or absolute
    type: str  # pkg/msg/Type
    qos: QosSpec
    publisher: str  # node that publishes it
    rate: str  # for the README table
    frame: str
    what: str

    @property
    def full(self) -> str:
        return self.name if self.name.startswith("/") else f"{NAMESPACE}/{self.name}"


TOPICS = (
    Topic(
        "/clock",
        "rosgraph_msgs/msg/Clock",
        STREAM,
        "sim_node",
        "every cycle",
        "-",
        "sim time (never starts at zero)",
    ),
    Topic(
        "truth/state",
        "edl_msgs/msg/MultiBodyState",
        STREAM,
        "sim_node",
        "every cycle",
        "MCI, ENU, body",
        "truth multi-body state: bodies, lines, aero angles",
    ),
    Topic(
        "imu/increment",
        "edl_msgs/msg/ImuIncrement",
        STREAM,
        "sim_node",
        "every cycle",
        "imu",
        "delta-v and delta-angle over the cycle",
    ),
    Topic(
        "sensors/discrete",
        "edl_msgs/msg/DiscreteSensors",
        STREAM,
        "sim_node",
        "every cycle",
        "-",
        "leg touchdown switches, separation switches",
    ),
    Topic(
        "radar/measurement",
        "edl_msgs/msg/RadarMeasurement",
        STREAM,
        "radar_node",
        "every cycle",
        "radar_antenna",
        "per-beam range/Doppler, derived altitude/velocity",
    ),
    Topic(
        "fsw/command",
        "edl_msgs/msg/VehicleCommand",
        STREAM,
        "fsw_node",
        "every cycle",
        "-",
        "pyros, radar power, RCS, engines (the lock-step handshake)",
    ),
    Topic(
        "fsw/events",
        "edl_msgs/msg/EdlEvent",
        LATCHED,
        "fsw_node",
        "on event",
        "-",
        "flight-software trigger firings and faults",
    ),
    Topic(
        "fsw/phase",
        "edl_msgs/msg/EdlPhase",
        LATCHED,
        "fsw_node",
        "on change",
        "-",
        "EDL phase of the sequencer",
    ),
    Topic(
        "sim/events",
        "edl_msgs/msg/EdlEvent",
        LATCHED,
        "sim_node",
        "on event",
        "-",
        "truth events: configuration changes, touchdown",
    ),
    Topic(
        "sim/touchdown",
        "edl_msgs/msg/Touchdown",
        LATCHED,
        "sim_node",
        "once",
        "enu",
        "truth touchdown record: speeds, attitude, rate, position",
    ),
    Topic(
        "sim/status",
        "edl_msgs/msg/SimStatus",
        LATCHED,
        "sim_node",
        "start, end",
        "-",
        "lock-step status: running, finished, failed",
    ),
    Topic(
        "fsw/nav",
        "edl_msgs/msg/NavSolution",
        STREAM,
        "fsw_node",
        "every cycle",
        "mci, nav_body",
        "navigation: position, velocity, attitude, covariance, altitude, radar filter, mass",
    ),
    Topic(
        "fsw/odom",
        "nav_msgs/msg/Odometry",
        STREAM,
        "fsw_node",
        "10 Hz",
        "mci, nav_body",
        "the navigation solution as standard odometry (for tools)",
    ),
    Topic(
        "/tf",
        "tf2_msgs/msg/TFMessage",
        STREAM,
        "sim_node",
        "every cycle",
        "all",
        "truth frames: MCMF in MCI, every body and the structural frames in ENU",
    ),
    Topic(
        "/tf_static",
        "tf2_msgs/msg/TFMessage",
        STATIC,
        "sim_node",
        "once (latched)",
        "all",
        "fixed frames: ENU in MCMF, IMU, radar antenna and beams",
    ),
    Topic(
        "viz/markers",
        "visualization_msgs/msg/MarkerArray",
        STREAM,
        "sim_node",
        "every cycle",
        "enu",
        "3D scene: bodies, lines coloured by tension, radar beams to the ground",
    ),
)


# Fault injection (fault_node, only in a run with a fault plan). Recorded: the records of
# every injected fault and the command the vehicle got (after actuator faults).
FAULT_TOPICS = (
    Topic(
        "fault/records",
        "edl_msgs/msg/EdlEvent",
        LATCHED,
        "fault_node",
        "on onset and end",
        "-",
        "injected faults: name '<fault>:on|off', reason JSON (kind, trigger, params, count)",
    ),
    Topic(
        "fault/command",
        "edl_msgs/msg/VehicleCommand",
        STREAM,
        "fault_node",
        "every cycle",
        "-",
        "the command the vehicle gets (fsw/command after actuator faults; sim_node's input)",
    ),
)
# What fsw_node reads behind the injector, recorded too (a faulted run replays from them:
# edl_bench.replay): the faulted inputs as delivered, and the frame tick that starts its
# cycle k (EdlEvent 'frame', reason JSON: messages delivered so far per stream). Their log
# time is the recorder's rule (edl_ros.recorder.LogClock: the stamp, never going back on a
# topic), in process too. Not recorded: the radar faults of each cycle (EdlEvent
# 'radar_faults', reason JSON [[name, kind, params], ...]) radar_node waits for.
FAULT_BUS = {"imu": "fault/imu/increment", "radar": "fault/radar/measurement"}
FAULT_BUS["discrete"] = "fault/sensors/discrete"
_BUS = "fault_node"
FAULT_TOPICS += (
    Topic(FAULT_BUS["imu"], "edl_msgs/msg/ImuIncrement", STREAM, _BUS, "as delivered", "imu",
          "with a fault plan: the IMU samples fsw_node got (faulted)"),
    Topic(FAULT_BUS["radar"], "edl_msgs/msg/RadarMeasurement", STREAM, _BUS, "as delivered",
          "radar_antenna", "with a fault plan: the radar outputs fsw_node got (faulted)"),
    Topic(FAULT_BUS["discrete"], "edl_msgs/msg/DiscreteSensors", STREAM, _BUS, "as delivered",
          "-", "with a fault plan: the discrete samples fsw_node got (faulted)"),
    Topic("fault/frame", "edl_msgs/msg/EdlEvent", STREAM, _BUS, "every cycle", "-",
          "with a fault plan: the tick of fsw_node's cycle k (messages delivered so far)"),
)  # fmt: skip
FAULT_CONTROL_TOPICS = (
    Topic("fault/radar", "edl_msgs/msg/EdlEvent", STREAM, "fault_node", "", "", ""),
)


# Real-time pacing (recorded only in a real-time run): each node's timing statistics.
TIMING_TOPICS = (
    Topic(
        "/diagnostics",
        "diagnostic_msgs/msg/DiagnosticArray",
        STREAM,
        "sim_node, fsw_node",
        "1 s of sim time and at the end",
        "-",
        "real time: cycle period and jitter, late commands, overruns, latency, compute time",
    ),
)


# frame_id of each stamped type's header (types with no frame are stamped with "")
FRAMES = {
    "edl_msgs/msg/MultiBodyState": "mci",
    "edl_msgs/msg/ImuIncrement": "imu",
    "edl_msgs/msg/RadarMeasurement": "radar_antenna",
    "edl_msgs/msg/Touchdown": "enu",
    "edl_msgs/msg/NavSolution": "mci",
    "nav_msgs/msg/Odometry": "mci",
}


def by_name(name: str) -> Topic:
    for t in (*TOPICS, *FAULT_TOPICS, *FAULT_CONTROL_TOPICS, *TIMING_TOPICS):
        if t.name == name or t.full == name:
            return t
    raise KeyError(name)


def per_cycle(publishers) -> list[str]:
    """The full names of the streams the given nodes publish once every lock-step cycle (the
    ones a recorder must keep up with, and a bag must hold once per cycle)."""
    return [t.full for t in TOPICS if t.rate == "every cycle" and t.publisher in publishers]
