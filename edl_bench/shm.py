"""Fast DDS shared-memory files a bench run leaves behind, and their removal.

Each participant of a bench process creates in /dev/shm a data segment `fastrtps_<16 hex>`
with a lock file `<segment>_el`, and listening ports `fastrtps_port<N>` (+ `_el`/`_sl`,
`sem.fastrtps_port<N>_mutex`): N = 7400 + 250 * domain + offset for the domain's
discovery and data ports, and N in 7000..7399 for the one "unique flow" port of each
process (shared by every domain, reused by name). A process that exits cleanly removes
its files; a SIGKILLed one leaves its segment (0.5 MiB) and its ports, and the ports it
wrote to keep a reference count that never returns to zero. Segment names are random,
so those would pile up run after run.

What `remove_stale` removes is provably stale: the file is owned by this user, no live
process maps or holds it open (every /proc/<pid>/maps and fd table), and its lock files,
if any, can be locked exclusively (a live owner holds its lock for its whole life); they
stay locked by us while we unlink. The harness calls it with
- the segments whose lock files its own processes held (sampled while they run),
- the ports of its own ROS_DOMAIN_ID, which it leases (no other bench run uses them),
- at teardown, segments of dead owners older than `MIN_AGE_S` (a crashed run's), so the
  creation window of a live one (lock file made, not yet locked) is never touched.
- just before it starts a recorder, the flow ports no live process uses (`flow_files`).
  A flow port left by a killed process is reused by name by the next process that needs
  one, with the port health check its maker had; the recorder must make its own, with its
  longer check (edl_bench.dds, RECORDER_PORT_HEALTH_CHECK_MS): a stopped recorder's stale
  flow port of 1 s was made anew under it. Another run may be making or opening a flow
  port at that moment: from the moment it creates or opens any of the port's files, it
  holds that file open or mapped, so the port is in use and kept.
Otherwise the shared flow ports are left alone; their number is bounded because they are
reused by name.
"""

from __future__ import annotations

import fcntl
import os
import re
import time
from collections.abc import Iterable
from pathlib import Path

SHM_DIR = Path("/dev/shm")
MIN_AGE_S = 60.0
PORT_BASE, DOMAIN_GAIN = 7400, 250
_SEGMENT = re.compile(r"^fastrtps_[0-9a-f]{16}$")
_LOCK = re.compile(r"^(fastrtps_(?:[0-9a-f]{16}|port\d+))_(?:el|sl)$")


FLOW_PORTS = range(7000, 7400)  # the processes' "unique flow" ports, shared by every domain


def flow_files(shm_dir: Path = SHM_DIR) -> set[str]:
    """Base names of the flow ports present in `shm_dir`."""
    return _port_files(FLOW_PORTS, shm_dir)


def domain_ports(domain_id: int) -> range:
    """Every port number Fast DDS can use for this domain (discovery and data)."""
    lo = PORT_BASE + DOMAIN_GAIN * int(domain_id)
    return range(lo, lo + DOMAIN_GAIN)


def _files(base: str) -> list[str]:
    return [base, f"{base}_el", f"{base}_sl", f"sem.{base}_mutex"]


def held(pid: int, shm_dir: Path = SHM_DIR) -> set[str]:
    """Base names of the segments and ports whose lock files process `pid` holds open."""
    out = set()
    try:
        fds = os.listdir(f"/proc/{pid}/fd")
    except OSError:
        return out
    for fd in fds:
        try:
            link = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        p = Path(link)
        m = _LOCK.match(p.name)
        if m and p.parent == shm_dir:
            out.add(m.group(1))
    return out


def inodes(bases: Iterable[str], shm_dir: Path = SHM_DIR) -> dict[str, int]:
    """The inode of each base name's file that exists (a file made anew under its name
    gets a new one)."""
    out = {}
    for base in bases:
        try:
            out[base] = (shm_dir / base).stat().st_ino
        except OSError:
            continue
    return out


def in_use(shm_dir: Path = SHM_DIR) -> set[str]:
    """Names of files in `shm_dir` that a live process maps or holds open."""
    prefix = f"{shm_dir}/"
    names: set[str] = set()
    for d in _listdir(Path("/proc")):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/maps") as f:
                for line in f:
                    i = line.find(prefix)
                    if i >= 0:
                        names.add(line[i + len(prefix) :].split()[0])
            for fd in os.listdir(f"/proc/{d}/fd"):
                link = os.readlink(f"/proc/{d}/fd/{fd}")
                if link.startswith(prefix):
                    names.add(link[len(prefix) :].split()[0])
        except OSError:  # gone, or another user's (whose files are not ours to unlink)
            continue
    return names


def domain_files(domain_id: int, shm_dir: Path = SHM_DIR) -> set[str]:
    """Base names of the ports of this domain present in `shm_dir`."""
    return _port_files(domain_ports(domain_id), shm_dir)


_PORT_FILE = re.compile(r"^(?:sem\.)?fastrtps_port(\d+)(?:_el|_sl|_mutex)?$")


def _port_files(ports: range, shm_dir: Path) -> set[str]:
    """Base names of the ports numbered in `ports` of which some file is in `shm_dir`."""
    out = set()
    for name in _listdir(shm_dir):
        m = _PORT_FILE.match(name)
        if m and int(m.group(1)) in ports:
            out.add(f"fastrtps_port{m.group(1)}")
    return out


def old_segments(min_age_s: float = MIN_AGE_S, shm_dir: Path = SHM_DIR) -> set[str]:
    """Base names of participant segments whose files are all older than `min_age_s`."""
    now = time.time()
    out = set()
    for name in _listdir(shm_dir):
        if not _SEGMENT.match(name):
            continue
        try:
            ages = [now - (shm_dir / f).stat().st_mtime for f in (name, f"{name}_el")]
        except OSError:
            continue
        if min(ages) > min_age_s:
            out.add(name)
    return out


def _listdir(d: Path) -> list[str]:
    try:
        return os.listdir(d)
    except OSError:
        return []


def remove_stale(bases: Iterable[str], shm_dir: Path = SHM_DIR) -> list[str]:
    """Remove the files of each base name that is provably stale (module doc); returns the
    names removed. Anything in use, locked, or someone else's is kept."""
    bases = sorted(set(bases))
    if not bases or not Path("/proc/self/maps").is_file():
        return []  # no process table to prove anything with: keep everything
    busy = in_use(shm_dir)
    uid = os.getuid()
    removed: list[str] = []
    for base in bases:
        present = [f for f in _files(base) if (shm_dir / f).exists()]
        if not present or busy.intersection(present):
            continue
        try:
            if any((shm_dir / f).stat().st_uid != uid for f in present):
                continue
        except OSError:
            continue
        locks = [f for f in present if f.endswith(("_el", "_sl"))]
        held_fds: list[int] = []
        try:
            for f in locks:
                fd = os.open(shm_dir / f, os.O_RDONLY)
                held_fds.append(fd)
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)  # OSError: a live owner
            for f in [f for f in present if f not in locks] + locks:
                try:
                    (shm_dir / f).unlink()
                    removed.append(f)
                except FileNotFoundError:
                    pass
        except OSError:
            continue
        finally:
            for fd in held_fds:
                os.close(fd)
    return removed
