"""The bag written by a second process (edl_bench.bagproc) is the bag the loop's own
process writes, record for record; a writer that fails or dies stops the run with its
error, and the bag keeps what it wrote."""

from __future__ import annotations

import multiprocessing as mp
import os
import signal

import pytest

from edl_bench import bagproc
from edl_bench.inprocess import run_inprocess
from edl_bench.scenario import load_scenario
from edl_ros.bag import read_messages
from sim_node.views import SceneViews

pytestmark = pytest.mark.skipif(not bagproc.available(), reason="no writer process here")


def _records(bag, tolerant=False):
    """Every message in file order: (topic, log time, CDR bytes)."""
    return [(m.topic, m.log_time_ns, bytes(m.data)) for m in read_messages(bag, tolerant=tolerant)]


@pytest.fixture(scope="module")
def drop_local_bag(tmp_path_factory):
    out = tmp_path_factory.mktemp("bagproc") / "bag"
    run_inprocess(load_scenario("drop"), 0, out, bag_process=False)
    return out


@pytest.fixture(scope="module")
def drop_local(drop_local_bag):
    return _records(drop_local_bag)


def test_the_writer_process_writes_the_loops_bag_byte_for_byte(
    drop_local_bag, drop_local, tmp_path
):
    bag = tmp_path / "bag"  # the same directory name: the file's name is in its metadata
    res = run_inprocess(load_scenario("drop"), 0, bag, bag_process=True)
    got = _records(bag)
    assert res["finish_reason"] == "touchdown"
    # every topic, the truth and its views (made in the writer) among them, in one order
    assert len(got) == len(drop_local) > 9 * res["cycles"]
    assert {t for t, _, _ in got} >= {"/edl/truth/state", "/tf", "/edl/viz/markers"}
    assert got == drop_local
    for name in ("bag_0.mcap", "metadata.yaml"):  # and the files themselves
        assert (bag / name).read_bytes() == (drop_local_bag / name).read_bytes(), name


def test_an_error_in_the_writer_stops_the_run_and_the_bag_keeps_what_came_before(
    drop_local, tmp_path, monkeypatch
):
    markers = SceneViews.markers

    def failing(self, truth, stamp, lines):  # runs in the writer process (forked)
        if truth.cycle >= 700:
            raise ValueError(f"marker drawing failed at cycle {truth.cycle}")
        return markers(self, truth, stamp, lines)

    monkeypatch.setattr(SceneViews, "markers", failing)
    bag = tmp_path / "failed"
    with pytest.raises(bagproc.BagWriterError, match="writer.*marker drawing failed at cycle 700"):
        run_inprocess(load_scenario("drop"), 0, bag, bag_process=True)
    got = _records(bag)  # finished over what it held: it reads back without tolerance
    assert 700 * 9 < len(got) < len(drop_local)
    assert got == drop_local[: len(got)]


def test_a_killed_writer_stops_the_run_and_the_bag_reads_back_to_its_last_chunk(
    drop_local, tmp_path
):
    def kill_writer(sim):
        if sim.cycle == 1000:
            (writer,) = [p for p in mp.active_children() if p.name == "edl-bag-writer"]
            os.kill(writer.pid, signal.SIGKILL)

    bag = tmp_path / "killed"
    with pytest.raises(bagproc.BagWriterError, match=r"writer process stopped \(exit code -9\)"):
        run_inprocess(load_scenario("drop"), 0, bag, progress=kill_writer, bag_process=True)
    with pytest.warns(UserWarning):
        got = _records(bag, tolerant=True)
    assert 0 < len(got) < len(drop_local)
    assert got == drop_local[: len(got)]


def test_edl_run_says_the_writer_stopped_and_where_the_bag_is(tmp_path, monkeypatch, capsys):
    from edl_bench import cli

    markers = SceneViews.markers

    def failing(self, truth, stamp, lines):  # in the writer process, forked from this one
        if truth.cycle >= 300:
            raise ValueError("no markers today")
        return markers(self, truth, stamp, lines)

    monkeypatch.setattr(SceneViews, "markers", failing)
    out = tmp_path / "run"
    argv = ["run", "--mode", "inprocess", "--scenario", "drop", "--out", str(out), "--no-report"]
    assert cli.main(argv) == 1
    err = capsys.readouterr().err
    assert "writer process stopped" in err and "no markers today" in err
    assert f"what was recorded is in {out}" in err
    assert 300 * 9 < len(_records(out)) < 400 * 10


def test_a_killed_loop_leaves_a_finished_bag_and_no_writer(tmp_path):
    """The loop's process killed mid-run: its writer finishes the file over what reached
    it (readable without tolerance, metadata.yaml written) and exits."""
    import subprocess
    import sys
    import time

    bag = tmp_path / "bag"
    code = (
        "import sys; from pathlib import Path\n"
        "from edl_bench.inprocess import run_inprocess\n"
        "from edl_bench.scenario import load_scenario\n"
        "def tick(sim):\n"
        "    print(sim.cycle, flush=True)\n"
        "run_inprocess(load_scenario('nominal'), 0, Path(sys.argv[1]), progress=tick)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", code, str(bag)], stdout=subprocess.PIPE, text=True)
    try:
        while int(p.stdout.readline() or -1) < 3000:  # a few thousand cycles in
            assert p.poll() is None, "the run ended before it was killed"
    finally:
        p.kill()
        p.wait()
        p.stdout.close()
    deadline = time.monotonic() + 30.0
    while not (bag / "metadata.yaml").exists() and time.monotonic() < deadline:
        time.sleep(0.2)
    assert (bag / "metadata.yaml").exists(), "the writer did not finish the bag"
    got = _records(bag)
    # what had reached the writer: some of the last cycles were still in the loop's queue
    assert len(got) > 1000 * 9 and {t for t, _, _ in got} >= {"/edl/truth/state", "/tf"}
    ps = "?"
    while ps and time.monotonic() < deadline + 5.0:  # the writer exits once it has sent
        ps = subprocess.run(["pgrep", "-f", str(bag)], capture_output=True, text=True).stdout
        time.sleep(0.1)
    assert ps.strip() == "", f"processes of the killed run remain: {ps}"


def _trace_data(remote: bool, progress=None):
    from edl_bench.bagdata import TraceSink

    trace = TraceSink(start="run")
    run_inprocess(
        load_scenario("drop"), 0, None, trace=trace, bag_process=remote, progress=progress
    )
    return trace.data()


def _same_truth_series(a, b) -> None:
    import dataclasses

    import numpy as np

    for f in dataclasses.fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, dict):
            assert list(x) == list(y), f.name
            for k in x:
                assert x[k].dtype == y[k].dtype and x[k].tobytes() == y[k].tobytes(), (f.name, k)
        elif isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and x.shape == y.shape, f.name
            assert x.tobytes() == y.tobytes(), f.name
        else:
            assert x == y, f.name


def test_a_summary_traced_by_the_second_process_is_the_loops_trace():
    """`edl run --record summary` without a bag: the trace's truth rows are made by the
    second process from each cycle's state (bagproc.RemoteTrace); the run's data equals
    that of the trace made in the loop, row for row and bit for bit."""
    seen = set()

    def look(sim):
        seen.update(p.name for p in mp.active_children())

    local, remote = _trace_data(False), _trace_data(True, progress=look)
    assert "edl-bag-writer" in seen  # the rows were made aside
    assert len(remote.truth.t) == len(local.truth.t) > 1000
    _same_truth_series(local.truth, remote.truth)
    assert remote.events == local.events and remote.phases == local.phases
    assert repr(remote.touchdown) == repr(local.touchdown) and remote.touchdown is not None
    assert [r.cycle for r in remote.radar] == [r.cycle for r in local.radar]
    assert repr(remote.last_truth) == repr(local.last_truth)
    assert list(remote.bodies_last) == list(local.bodies_last)
    assert repr(remote.bodies_last) == repr(local.bodies_last)


def test_an_error_in_the_trace_s_process_stops_the_run_with_it(monkeypatch):
    from sim_node import outputs

    snapshot = outputs.truth_snapshot

    def failing(*args):  # the second process imports it when it starts (forked)
        if args[7] >= 500:
            raise ValueError(f"snapshot failed at cycle {args[7]}")
        return snapshot(*args)

    monkeypatch.setattr(outputs, "truth_snapshot", failing)
    with pytest.raises(bagproc.BagWriterError, match="trace's process stopped.*cycle 500"):
        _trace_data(True)


def test_a_trace_from_mortar_fire_stays_in_the_loop():
    """The Monte Carlo's trace starts at the cycle the flight software fires the mortar:
    its snapshot is built at the event, from the sim, so it is not made aside."""
    from edl_bench import cores
    from edl_bench.bagdata import TraceSink

    sim = cores.make_sim(load_scenario("drop"), 0)
    with pytest.raises(ValueError, match="'run' or 'entry', not 'mortar_fire'"):
        bagproc.RemoteTrace(TraceSink(start="mortar_fire"), sim)
