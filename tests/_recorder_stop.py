"""Find the recorder process of a bench run, to stop it (SIGSTOP) as a loaded machine
starves it."""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

from edl_bench import shm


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
                os.kill(pid, signal.SIGSTOP)
                stopped.append(pid)
                if ports is not None:
                    ports["before"] = listening_ports(pid)
                time.sleep(seconds)
                if ports is not None:
                    found = shm.inodes(ports["before"])
                    ports["after"] = {b: found.get(b) for b in ports["before"]}
                os.kill(pid, signal.SIGCONT)
                return
            time.sleep(0.02)

    threading.Thread(target=run, daemon=True).start()
    return stopped


def stop_repeatedly(
    out: Path, seconds: float, between: float, times: int, min_bytes: int = 20_000
) -> list[int]:
    """In a thread: once the recorder writing to `out` has written `min_bytes`, stop it for
    `seconds`, let it run for `between`, `times` times over (a recorder starved again and
    again, as on a loaded machine). Returns the list the pid is appended to at each stop.
    It gives up once the recorder is gone, and never leaves it stopped."""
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
            time.sleep(between)

    threading.Thread(target=run, daemon=True).start()
    return stopped
