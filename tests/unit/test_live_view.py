"""The live view's server opens only once every topic is added (edl_ros.live.LiveView.start):
foxglove-sdk races a channel created while a client is connected, and that client may
never get the channel's messages (the live tests lost /clock and the markers so, about 1
run in 10 under load, before this)."""

from __future__ import annotations

import socket
import sys
import threading
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import _live  # noqa: E402

from edl_ros.live import LiveView  # noqa: E402
from edl_ros.topics import TOPICS  # noqa: E402


def _refused(port: int) -> bool:
    with socket.socket() as s:
        s.settimeout(1.0)
        return s.connect_ex(("127.0.0.1", port)) != 0


def test_a_client_early_gets_every_channel_and_a_late_topic_is_refused():
    port = _live.free_port()
    got = {}
    client = threading.Thread(target=lambda: got.update(_live.collect(port, limit_s=8.0)))
    client.start()  # retries until the server is up, as a Foxglove app left open would
    view = LiveView(port)
    try:
        for t in TOPICS:
            view.add_topic(t.full, t.type, latched=t.qos.durability == "transient_local")
            time.sleep(0.005)  # the window a connected client would fall into
        assert _refused(port)  # nothing listens before start
        assert view.wait_for_client(20.0)
        assert view.subscribed_topics() == {t.full for t in TOPICS}
        with pytest.raises(RuntimeError, match="added after the server started"):
            view.add_topic("/edl/late", "std_msgs/msg/String")
        for k in range(5):
            for t in TOPICS:
                view.log(t.full, b"\x00\x01\x00\x00" + bytes(8), 10**9 + k)
    finally:
        view.close()
        client.join()
    assert {t: len(v) for t, v in got["messages"].items()} == {t.full: 5 for t in TOPICS}


def test_a_late_client_gets_the_latched_history_once_and_no_missed_stream():
    """Latched topics (transient-local) are repeated to a client that subscribes after
    they were logged; what is logged once its subscriptions are in force reaches it once,
    not again from the repeat, however late the repeat runs; a stream's past is gone."""
    port = _live.free_port()
    view = LiveView(port)
    latched = next(t for t in TOPICS if t.qos.durability == "transient_local")
    stream = next(t for t in TOPICS if t.qos.durability != "transient_local")
    for t in (latched, stream):
        view.add_topic(t.full, t.type, latched=t is latched)
    view.start()
    early = [b"\x00\x01\x00\x00" + bytes([k]) * 8 for k in range(3)]
    for k, d in enumerate(early):
        view.log(latched.full, d, 10**9 + k)
        view.log(stream.full, d, 10**9 + k)
    got = {}
    client = threading.Thread(target=lambda: got.update(_live.collect(port, limit_s=6.0)))
    client.start()
    try:
        assert view.wait_for_client(20.0)
        late = [b"\x00\x01\x00\x00" + bytes([9 - k]) * 8 for k in range(2)]
        for k, d in enumerate(late):
            view.log(latched.full, d, 2 * 10**9 + k)
            view.log(stream.full, d, 2 * 10**9 + k)
        time.sleep(1.0)  # the repeat (0.4 s after the subscription) has run
    finally:
        view.close()
        client.join()
    rx = {t: [d for _, d in v] for t, v in got["messages"].items()}
    assert sorted(rx[latched.full]) == sorted(early + late)
    assert rx[stream.full] == late
