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
