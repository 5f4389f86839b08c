"""`edl benchmark bench`'s price of one DDS message (edl_ros.dds_probe, real processes over
the bench's DDS) and the floor it puts under the bench's CPU (edl_bench.benchmark.dds_floor).
They measure; no figure is judged here (speed is the benchmark's, not a test's)."""

from __future__ import annotations

import math

import pytest

from edl_bench.bench_dds import DdsProbeError, dds_floor, dds_or_error, dds_price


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


def test_a_reader_stops_once_the_publisher_has_gone_quiet():
    """A reader that took messages and then none for IDLE_S stops (a lossy or short
    publisher does not hold it to its deadline): 50 timed messages against a reader told
    to wait for 1500 and up to 60 s; it reports the 150 it took within seconds."""
    import json
    import subprocess
    import time

    from edl_bench.harness import BIN, DomainLease, bench_env
    from edl_ros.dds_probe import IDLE_S, WARM

    lease = DomainLease()
    try:
        env = bench_env(lease.domain_id)
        base = [str(BIN / "python"), "-m", "edl_ros.dds_probe"]
        sub = subprocess.Popen(
            [*base, "sub", "--count", "1500", "--timeout", "60"],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )  # fmt: skip
        try:
            pub = subprocess.run(
                [*base, "pub", "--count", "50", "--timeout", "60"],
                env=env, capture_output=True, text=True, timeout=90,
            )  # fmt: skip
            t0 = time.monotonic()
            out, err = sub.communicate(timeout=60)
            waited = time.monotonic() - t0
        finally:
            if sub.poll() is None:
                sub.kill()
                sub.wait()
    finally:
        lease.release()
    assert pub.returncode == 0, pub.stderr[-800:]
    assert sub.returncode == 0, err[-800:]
    got = json.loads(out.strip().splitlines()[-1])
    assert got["taken"] == 50 + WARM, got
    assert waited < IDLE_S + 10.0, waited  # not its 60 s deadline


def test_a_failing_probe_is_reported_in_the_prices_place():
    """dds_or_error: a probe that fails once is tried again; one that fails every time
    gives no price and its last error, so `edl benchmark bench` keeps the figures it had
    measured and says why the price is missing."""
    price = {"publish_us": {1: 60.0, 2: 90.0}, "take_us": 100.0, "bytes": 1016}
    calls = []

    def flaky():
        calls.append(1)
        if len(calls) == 1:
            raise DdsProbeError("the DDS probe's reader 1 of 2 exited 1: hung")
        return price

    def broken():
        raise DdsProbeError("the DDS probe's readers took [1500, 1212]")

    dds, err = dds_or_error(flaky, {"/clock": 10}, 10, {"/clock": 1})
    assert err is None and dds["price"] is price and dds["messages"] == pytest.approx(1.0)
    assert len(calls) == 2
    dds, err = dds_or_error(broken, {"/clock": 10}, 10, {"/clock": 1})
    assert dds is None and err == "the DDS probe's readers took [1500, 1212]"
