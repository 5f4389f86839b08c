"""A run from a checkpoint against the run that wrote it, read with the independent mcap
reader (not the rig's own edl_ros.bag), for the integration and bench tiers."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

from mcap.reader import make_reader


def messages(bag: Path) -> dict[str, list[tuple[int, bytes]]]:
    """Topic -> [(log time ns, payload)] in file order."""
    out: dict[str, list[tuple[int, bytes]]] = defaultdict(list)
    for f in sorted(Path(bag).glob("*.mcap")):
        with open(f, "rb") as fh:
            for _schema, ch, msg in make_reader(fh).iter_messages(log_time_order=False):
                out[ch.topic].append((msg.log_time, bytes(msg.data)))
    return out


def assert_tail_equal(original: Path, tail: Path) -> None:
    """The tail's messages are the original's from the tail's first /clock on, log times
    and bytes, except what a run sends once at its own start (/tf_static, its RUNNING
    status)."""
    a, b = messages(original), messages(tail)
    t0 = b["/clock"][0][0]
    del b["/tf_static"]
    b["/edl/sim/status"] = b["/edl/sim/status"][1:]
    a = {k: [m for m in v if m[0] >= t0] for k, v in a.items() if k != "/tf_static"}
    a = {k: v for k, v in a.items() if v}  # topics silent in the tail
    assert set(a) == set(b)
    for topic in a:
        assert len(a[topic]) == len(b[topic]), topic
        assert a[topic] == b[topic], f"{topic}: the tail differs"
