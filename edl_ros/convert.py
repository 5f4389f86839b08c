"""Contract dataclasses <-> the CDR bytes of their messages: the bench's one converter.

Generic: edl_ros.cdr walks each message definition (msgs/msg/*.msg and the standard ones
installed in the venv) and maps fields to the dataclass attributes of the same names
(edl_core.contract), vectors to numpy arrays; nothing here is written per message. The
bench's nodes publish these bytes (rclpy publishes raw CDR as it is) and decode what they
receive with the same codec; the in-process runner writes the same bytes to its bag; so
both produce byte-identical payloads. ROS-free (no rclpy import).

Stamps: header.stamp = clock_epoch + t, computed in integer nanoseconds so that a time on
the cycle grid is exact (sim time never starts at zero); frame_id from topics.FRAMES.

Length: the codec's exact body, then zero padding to a multiple of 4 bytes. That is how a
raw payload comes out of rmw_fastrtps at the receiving end (measured: every message the
recorder took raw from DDS was our bytes plus 0-3 zero bytes to a multiple of 4), so the
bench's bags and the in-process bags hold the same bytes; rosbags and mcap-ros2-support
accept that final padding.
"""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

from edl_core import contract as c
from edl_core import views as v

from .cdr import Codec, codec, normalize_padding
from .topics import FRAMES, Topic

# message type -> contract dataclass
CLASSES: dict[str, type] = {
    "edl_msgs/msg/MultiBodyState": c.Truth,
    "edl_msgs/msg/BodyState": c.BodyTruth,
    "edl_msgs/msg/LineState": c.LineTruth,
    "edl_msgs/msg/ImuIncrement": c.ImuSample,
    "edl_msgs/msg/DiscreteSensors": c.DiscreteSample,
    "edl_msgs/msg/RadarMeasurement": c.RadarOut,
    "edl_msgs/msg/RadarBeam": c.RadarBeamOut,
    "edl_msgs/msg/VehicleCommand": c.Command,
    "edl_msgs/msg/EdlEvent": c.Event,
    "edl_msgs/msg/EdlPhase": c.Phase,
    "edl_msgs/msg/Touchdown": c.Touchdown,
    "edl_msgs/msg/SimStatus": c.Status,
    "edl_msgs/msg/NavSolution": c.NavSolution,
    # standard messages published as views (edl_core.views)
    "std_msgs/msg/Header": v.Header,
    "geometry_msgs/msg/Transform": v.Transform,
    "geometry_msgs/msg/TransformStamped": v.TransformStamped,
    "tf2_msgs/msg/TFMessage": v.Transforms,
    "geometry_msgs/msg/Pose": v.Pose,
    "geometry_msgs/msg/PoseWithCovariance": v.PoseWithCovariance,
    "geometry_msgs/msg/Twist": v.Twist,
    "geometry_msgs/msg/TwistWithCovariance": v.TwistWithCovariance,
    "nav_msgs/msg/Odometry": v.Odometry,
    "std_msgs/msg/ColorRGBA": v.Color,
    "builtin_interfaces/msg/Duration": v.Duration,
    "sensor_msgs/msg/CompressedImage": v.CompressedImage,
    "visualization_msgs/msg/UVCoordinate": v.UVCoordinate,
    "visualization_msgs/msg/MeshFile": v.MeshFile,
    "visualization_msgs/msg/Marker": v.Marker,
    "visualization_msgs/msg/MarkerArray": v.MarkerArray,
}
CLOCK = "rosgraph_msgs/msg/Clock"


def stamp_ns(epoch: float, t: float) -> int:
    """ROS time [ns] of sim time t [s] after the epoch [s]: int(round(epoch * 1e9)) +
    int(round(t * 1e9)), the epoch's part kept per epoch (a run stamps a dozen messages a
    cycle against one epoch)."""
    e = _EPOCH_NS.get(epoch)
    if e is None:
        if len(_EPOCH_NS) > 64:  # a bound for a long-lived process of many runs
            _EPOCH_NS.clear()
        e = _EPOCH_NS[epoch] = int(round(epoch * 1e9))
    return e + int(round(t * 1e9))


_EPOCH_NS: dict[float, int] = {}


def codec_of(type_name: str) -> Codec:
    k = _CODECS.get(type_name)
    if k is None:  # edl_ros.cdr.codec caches too, but its key costs more than a message
        k = _CODECS[type_name] = codec(type_name, classes=CLASSES)
    return k


_CODECS: dict[str, Codec] = {}


def _pad4(data: bytes) -> bytes:
    n = -len(data) & 3
    return data + _ZEROS[n] if n else data


_ZEROS = (b"", b"\0", b"\0\0", b"\0\0\0")


def encode(
    type_name: str, obj: Any, epoch: float, t: float | None = None, frame_id: str | None = None
) -> bytes:
    """CDR bytes of a contract object: a type with a header is stamped at epoch + t (the
    object's own `t` unless given: views such as Odometry have none) in the type's frame
    (topics.FRAMES) unless `frame_id` is given; a type without one (Clock, TFMessage,
    MarkerArray) carries its times inside."""
    k = codec_of(type_name)
    if not k.has_header:
        return _pad4(k.encode(obj))
    stamp = stamp_ns(epoch, obj.t if t is None else t)
    frame = FRAMES.get(type_name, "") if frame_id is None else frame_id
    return _pad4(k.encode(obj, stamp_ns=stamp, frame_id=frame))


def canonical(type_name: str, data: bytes) -> bytes:
    """The bench's canonical bytes of a payload produced elsewhere (padding zeroed, the
    final padding to a multiple of 4)."""
    return _pad4(normalize_padding(type_name, data))


def decode(type_name: str, data: bytes) -> Any:
    """The contract object (or a record, for types without one) of CDR bytes."""
    return codec_of(type_name).decode(data)


def decode_stamped(type_name: str, data: bytes) -> tuple[Any, int]:
    """(contract object, header stamp [ns]) of CDR bytes of a stamped type."""
    obj, stamp, _frame = codec_of(type_name).decode_with_header(data)
    return obj, int(stamp)


def decode_framed(type_name: str, data: bytes) -> tuple[Any, str]:
    """(contract object, header frame_id) of CDR bytes of a stamped type."""
    obj, _stamp, frame = codec_of(type_name).decode_with_header(data)
    return obj, str(frame)


def clock_ns(data: bytes) -> int:
    """The time [ns] a rosgraph_msgs/Clock carries."""
    return int(codec_of(CLOCK).decode(data).clock)


def clock(epoch: float, t: float) -> bytes:
    """rosgraph_msgs/Clock at sim time t."""
    return _pad4(codec_of(CLOCK).encode(SimpleNamespace(clock=stamp_ns(epoch, t))))


def encode_on(topic: Topic, obj: Any, epoch: float, t: float | None = None) -> bytes:
    return encode(topic.type, obj, epoch, t)
