"""Bad input and failing nodes on the real bench: clear errors, no stray processes, and
nothing already recorded is lost."""

from __future__ import annotations

import os
import signal
import subprocess
import time
import uuid
from pathlib import Path

import pytest
from _bench import EDL, REPO, run_edl
from _sockets import role
from _sockets import tagged_pids as _tagged_pids

from edl_bench import shm
from edl_ros.bag import read_messages


def _start(tmp_path: Path, tag: str, extra: list[str] | None = None) -> subprocess.Popen:
    env = dict(os.environ, EDL_TEST_TAG=tag)
    return subprocess.Popen(
        [str(EDL), "run", "--scenario", "drop", "--out", str(tmp_path / "run"), *(extra or [])],
        env=env,
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _wait_for(tag: str, name: str, timeout: float = 60.0) -> int:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        for pid, argv in _tagged_pids(tag).items():
            if role(argv) == name:
                return pid
        time.sleep(0.1)
    raise AssertionError(f"{name} never started")


def _wait_running(out: Path, timeout: float = 60.0) -> None:
    """Until the lock-step has produced a few hundred cycles into the bag."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        mc = list(out.glob("*.mcap"))
        if mc and mc[0].stat().st_size > 1_500_000:
            return
        time.sleep(0.1)
    raise AssertionError("the bench never got going")


def test_a_node_that_dies_is_named_and_nothing_recorded_is_lost(tmp_path):
    """... and the shared memory the killed process held is removed at teardown (its
    segment would otherwise stay in /dev/shm for good)."""
    tag = uuid.uuid4().hex
    p = _start(tmp_path, tag)
    pid = _wait_for(tag, "fsw_node")
    _wait_running(tmp_path / "run")
    held = shm.held(pid)
    os.kill(pid, signal.SIGKILL)
    out, err = p.communicate(timeout=120)
    assert p.returncode != 0
    assert "fsw_node" in err, err
    time.sleep(0.5)
    assert _tagged_pids(tag) == {}, "stray processes left behind"
    msgs = list(read_messages(tmp_path / "run"))  # closed cleanly: reads without tolerance
    truth = [m for m in msgs if m.topic == "/edl/truth/state"]
    assert len(truth) > 100
    segments = [b for b in held if not b.startswith("fastrtps_port")]
    assert len(segments) == 1, held  # its participant's data segment
    # its discovery and data ports in the run's domain (its flow port, 7000..7399, is
    # shared by all domains and reused by name: left alone)
    ports = [b for b in held if b.startswith("fastrtps_port") and int(b[13:]) >= shm.PORT_BASE]
    assert ports, held
    busy = shm.in_use()  # (a later run may have leased that domain since)
    mine = {f for b in segments + ports for f in (b, f"{b}_el", f"{b}_sl", f"sem.{b}_mutex")}
    left = sorted(f for f in os.listdir(shm.SHM_DIR) if f in mine and f not in busy)
    assert left == [], f"the killed fsw_node's shared memory is still there: {left}"


def test_a_stalled_lock_step_names_the_topic(tmp_path):
    tag = uuid.uuid4().hex
    p = _start(tmp_path, tag, ["--timeout", "3"])
    pid = _wait_for(tag, "radar_node")
    _wait_running(tmp_path / "run")
    os.kill(pid, signal.SIGSTOP)  # alive but silent: the sim waits for fsw/command
    try:
        out, err = p.communicate(timeout=120)
    finally:
        try:
            os.kill(pid, signal.SIGCONT)
        except ProcessLookupError:
            pass
    assert p.returncode != 0
    assert "lock-step stalled" in err and "fsw/command" in err, err
    # and where the other processes stood: their last log lines
    assert "fsw_node log tail:" in err and "recorder log tail:" in err, err
    time.sleep(0.5)
    assert _tagged_pids(tag) == {}
    assert len([m for m in read_messages(tmp_path / "run") if m.topic == "/edl/truth/state"]) > 100


def _set(path: tuple, value):
    def edit(d):
        for k in path[:-1]:
            d = d[k]
        d[path[-1]] = value

    return edit


def _drop(path: tuple):
    def edit(d):
        for k in path[:-1]:
            d = d[k]
        del d[path[-1]]

    return edit


@pytest.mark.parametrize(
    "edit,key,reason",
    [
        (
            _set(("lines", "riser", "stiffness", "value"), -60000.0),
            "lines.riser.stiffness",
            "must be > 0",
        ),
        (_set(("parts", "lander", "mass", "value"), 0.0), "parts.lander.mass", "must be > 0"),
        (_set(("junction", "mass", "unit"), "g"), "junction.mass", "unit must be 'kg'"),
        (_set(("junction", "mass", "value"), "heavy"), "junction.mass", "must be a number"),
        (_drop(("lines", "bridle", "damping")), "lines.bridle.damping", "missing"),
        (_set(("lines", "riser", "colour"), "red"), "lines.riser.colour", "unknown key"),
    ],
)
def test_a_bad_parameter_file_is_refused_before_anything_runs(tmp_path, edit, key, reason):
    import yaml

    cfg = tmp_path / "config"
    subprocess.run(["cp", "-r", str(REPO / "config"), str(cfg)], check=True)
    path = cfg / "vehicle" / "phoenix.yaml"
    data = yaml.safe_load(path.read_text())
    edit(data)
    path.write_text(yaml.safe_dump(data))
    out = tmp_path / "never"
    res = run_edl(
        ["run", "--scenario", str(cfg / "scenarios" / "drop.yaml"), "--out", str(out)], timeout=60
    )
    assert res.returncode == 2
    assert str(path) in res.stderr and key in res.stderr and reason in res.stderr, res.stderr
    assert "nothing was run or recorded" in res.stderr
    assert not out.exists()
