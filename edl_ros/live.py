"""The live view: the running bench served to Foxglove over its WebSocket protocol
(foxglove-sdk), as the raw CDR the bench records. ROS-free (no rclpy): the in-process runner
feeds it directly, and on the bench a bridge node (edl_ros.live_bridge) feeds it what it
receives from DDS.

Every topic of the table is advertised with its `ros2msg` schema (the same text as in the
bags), so Foxglove decodes the messages as it decodes a bag, and the shipped layout
(config/foxglove/edl.json) works on both. The server also broadcasts the sim time of each
/clock (Foxglove's clock follows the sim). Latched topics (transient-local: /tf_static,
phase, events, status) are sent again to a client that subscribes late: without
/tf_static a late client would have no fixed frames. The server tells of a subscription
before it takes effect, so the repeat goes out a moment later, from a helper thread, and
`wait_for_client` returns once the client's subscriptions have settled. The server opens
only once every topic is added (`start`, or the first `wait_for_client` or `log`).

    live = LiveView(8765)                  # ws://127.0.0.1:8765, subprotocol foxglove.sdk.v1
    live.add_topic("/edl/truth/state", "edl_msgs/msg/MultiBodyState", latched=False)
    live.start()                           # optional: open it now (else at the first use)
    live.wait_for_client(30.0)             # optional: hold the start until Foxglove is there
    live.log("/edl/truth/state", cdr, log_time_ns)
    live.close()
"""

from __future__ import annotations

import threading
import time
from collections import defaultdict

import foxglove
from foxglove import Channel, Schema
from foxglove.websocket import Capability, ServerListener

from .bag.schema import message_definition, normalize_type

DEFAULT_PORT = 8765
# the latched messages kept per topic for late subscribers (events keep their history)
_KEEP = 200
# [s] a margin: a subscription is taken to be in force this long after the server announced
# it, and a client's burst of subscriptions to be over after this long without a new one
_SETTLE = 0.4
# [s] a client that subscribes to some channels only (the Foxglove app: those its panels
# show) is taken to be done after this long without a new subscription; one that takes
# every channel is done once they are all in force (a client starved on a loaded machine
# can pause longer than _SETTLE between two subscriptions: the live test lost a topic so)
_PARTIAL_QUIET = 2.0
# [s] at close, with a client connected: the server's send queues drain this long before it
# stops (the last messages of a run, sim/touchdown and the final status, were sometimes
# cut off on a loaded machine)
_LINGER = 1.0


class _Listener(ServerListener):
    def __init__(self, view: LiveView):
        self.view = view

    def on_subscribe(self, client, channel) -> None:
        self.view._subscribed(channel.topic)


class LiveView:
    """A Foxglove WebSocket server carrying the bench's topics as CDR."""

    def __init__(self, port: int = DEFAULT_PORT, host: str = "127.0.0.1", name: str = "edl-bench"):
        self._channels: dict[str, Channel] = {}
        # latched messages kept per topic: (cdr, log time [ns], when logged [monotonic s])
        self._latched: dict[str, list[tuple[bytes, int, float]]] = defaultdict(list)
        self._latched_topics: set[str] = set()
        self._lock = threading.Lock()
        self.client_seen = threading.Event()
        self._pending: list[tuple[str, float]] = []  # (topic, when it was subscribed)
        self._wake = threading.Event()
        self._last_subscribe = 0.0
        self._subscribed_topics: set[str] = set()
        self._closed = False
        self.messages = 0
        threading.Thread(target=self._resend, name="live-latched", daemon=True).start()
        self._server_args = {
            "name": name,
            "host": host,
            "port": port,
            "capabilities": [Capability.Time],
            "server_listener": _Listener(self),
            "supported_encodings": ["cdr"],
        }
        self.server = None  # started by start(), once every topic is added

    def start(self) -> None:
        """Open the server (idempotent; wait_for_client and log call it). Every topic is
        added before: foxglove-sdk (0.30.3) races a channel created while a client is
        connected, which may then be told the channel's id before the server knows it
        ("attempted to subscribe to unknown channel"). That client never gets the
        channel's messages: the live tests lost /clock and the markers so, under load."""
        if self.server is None:
            self.server = foxglove.start_server(**self._server_args)

    @property
    def port(self) -> int:
        """The server's port (the one asked for until it starts; a port of 0 starts it)."""
        if self.server is None and self._server_args["port"] == 0:
            self.start()
        return int(self.server.port if self.server is not None else self._server_args["port"])

    @property
    def url(self) -> str:
        return f"ws://127.0.0.1:{self.port}"

    def add_topic(self, topic: str, msg_type: str, latched: bool = False) -> None:
        if self.server is not None:
            raise RuntimeError(
                f"live view: topic {topic} added after the server started (add every topic "
                "first: a channel created while a client is connected may never reach it)"
            )
        full = normalize_type(msg_type)
        schema = Schema(name=full, encoding="ros2msg", data=message_definition(full).encode())
        self._channels[topic] = Channel(topic, schema=schema, message_encoding="cdr")
        if latched:
            self._latched_topics.add(topic)

    def log(self, topic: str, data: bytes, log_time_ns: int) -> None:
        if self.server is None:
            self.start()
        ch = self._channels.get(topic)
        if ch is None:
            return
        data = bytes(data)
        if topic in self._latched_topics:
            with self._lock:
                kept = self._latched[topic]
                kept.append((data, int(log_time_ns), time.monotonic()))
                del kept[:-_KEEP]
        ch.log(data, log_time=int(log_time_ns))
        self.messages += 1
        if topic == "/clock":
            self.server.broadcast_time(int(log_time_ns))

    def _subscribed(self, topic: str) -> None:
        with self._lock:
            now = time.monotonic()
            self._pending.append((topic, now))
            self._subscribed_topics.add(topic)
            self._last_subscribe = now
        self.client_seen.set()
        self._wake.set()

    def _resend(self) -> None:
        """Repeat the latched messages of newly subscribed topics, once in force: those
        logged before the subscription was surely in force (_SETTLE after it was told),
        which it may have missed. Later ones reached it: they are not repeated, however
        late this thread runs on a loaded machine."""
        while not self._closed:
            self._wake.wait()
            self._wake.clear()
            time.sleep(_SETTLE)
            with self._lock:
                subs, self._pending = self._pending, []
                again = [
                    (t, [(d, ns) for d, ns, at in self._latched.get(t, ()) if at < t0 + _SETTLE])
                    for t, t0 in subs
                ]
            for topic, kept in again:  # to every subscriber: a repeat of latched data is harmless
                ch = self._channels.get(topic)
                for data, t in kept:
                    if not self._closed:
                        ch.log(data, log_time=t)

    def subscribed_topics(self) -> set[str]:
        """The topics a client has subscribed to so far."""
        with self._lock:
            return set(self._subscribed_topics)

    def wait_for_client(self, timeout_s: float) -> bool:
        """Block until a client subscribed (True) and its subscriptions settled (every
        channel subscribed and in force, or _PARTIAL_QUIET without a new subscription), or
        until the timeout (False)."""
        self.start()
        end = time.monotonic() + timeout_s
        if not self.client_seen.wait(timeout_s):
            return False
        while True:
            with self._lock:
                quiet = time.monotonic() - self._last_subscribe
                every = self._subscribed_topics >= set(self._channels)
            if (every and quiet >= _SETTLE) or quiet >= _PARTIAL_QUIET:
                return True
            if time.monotonic() > end:
                return True
            time.sleep(0.05)

    def close(self) -> None:
        if self.client_seen.is_set():
            time.sleep(_LINGER)
        self._closed = True
        self._wake.set()
        for ch in self._channels.values():
            ch.close()
        if self.server is not None:
            self.server.stop()
