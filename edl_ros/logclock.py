"""The recorder's log-time rule (edl_ros.recorder's module doc), ROS-free, so the
in-process runner logs what it writes exactly as the bench's recorder would: the stamp of
a stamped message, else the latest /clock, never going back on a topic."""

from __future__ import annotations

import struct
from typing import Any

from edl_ros.bag import field_types, normalize_type
from edl_ros.msgdef import load

CLOCK_TYPE = "rosgraph_msgs/msg/Clock"
_STAMPED_FIRST = ("std_msgs/msg/Header", "builtin_interfaces/msg/Time")


def stamp_from_cdr(data: bytes, offset: int = 4) -> int:
    """Sim time (ns) of a CDR message whose first field is a Header/Time (at `offset`: 8
    for the first element of a leading sequence of them); 0 if too short or empty."""
    if len(data) < offset + 8:
        return 0
    if offset == 8 and not any(data[4:8]):
        return 0  # an empty sequence: no element, no stamp
    fmt = "<iI" if data[1] & 1 else ">iI"
    sec, nsec = struct.unpack_from(fmt, data, offset)
    return sec * 1_000_000_000 + nsec


class LogClock:
    """Chooses every message's log time (see module doc); pure, no ROS."""

    def __init__(self, share_roots: Any = None) -> None:
        self._share_roots = share_roots
        self._stamped: dict[str, int] = {}  # type -> offset of its stamp (0: none)
        self.clock_ns = 0
        self._last: dict[str, int] = {}

    def stamped(self, msg_type: str) -> int:
        """Offset of the type's stamp in its CDR bytes (see the module doc), 0 if none."""
        if msg_type not in self._stamped:
            self._stamped[msg_type] = self._stamp_offset(msg_type)
        return self._stamped[msg_type]

    def _stamp_offset(self, msg_type: str) -> int:
        fields = field_types(msg_type, self._share_roots)
        if not fields:
            return 0
        if fields[0][0] in _STAMPED_FIRST:
            return 4
        first = load(msg_type, self._share_roots)[normalize_type(msg_type)].fields[0]
        if first.array == "seq" and first.is_message:
            inner = field_types(first.base, self._share_roots)
            if inner and inner[0][0] in _STAMPED_FIRST:
                return 8
        return 0

    def on_clock(self, ns: int) -> None:
        self.clock_ns = max(self.clock_ns, int(ns))

    def log_time(self, topic: str, msg_type: str, data: bytes) -> int:
        """The log time for this message, or 0 when no time is known yet."""
        offset = self.stamped(msg_type)
        t = stamp_from_cdr(data, offset) if offset else 0
        if t <= 0:
            t = self.clock_ns
        t = max(t, self._last.get(topic, 0))
        if t > 0:
            self._last[topic] = t
        return t
