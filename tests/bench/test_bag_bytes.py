"""Bag bytes: exact CDR in both modes, reproducible byte for byte.

For the `drop` scenario flown on the bench (real DDS processes) and twice in process with
the same seed: every message of every topic is canonical (its padding bytes are zero and
nothing follows the body but the zero padding to a multiple of 4, as DDS delivers raw
payloads), decodes in two independent readers (rosbags, mcap-ros2-support), and the
payloads are byte-identical between the two in-process runs and between bench and
in-process."""

from __future__ import annotations

import warnings
from collections import defaultdict
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader

from edl_ros import convert
from edl_ros.bag import read_messages
from edl_ros.topics import TOPICS

with warnings.catch_warnings():
    warnings.simplefilter("ignore", DeprecationWarning)
    from mcap_ros2.reader import read_ros2_messages

TYPES = {t.full: t.type for t in TOPICS}


def _payloads(bag: Path) -> dict[str, list[bytes]]:
    out: dict[str, list[bytes]] = defaultdict(list)
    for m in read_messages(bag, decode=False):
        out[m.topic].append(m.data)
    return out


@pytest.fixture(scope="module")
def bags(drop_bench, drop_inprocess, drop_inprocess_again):
    return {
        "bench": _payloads(drop_bench),
        "inprocess": _payloads(drop_inprocess),
        "inprocess_again": _payloads(drop_inprocess_again),
        "dirs": (drop_bench, drop_inprocess),
    }


def test_every_topic_is_recorded_in_both_modes(bags):
    assert set(bags["bench"]) == set(bags["inprocess"]) == set(TYPES)


@pytest.mark.parametrize("mode", ["bench", "inprocess"])
def test_every_message_is_canonical_cdr(bags, mode):
    """Zero padding everywhere and no trailing bytes beyond the final zero padding: the
    bytes are what re-encoding their decoded values gives."""
    for topic, payloads in bags[mode].items():
        bad = [i for i, d in enumerate(payloads) if convert.canonical(TYPES[topic], d) != d]
        assert not bad, f"{mode} {topic}: {len(bad)} non-canonical messages, first #{bad[0]}"
        assert all(len(d) % 4 == 0 for d in payloads), topic


def test_same_seed_in_process_gives_byte_identical_payloads(bags):
    a, b = bags["inprocess"], bags["inprocess_again"]
    for topic in a:
        assert a[topic] == b[topic], topic


def test_bench_and_in_process_payloads_are_byte_identical(bags):
    a, b = bags["inprocess"], bags["bench"]
    for topic in a:
        diff = sum(x != y for x, y in zip(a[topic], b[topic], strict=False))
        assert len(a[topic]) == len(b[topic]) and diff == 0, f"{topic}: {diff} differ"


@pytest.mark.parametrize("which", [0, 1], ids=["bench", "inprocess"])
def test_both_independent_readers_decode_every_message(bags, which):
    bag = bags["dirs"][which]
    n_rosbags = defaultdict(int)
    with AnyReader([bag]) as reader:
        for conn, _t, raw in reader.messages():
            reader.deserialize(raw, conn.msgtype)  # raises on any size mismatch
            n_rosbags[conn.topic] += 1
    n_mcap = defaultdict(int)
    for m in read_ros2_messages(str(next(bag.glob("*.mcap")))):
        n_mcap[m.channel.topic] += 1
    want = {t: len(p) for t, p in bags["bench" if which == 0 else "inprocess"].items()}
    assert dict(n_rosbags) == dict(n_mcap) == want


def test_the_wait_set_executor_gives_the_same_bytes(tmp_path_factory, bags, monkeypatch):
    """The bench's processes spin the EventsExecutor by default; with the wait-set one
    (EDL_EXECUTOR=single, edl_ros.executors) every payload is the same (and the default
    run above really used the events kind: the variable is unset or 'events' there)."""
    from _bench import run_scenario

    from edl_ros import executors

    assert executors.kind() == "events"
    monkeypatch.setenv("EDL_EXECUTOR", "single")
    single = _payloads(run_scenario(tmp_path_factory, "drop", "bench"))
    assert set(single) == set(bags["bench"])
    for topic, data in bags["bench"].items():
        assert single[topic] == data, topic


def test_an_unknown_executor_kind_is_refused(monkeypatch):
    from edl_ros import executors

    monkeypatch.setenv("EDL_EXECUTOR", "multi")
    with pytest.raises(ValueError, match="EDL_EXECUTOR='multi'"):
        executors.kind()


def test_the_recorder_spins_the_wait_set_executor_unless_told(monkeypatch, tmp_path):
    """The recorder's kind is its own (edl_ros.executors: why): the wait-set one whatever
    EDL_EXECUTOR says, EDL_RECORDER_EXECUTOR to change it, a bad value refused by name
    before any process starts."""
    from edl_bench.launcher import BenchError, run_bench
    from edl_bench.scenario import load_scenario
    from edl_ros import executors

    monkeypatch.delenv("EDL_RECORDER_EXECUTOR", raising=False)
    monkeypatch.setenv("EDL_EXECUTOR", "events")
    assert executors.recorder_kind() == "single"
    monkeypatch.setenv("EDL_RECORDER_EXECUTOR", "events")
    assert executors.recorder_kind() == "events"
    monkeypatch.setenv("EDL_RECORDER_EXECUTOR", "multi")
    with pytest.raises(BenchError, match="EDL_RECORDER_EXECUTOR='multi'"):
        run_bench(load_scenario("drop"), 0, tmp_path / "run")
    assert not (tmp_path / "run").exists()
