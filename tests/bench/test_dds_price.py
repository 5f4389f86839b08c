"""`edl benchmark bench`'s price of one DDS message (edl_ros.dds_probe, real processes over
the bench's DDS) and the floor it puts under the bench's CPU (edl_bench.benchmark.dds_floor).
They measure; no figure is judged here (speed is the benchmark's, not a test's)."""

from __future__ import annotations

import math

import pytest

from edl_bench.bench_dds import dds_floor, dds_price


def test_the_probe_prices_a_publish_and_a_take_with_real_readers():
    p = dds_price(count=200, size=500, timeout=60.0)
    assert set(p["publish_us"]) == {1, 2} and p["bytes"] == 500 + 16  # + the CDR framing
    for v in (*p["publish_us"].values(), p["take_us"]):
        assert math.isfinite(v) and v > 0.0


def test_the_floor_counts_each_message_once_and_each_reader_once():
    price = {"publish_us": {1: 60.0, 2: 90.0}, "take_us": 100.0}
    counts = {"/clock": 100, "/edl/truth/state": 100, "/edl/fsw/odom": 50, "/edl/unread": 7}
    readers = {"/clock": 1, "/edl/truth/state": 2, "/edl/fsw/odom": 3}
    f = dds_floor(counts, 100, readers, price)
    assert f["messages"] == pytest.approx(2.5)  # the unread topic is left out
    assert f["deliveries"] == pytest.approx(1 + 2 + 1.5)
    # 1 x (60 + 100) + 1 x (90 + 200) + 0.5 x (120 + 300): three readers on the line
    assert f["cpu_ms"] == pytest.approx((160 + 290 + 210) * 1e-3)
