"""Find the recorder process of a bench run, to stop it (SIGSTOP) as a loaded machine
starves it."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

from edl_bench import shm
from edl_bench.harness import bench_env


def recorder_pid(out) -> int | None:
    """The pid of the recorder process writing to `out` (its command line names it)."""
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            argv = (proc / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if any(a.endswith(b"edl_recorder") for a in argv) and str(out).encode() in argv:
            return int(proc.name)
    return None


def listening_ports(pid: int) -> dict[str, int | None]:
    """The Fast DDS shared-memory ports process `pid` listens on (those whose lock files it
    holds), each with the inode of its file in /dev/shm (None if gone). A port another
    process took for dead is removed and made anew under the same name: a new inode."""
    bases = sorted(b for b in shm.held(pid) if b.startswith("fastrtps_port"))
    found = shm.inodes(bases)
    return {b: found.get(b) for b in bases}


# [s] after a stop's end, within which another process's port made anew is still the
# stop's doing: the others' 1 s port health check, then the harness's look once a second
# (edl_bench.harness.Harness.sample_shm), with half a second to spare.
RENEWAL_GRACE_S = 2.5


def renewals_not_of_a_stop(renewed: list, windows: list) -> list:
    """Of the ports a bench run's harness saw made anew (its result's `dds_port_renewed`:
    process, port, time.monotonic()), those the recorder's stops do not account for: any
    of the recorder's own (its 10 s check must hold through them), and any other
    process's seen outside every stop (`windows`: (start, end) in time.monotonic(),
    RENEWAL_GRACE_S added to each end).

    Why another process's port may be made anew while the recorder is stopped: SIGSTOP
    stops it wherever it is, also while it holds the lock of a port it writes into (a
    reliable reader writes its acknowledgements into the writer's port, the sim's
    among them). That port's listener then cannot take the lock to say it lives, and the
    other processes' 1 s check takes it for dead. Seen once (sim_node's port, 11.4 s into
    a clean clone's loaded run), the run whole and its bytes the in-process run's; not
    caught in the act, so this is the likely cause, not a proven one."""
    out = []
    for name, port, t in renewed:
        if name == "recorder" or not any(a <= t <= b + RENEWAL_GRACE_S for a, b in windows):
            out.append((name, port, t))
    return out


def _hold_stopped(
    pid: int, seconds: float, ports: dict | None, windows: list | None = None
) -> None:
    """Stop process `pid` (SIGSTOP) for `seconds`, then let it go on, whatever fails
    meanwhile; `ports`, if given, gets its listening ports as it was stopped ("before")
    and as it goes on ("after"), each with its file's inode (listening_ports); `windows`,
    if given, gets the stop's (start, end) in time.monotonic()."""
    t0 = time.monotonic()
    os.kill(pid, signal.SIGSTOP)
    try:
        if ports is not None:
            ports["before"] = listening_ports(pid)
        time.sleep(seconds)
        if ports is not None:
            found = shm.inodes(ports["before"])
            ports["after"] = {b: found.get(b) for b in ports["before"]}
    finally:
        os.kill(pid, signal.SIGCONT)
        if windows is not None:
            windows.append((t0, time.monotonic()))


def stop_once_recording(
    out: Path, seconds: float, min_bytes: int = 20_000, ports: dict | None = None
) -> list[int]:
    """In a thread: once the recorder writing to `out` has written `min_bytes` (past its
    header and first flush: messages flow), stop it for `seconds`, then let it go on.
    Returns the list the pid is appended to when it was stopped. `ports`, if given, gets
    the recorder's listening ports as it was stopped ("before") and as it goes on
    ("after"), each with its file's inode (listening_ports)."""
    stopped: list[int] = []

    def run() -> None:
        deadline = time.monotonic() + 300.0
        while time.monotonic() < deadline:
            pid = recorder_pid(out)
            mcaps = list(out.glob("*.mcap"))
            if pid and mcaps and mcaps[0].stat().st_size > min_bytes:
                stopped.append(pid)
                _hold_stopped(pid, seconds, ports)
                return
            time.sleep(0.02)

    threading.Thread(target=run, daemon=True).start()
    return stopped


def stop_repeatedly(
    out: Path,
    seconds: float,
    between: float,
    times: int,
    min_bytes: int = 20_000,
    windows: list | None = None,
) -> list[int]:
    """In a thread: once the recorder writing to `out` has written `min_bytes`, stop it for
    `seconds`, let it run for `between`, `times` times over (a recorder starved again and
    again, as on a loaded machine). Returns the list the pid is appended to at each stop;
    `windows`, if given, gets each stop's (start, end) in time.monotonic(). It gives up
    once the recorder is gone, and never leaves it stopped."""
    stopped: list[int] = []

    def run() -> None:
        deadline = time.monotonic() + 300.0
        pid = None
        while time.monotonic() < deadline and pid is None:
            p = recorder_pid(out)
            mcaps = list(out.glob("*.mcap"))
            if p and mcaps and mcaps[0].stat().st_size > min_bytes:
                pid = p
            else:
                time.sleep(0.02)
        for _ in range(times if pid else 0):
            t0 = time.monotonic()
            try:
                os.kill(pid, signal.SIGSTOP)
            except ProcessLookupError:
                return
            stopped.append(pid)
            time.sleep(seconds)
            try:
                os.kill(pid, signal.SIGCONT)
            except ProcessLookupError:
                return
            finally:
                if windows is not None:
                    windows.append((t0, time.monotonic()))
            time.sleep(between)

    threading.Thread(target=run, daemon=True).start()
    return stopped


# A participant on the bench's domain that watches /clock and, once it reaches the stamp
# argv[1], prints one JSON line (the stamp it saw then and the first it saw) and exits.
# Depth 1: each spin sees the newest clock, so a watcher slower than the lock-step (a spin
# costs about a cycle of it) lags by a spin, not by a queue it falls behind on.
_CLOCK_WATCH = r"""
import json, sys, time
import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

at_ns = int(sys.argv[1])
rclpy.init()
node = rclpy.create_node("recorder_stop_watch")
seen = []
node.create_subscription(
    Clock, "/clock", lambda m: seen.append(m.clock.sec * 10**9 + m.clock.nanosec),
    QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT),
)
first = None
end = time.monotonic() + 120.0
while time.monotonic() < end:
    rclpy.spin_once(node, timeout_sec=0.002)
    if seen and first is None:
        first = seen[0]
    if seen and max(seen) >= at_ns:
        print(json.dumps({"reached_ns": max(seen), "first_ns": first}), flush=True)
        break
"""


def stop_at_clock(out: Path, at_ns: int, seconds: float, ports: dict | None = None) -> dict:
    """In a thread: once the recorder writing to `out` runs, start a /clock watcher with its
    DDS domain (read from /proc); when the sim's clock reaches `at_ns`, stop the recorder
    for `seconds`, then let it go on. A trigger in sim time, not in bag bytes or wall time,
    holds whatever the lock-step's speed: the bag's size trails the sim by however far the
    recorder lags, and a clean clone's run once passed its 20 kB trigger so late that the
    sim never had to hold for it.

    Returns a dict filled as it goes: `stopped_pid`, `stopped_at_ns` (the newest clock the
    watcher had seen), `first_ns` (the first it saw), the watcher's `watch_rc` and
    `watch_err`, an `error` raised in the thread, `thread` (to join) and `windows` (the
    stop's (start, end) in time.monotonic(), once it ended). `ports`, if given, gets the
    recorder's listening ports as it was stopped ("before") and as it goes on ("after"),
    each with its file's inode (listening_ports)."""
    got: dict = {"windows": []}

    def run() -> None:
        deadline = time.monotonic() + 120.0
        pid = None
        while pid is None and time.monotonic() < deadline:
            pid = recorder_pid(out)
            time.sleep(0.01)
        if pid is None:
            return
        environ = Path(f"/proc/{pid}/environ").read_bytes().decode().split("\0")
        env = dict(x.split("=", 1) for x in environ if "=" in x)
        w = subprocess.Popen(
            [sys.executable, "-c", _CLOCK_WATCH, str(at_ns)],
            env=bench_env(int(env["ROS_DOMAIN_ID"])),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        try:
            line = w.stdout.readline()  # blocks until the clock is reached or it exits
            if line.strip():
                seen = json.loads(line)
                got.update(stopped_pid=pid, stopped_at_ns=seen["reached_ns"])
                got["first_ns"] = seen["first_ns"]
                _hold_stopped(pid, seconds, ports, got["windows"])
            got["watch_rc"] = w.wait(timeout=30)
            got["watch_err"] = w.stderr.read()[-2000:]
        finally:
            if w.poll() is None:
                w.kill()

    def guarded() -> None:
        try:
            run()
        except Exception as exc:  # reported by the test's assertion, not lost in the thread
            got["error"] = repr(exc)

    th = threading.Thread(target=guarded, daemon=True)
    th.start()
    got["thread"] = th
    return got
