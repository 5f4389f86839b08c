"""What the bench's DDS traffic costs (`edl benchmark bench`): this host's price of one
message with the bench's DDS profile and QoS, from a stand-alone publisher and readers
(edl_ros.dds_probe, real processes), and the bench's messages and deliveries a cycle at
that price."""

from __future__ import annotations

import json
import subprocess


class DdsProbeError(RuntimeError):
    """The DDS probe could not price a message (a process failed, hung or lost messages)."""


def dds_price(count: int = 1500, size: int = 1000, timeout: float = 120.0) -> dict:
    """What one message costs on this host with the bench's DDS (edl_ros.dds_probe): a
    publisher's CPU per publish to one and to two reader processes, and a reader's CPU per
    message taken (the mean of the three readers), in us; `bytes`: the message's CDR size
    (`size` payload bytes and their framing)."""
    from edl_bench.harness import BIN, DomainLease, bench_env

    lease = DomainLease()
    try:
        env = bench_env(lease.domain_id)
        base = [str(BIN / "python"), "-m", "edl_ros.dds_probe"]
        args = ["--count", str(count), "--size", str(size), "--timeout", str(timeout)]
        pub_us, take_us = {}, []
        for readers in (1, 2):
            subs = [
                subprocess.Popen(
                    [*base, "sub", *args],
                    env=env,
                    stdout=subprocess.PIPE,
                    stderr=subprocess.PIPE,
                    text=True,
                )  # fmt: skip
                for _ in range(readers)
            ]
            outs = []
            try:
                try:
                    pub = subprocess.run(
                        [*base, "pub", *args, "--readers", str(readers)],
                        env=env, capture_output=True, text=True, timeout=timeout + 30.0,
                    )  # fmt: skip
                except subprocess.TimeoutExpired as exc:
                    raise DdsProbeError(
                        f"the DDS probe's publisher ({readers} reader(s)) did not finish in "
                        f"{timeout + 30.0:.0f} s"
                    ) from exc
                for i, p in enumerate(subs):
                    try:
                        out, err = p.communicate(timeout=timeout + 30.0)
                    except subprocess.TimeoutExpired as exc:
                        raise DdsProbeError(
                            f"the DDS probe's reader {i + 1} of {readers} did not finish in "
                            f"{timeout + 30.0:.0f} s after the publisher"
                        ) from exc
                    if p.returncode != 0:
                        raise DdsProbeError(
                            f"the DDS probe's reader {i + 1} of {readers} exited "
                            f"{p.returncode}: {err.strip()[-1500:]}"
                        )
                    outs.append(out)
            finally:  # no reader outlives the probe, whatever failed
                for p in subs:
                    if p.poll() is None:
                        p.kill()
                        p.wait()
            res = [json.loads(o.strip().splitlines()[-1]) for o in [pub.stdout, *outs] if o.strip()]
            p = next((r for r in res if r["role"] == "pub"), None)
            if p is None or "error" in p or pub.returncode != 0:
                raise DdsProbeError(f"the DDS probe's publisher failed: {p or pub.stderr[-500:]}")
            got = [r for r in res if r["role"] == "sub"]
            if len(got) != readers or any(r["taken"] < count for r in got):
                raise DdsProbeError(f"the DDS probe's readers took {[r['taken'] for r in got]}")
            pub_us[readers], nbytes = p["cpu_us_per_publish"], p["bytes"]
            take_us += [r["cpu_us_per_msg"] for r in got]
    finally:
        lease.release()
    return {"publish_us": pub_us, "take_us": sum(take_us) / len(take_us), "bytes": nbytes}


def dds_floor(counts: dict[str, int], cycles: int, readers: dict[str, int], price: dict) -> dict:
    """The bench's messages and deliveries per cycle (`counts`: each topic's messages in the
    bag; `readers`: its readers in the DDS graph at cycle 0, sim_node's result), and the CPU
    per cycle [ms] they cost at `price` (dds_price: a publish to r readers priced on the
    line through its one- and two-reader costs, plus r takes). Topics with no reader known
    are left out."""
    pub, take = price["publish_us"], price["take_us"]
    msgs = deliveries = cpu_us = 0.0
    for topic, n in counts.items():
        r = int(readers.get(topic, 0))
        if r < 1:
            continue
        per = n / cycles
        msgs += per
        deliveries += per * r
        cpu_us += per * (pub[1] + (r - 1) * (pub[2] - pub[1]) + r * take)
    return {"messages": msgs, "deliveries": deliveries, "cpu_ms": cpu_us * 1e-3}


def dds_or_error(
    price, counts: dict[str, int], cycles: int, readers: dict[str, int], tries: int = 2
) -> tuple[dict | None, str | None]:
    """(dds_floor's figures with their "price", None), or (None, the last error) when
    `price()` (dds_price) raised DdsProbeError `tries` times: the price is an aside of the
    bench's figures, and a probe that fails is reported in its place rather than lose the
    figures measured before it."""
    err = None
    for _ in range(tries):
        try:
            cost = price()
        except DdsProbeError as exc:
            err = str(exc)
            continue
        return {"price": cost, **dds_floor(counts, cycles, readers, cost)}, None
    return None, err
