"""The bench harness: the stand-in for `ros2 launch` (no launch wheels exist on PyPI).

One `Harness` is one bench session: a leased ROS_DOMAIN_ID, the DDS settings that keep
every process on loopback and shared memory (edl_bench.dds; or an explicit opt-in for a
flight computer; the recorder on the same with a longer port health check), a private
work directory, processes of this venv started with generated ROS params files
(`--ros-args --params-file`) and logs in <out>/logs/, watched until the main process
ends. If a process dies it says which (with its log tail), stops the rest,
closes the bag cleanly (SIGINT to the recorder, last) and raises BenchError; no process
outlives it, and the shared-memory files its processes leave (a SIGKILLed one leaves its
segment) are removed when provably stale (edl_bench.shm). `edl run`
(launcher.run_bench), `edl replay` (replay.run_replay) and what builds on them use this one
harness.
"""

from __future__ import annotations

import fcntl
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import yaml

from edl_bench import shm
from edl_bench.dds import LOOPBACK_PROFILE, DdsOptIn, dds_env, recorder_profile, write_profile
from edl_ros.topics import NAMESPACE, Topic

DOMAIN_LOCK_DIR = Path(tempfile.gettempdir()) / "edl-bench-domains"
BIN = Path(sys.executable).parent
_CLK_TCK = os.sysconf("SC_CLK_TCK")  # the /proc stat fields' clock ticks per second
WATCH_S = 0.05  # [s] wall time between the harness's rounds over its processes
WATCH_FAULT_S = 0.005  # [s] the same with process faults to act on (a cycle at x3 is 17 ms)


class BenchError(RuntimeError):
    pass


class DomainLease:
    """An exclusive ROS_DOMAIN_ID for this run, held by a file lock: a free one of 1..100,
    or exactly `domain_id` (0..232) when given (BenchError if another run holds it)."""

    def __init__(self, rng: random.Random | None = None, domain_id: int | None = None):
        DOMAIN_LOCK_DIR.mkdir(parents=True, exist_ok=True)
        ids = list(range(1, 101))
        (rng or random.Random()).shuffle(ids)
        if domain_id is not None:
            if not 0 <= domain_id <= 232:
                raise BenchError(f"ROS_DOMAIN_ID {domain_id}: must be in 0..232")
            ids = [domain_id]
        for d in ids:
            f = open(DOMAIN_LOCK_DIR / f"{d}.lock", "w")  # noqa: SIM115 - held until release
            try:
                fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                f.close()
                continue
            self.domain_id, self._f = d, f
            return
        if domain_id is not None:
            raise BenchError(f"ROS_DOMAIN_ID {domain_id} is leased by another bench run")
        raise BenchError("no free ROS_DOMAIN_ID in 1..100 (all leased by other runs)")

    def release(self) -> None:
        fcntl.flock(self._f, fcntl.LOCK_UN)
        self._f.close()


def bench_env(domain_id: int, profile: Path = LOOPBACK_PROFILE) -> dict[str, str]:
    """This process's environment with the bench's DDS settings (edl_bench.dds): the
    domain, and the profile that keeps DDS on loopback and shared memory (or an opt-in)."""
    env = dds_env(domain_id, profile)
    env["PYTHONUNBUFFERED"] = "1"
    return env


class Proc:
    def __init__(
        self, name: str, cmd: list[str], env: dict[str, str], log_dir: Path, log_name: str = ""
    ):
        self.name = name
        self.cmd = cmd
        self.cpu_s = 0.0  # CPU time [s] last read (_read_cpu)
        self.log_path = log_dir / f"{log_name or name}.log"
        self.log = open(self.log_path, "w")  # noqa: SIM115 - closed in stop()
        self.p = subprocess.Popen(
            cmd,
            env=env,
            stdout=self.log,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            start_new_session=True,
        )

    @property
    def pid(self) -> int:
        return self.p.pid

    def poll(self) -> int | None:
        if self.p.returncode is None:
            self._read_cpu()
        return self.p.poll()

    def _read_cpu(self) -> None:
        """Note the process's CPU time so far (user + system, all its threads) from
        /proc/<pid>/stat. Read before each reap: once it has exited and until it is
        reaped, the file holds its final figure, so the last note is the whole run's."""
        try:
            stat = Path(f"/proc/{self.p.pid}/stat").read_text()
        except OSError:
            return
        fields = stat[stat.rindex(")") + 2 :].split()
        self.cpu_s = (int(fields[11]) + int(fields[12])) / _CLK_TCK

    def tail(self, n: int = 12) -> str:
        self.log.flush()
        try:
            lines = self.log_path.read_text(errors="replace").splitlines()
        except OSError:
            return ""
        return "\n".join(f"    {ln}" for ln in lines[-n:])

    def stop(self, sig: int = signal.SIGINT, timeout: float = 5.0) -> int:
        if self.poll() is None:
            try:
                os.killpg(self.p.pid, sig)
            except ProcessLookupError:
                pass
            try:
                self.p.wait(timeout)
            except subprocess.TimeoutExpired:
                try:
                    os.killpg(self.p.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                self.p.wait(5.0)
        if not self.log.closed:
            self.log.close()
        return self.p.returncode


def topic_list(topics: Iterable[Topic]) -> list[dict[str, Any]]:
    """The recorder's topic list (topic, type, QoS) for topic-table entries."""
    return [
        {
            "topic": t.full,
            "type": t.type,
            "qos": {
                "reliability": t.qos.reliability,
                "durability": t.qos.durability,
                "history": t.qos.history,
                "depth": t.qos.depth,
            },
        }
        for t in topics
    ]


def ros_args(node_name: str | None = None) -> list[str]:
    args = ["--ros-args", "-r", f"__ns:={NAMESPACE}"]
    return args + (["-r", f"__node:={node_name}"] if node_name else [])


def params_yaml(params: dict[str, Any]) -> str:
    """A ROS 2 params file (`--params-file`) giving every node these parameters."""
    doc = {"/**": {"ros__parameters": {"use_sim_time": True, **params}}}
    return yaml.safe_dump(doc, sort_keys=True)


def node_command(exe: str, params_file: Path) -> list[str]:
    """How a bench node is started: its console script, in the bench's namespace."""
    return [str(BIN / exe), *ros_args(), "--params-file", str(params_file)]


def recorder_command(
    bag_dir: Path,
    topics_file: Path | None = None,
    custom_file: Path | None = None,
    progress_of: Iterable[str] | None = None,
) -> list[str]:
    """How the recorder is started (no topics file: the bench's whole topic table;
    `progress_of`: the nodes on whose every-cycle streams it reports its slowest progress:
    edl_ros.recorder)."""
    cmd = [str(BIN / "edl_recorder"), "--bag-dir", str(bag_dir)]
    if progress_of:
        cmd += ["--progress-of", ",".join(progress_of)]
    if topics_file is not None:
        cmd += ["--topics", str(topics_file)]
    if custom_file is not None:
        cmd += ["--custom", str(custom_file)]
    return [*cmd, *ros_args("recorder")]


class Harness:
    """One bench session (a context manager): domain, work dir, processes, watch, teardown."""

    def __init__(self, out: Path, dds: DdsOptIn | None = None, domain_id: int | None = None):
        self.out = Path(out)
        self.work = Path(tempfile.mkdtemp(prefix="edl-bench-"))
        try:
            self.profile = write_profile(dds, self.work)  # DdsError before anything starts
            # the recorder's own: its ports' health check (edl_bench.dds)
            self.recorder_profile = recorder_profile(self.profile, self.work)
            self.lease = DomainLease(domain_id=domain_id)
        except Exception:
            shutil.rmtree(self.work, ignore_errors=True)
            raise
        self.env = bench_env(self.lease.domain_id, self.profile)
        self.recorder_env = bench_env(self.lease.domain_id, self.recorder_profile)
        self.log_dir = self.out / "logs"
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.procs: dict[str, Proc] = {}
        self.killed: list[Proc] = []  # processes a process fault killed (kill)
        self.restarts: dict[str, int] = {}
        self._shm: set[str] = set()  # segments and ports whose locks our processes held
        self._shm_sampled = 0.0
        self._t0 = time.monotonic()
        self._ports: dict[int, dict[str, int]] = {}  # pid -> its listening ports' inodes
        # "<process>: <port> made anew at <t> s": a live process's shared-memory port
        # replaced under its name, as Fast DDS does when it takes the listener for dead
        # (edl_bench.dds, RECORDER_PORT_HEALTH_CHECK_MS); said in the run's errors
        self.port_renewals: list[str] = []
        # the same, as (process, port, time.monotonic() of the look that saw it)
        self.port_renewed: list[tuple[str, str, float]] = []
        shm.remove_stale(shm.domain_files(self.domain_id))  # a crashed lessee's ports

    def __enter__(self) -> Harness:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def domain_id(self) -> int:
        return self.lease.domain_id

    def write(self, name: str, text: str) -> Path:
        p = self.work / name
        p.write_text(text)
        return p

    def params_file(self, name: str, params: dict[str, Any]) -> Path:
        return self.write(f"{name}.params.yaml", params_yaml(params))

    def start(
        self, name: str, cmd: list[str], log_name: str = "", env: dict[str, str] | None = None
    ) -> Proc:
        p = Proc(name, cmd, self.env if env is None else env, self.log_dir, log_name)
        self.procs[name] = p
        return p

    def kill(self, name: str) -> None:
        """A process fault: SIGKILL the process (its death is then no error of the run)."""
        p = self.procs.pop(name)
        if p.poll() is None:
            self._shm |= shm.held(p.pid)  # its segments, for the clean-up: only its own
        p.stop(signal.SIGKILL, timeout=5.0)
        self.killed.append(p)

    def restart(self, name: str, params: dict[str, Any] | None = None) -> Proc:
        """Start a killed process again (its log: NAME.restartN.log): with its command, or a
        bench node with these `params` (its parameters file: NAME.restartN.params.yaml)."""
        old = next(p for p in reversed(self.killed) if p.name == name)
        n = self.restarts[name] = self.restarts.get(name, 0) + 1
        tag = f"{name}.restart{n}"
        cmd = old.cmd if params is None else node_command(name, self.params_file(tag, params))
        return self.start(name, cmd, log_name=tag)

    def node(self, exe: str, params: dict[str, Any]) -> Proc:
        return self.start(exe, node_command(exe, self.params_file(exe, params)))

    def recorder(
        self,
        bag_dir: Path,
        topics: Iterable[Topic],
        custom: dict | None = None,
        progress_of: Iterable[str] | None = None,
    ) -> Proc:
        tf = self.write("topics.yaml", yaml.safe_dump(topic_list(topics)))
        cf = self.write("custom.json", json.dumps(custom)) if custom else None
        # stale flow ports out of its way: it makes its own, with its own check (edl_bench.shm)
        shm.remove_stale(shm.flow_files())
        return self.start(
            "recorder", recorder_command(bag_dir, tf, cf, progress_of), env=self.recorder_env
        )

    def module(self, name: str, module: str, args: list[str]) -> Proc:
        return self.start(name, [str(BIN / "python"), "-m", module, *args, *ros_args(name)])

    def watch(self, main: str, limit_s: float, poll=None) -> None:
        """Until `main` exits 0: raise BenchError if any process exits non-zero first (or
        `main` does, or the time limit passes); `poll()` is called on every round (the
        process faults act there: the rounds are then WATCH_FAULT_S apart, not WATCH_S,
        since the round is most of the delay from a fault's onset to the kill)."""
        t0 = time.monotonic()
        period = WATCH_S if poll is None else WATCH_FAULT_S
        while True:
            self.sample_shm(period_s=1.0)
            if poll is not None:
                poll()
            for name, p in self.procs.items():
                rc = p.poll()
                if rc is None or rc == 0:
                    continue
                raise BenchError(
                    f"{name} died (exit code {rc})\n  {name} log tail:\n{p.tail()}"
                    + self.renewals_text()
                )
            if self.procs[main].poll() == 0:
                return
            if time.monotonic() - t0 > limit_s:
                raise BenchError(
                    f"{main} did not finish within {limit_s:.0f} s" + self.renewals_text()
                )
            time.sleep(period)

    def wait_exit(self, names: Iterable[str], timeout: float = 10.0) -> None:
        """After the main process finished: the others exit on their own (0) in time."""
        deadline = time.monotonic() + timeout
        for name in names:
            p = self.procs.get(name)
            while p is not None and p.poll() is None and time.monotonic() < deadline:
                time.sleep(0.05)
            if p is not None and p.poll() not in (None, 0):
                raise BenchError(f"{name} exited with code {p.poll()} at the end\n{p.tail()}")

    def sample_shm(self, period_s: float = 0.0) -> None:
        """Note which shared-memory segments and ports our live processes hold, and any of
        a live process's ports made anew since the last look (port_renewals)."""
        now = time.monotonic()
        if now - self._shm_sampled < period_s:
            return
        self._shm_sampled = now
        for name, p in self.procs.items():
            if p.poll() is not None:
                continue
            held = shm.held(p.pid)
            self._shm |= held
            inodes = shm.inodes(b for b in held if b.startswith("fastrtps_port"))
            last = self._ports.get(p.pid, {})
            for base, ino in sorted(inodes.items()):
                if base in last and last[base] != ino:
                    self.port_renewals.append(f"{name}: {base} made anew at {now - self._t0:.1f} s")
                    self.port_renewed.append((name, base, now))
            self._ports[p.pid] = {**last, **inodes}

    def tails(self, names: Iterable[str], n: int = 6) -> str:
        """The last `n` log lines of each named process, as paragraphs for an error message
        (those of a stalled run's other processes say where each one stood)."""
        return "".join(
            f"\n  {name} log tail:\n{self.procs[name].tail(n)}"
            for name in names
            if name in self.procs and not self.procs[name].log.closed
        )

    def renewals_text(self) -> str:
        """The port renewals seen, as a paragraph for an error message ('' if none)."""
        if not self.port_renewals:
            return ""
        return (
            "\n  DDS shared-memory ports made anew while their process lived (Fast DDS "
            "took its listener for dead): " + "; ".join(self.port_renewals)
        )

    def close(self) -> None:
        self.sample_shm()
        for name, p in self.procs.items():
            if name != "recorder":
                p.stop(signal.SIGINT)
        if "recorder" in self.procs:
            self.procs["recorder"].stop(signal.SIGINT, timeout=15.0)
        try:
            ports = {f"fastrtps_port{n}" for n in shm.domain_ports(self.domain_id)}
            ours = {b for b in self._shm if b in ports or not b.startswith("fastrtps_port")}
            shm.remove_stale(ours | shm.domain_files(self.domain_id) | shm.old_segments())
        finally:
            self.lease.release()
            shutil.rmtree(self.work, ignore_errors=True)


def read_json(path: Path) -> dict:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
