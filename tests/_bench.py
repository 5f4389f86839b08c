"""Helpers shared by the integration, bench and acceptance tiers: run `edl` as a subprocess."""

from __future__ import annotations

import fcntl
import json
import os
import shutil
import subprocess
import sys
import time
import uuid
from pathlib import Path

from _sockets import SocketLog, tagged_pids

REPO = Path(__file__).resolve().parents[1]
EDL = Path(sys.executable).parent / "edl"


def run_edl(args: list[str], timeout: float = 600.0, env: dict | None = None):
    e = dict(os.environ)
    if env:
        e.update(env)
    return subprocess.run(
        [str(EDL), *args], capture_output=True, text=True, timeout=timeout, env=e, cwd=REPO
    )


def run_scenario(tmp_path_factory, scenario: str, mode: str, *more: str) -> Path:
    """`edl run` into a fresh directory (with the options `more`); returns it (bag +
    summary.json + logs/). On the bench, the sockets of its processes are sampled from
    /proc while it runs and saved beside it (`sockets(out)`)."""
    return _run_into(tmp_path_factory.mktemp(f"{scenario}_{mode}"), scenario, mode, *more)


def shared_scenario(tmp_path_factory, key: str, scenario: str, mode: str, *more: str) -> Path:
    """run_scenario, flown once for all of a session's pytest-xdist workers: the first
    worker to ask flies it into the session's shared directory (beside the workers' own
    base directories) under a file lock, the others wait on the lock and get the same
    directory. A flight that failed leaves no mark of success, so the next worker to ask
    flies it again (and fails in its own tests too). Without xdist: run_scenario.

    Only for the session fixtures whose users read their directory and never write into
    it (a test that makes a report copies the bag first)."""
    if not os.environ.get("PYTEST_XDIST_WORKER"):
        return run_scenario(tmp_path_factory, scenario, mode, *more)
    root = tmp_path_factory.getbasetemp().parent / "shared"
    root.mkdir(exist_ok=True)
    parent, done = root / key, root / f"{key}.done"
    with open(root / f"{key}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes
        if done.exists():
            return parent / "run"
        shutil.rmtree(parent, ignore_errors=True)  # a failed flight's remains
        parent.mkdir()
        out = _run_into(parent, scenario, mode, *more)
        done.write_text(os.environ["PYTEST_XDIST_WORKER"])
        return out


def _run_into(parent: Path, scenario: str, mode: str, *more: str) -> Path:
    out = parent / "run"
    args = ["run", "--scenario", scenario, "--mode", mode, "--out", str(out), "--no-report"]
    args += list(more)
    if mode != "bench":
        res = run_edl(args)
        assert res.returncode == 0, f"edl run failed:\n{res.stdout}\n{res.stderr}"
        return out
    tag = uuid.uuid4().hex
    logs = {k: out.parent / f"edl_run.{k}" for k in ("stdout", "stderr")}
    with open(logs["stdout"], "w") as fo, open(logs["stderr"], "w") as fe:
        p = subprocess.Popen(
            [str(EDL), *args],
            env=dict(os.environ, EDL_TEST_TAG=tag),
            cwd=REPO,
            stdout=fo,
            stderr=fe,
            text=True,
        )
        log = SocketLog()
        t0 = time.monotonic()
        while p.poll() is None and time.monotonic() - t0 < 600:
            log.sample(tagged_pids(tag))
            time.sleep(0.5)
        p.wait(timeout=60)
    (out.parent / "sockets.json").write_text(json.dumps(log.as_json()))
    text = {k: v.read_text() for k, v in logs.items()}
    assert p.returncode == 0, f"edl run failed:\n{text['stdout']}\n{text['stderr']}"
    return out


def sockets(out: Path) -> SocketLog:
    """The sockets a bench run's processes held (run_scenario sampled them)."""
    return SocketLog.from_json(json.loads((out.parent / "sockets.json").read_text()))


def summary(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text())


def call_service(node, srv_type, name: str, request, timeout: float = 20.0, every: float = 3.0):
    """The answer of service `name` to `request` (an idempotent one), asked from `node`.

    `wait_for_service` says the server's request reader has matched; its response writer
    may not yet have matched this client's response reader, and a response sent before it
    has is dropped (Fast DDS waits 100 ms for the match, then gives up: ros2/rmw_fastrtps
    issue 842). On a loaded machine that happened here (a GetParameters never answered in
    20 s). So the request is sent again every `every` seconds until one is answered or
    `timeout` has passed; the first answer is returned."""
    import rclpy

    cli = node.create_client(srv_type, name)
    assert cli.wait_for_service(timeout_sec=timeout), f"no service {name} in {timeout} s"
    deadline, futs = time.monotonic() + timeout, []
    while time.monotonic() < deadline:
        futs.append(cli.call_async(request))
        until = min(deadline, time.monotonic() + every)
        while time.monotonic() < until:
            rclpy.spin_once(node, timeout_sec=0.05)
            done = [f for f in futs if f.done()]
            if done:
                return done[0].result()
    raise AssertionError(f"{name} did not answer {len(futs)} requests in {timeout} s")
