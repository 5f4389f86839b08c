"""Starting the bench by hand (issue 17), exactly as the README and `edl params` say.

`edl params --scenario drop` writes the params files and env.sh and prints one line per
process (`source env.sh && <process>`). Each line here runs in its own shell, as in its
own terminal, for three start orders chosen with a fixed seed: the recorder first, the
recorder last, and the recorder in between. Each process starts once the one before it is
up (logging that it waits for peers, or records), plus a seeded pause. The nodes exit at
touchdown; the recorder is stopped with SIGINT, as Ctrl-C does. The three runs fly at the
same time, each on its own ROS_DOMAIN_ID, so they also show that runs in parallel do not
hear each other: each bag must hold exactly the in-process run's payloads, byte for byte,
and its events. While they run, the sockets of every process are read from /proc: with
the default profile none is bound outside loopback."""

from __future__ import annotations

import os
import random
import re
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from _bench import REPO, run_edl
from _sockets import SocketLog, exposed, tagged_pids

from edl_bench.bagdata import read_run
from edl_bench.compare import first_difference
from edl_bench.harness import DomainLease, Proc

SEED = 17
NODES = ("sim_node", "radar_node", "fsw_node")
READY = {  # a line that says the process is up and waiting (or running)
    "recorder": "recording ",
    **{n: "peers" for n in NODES},  # "waiting for peers" or "all peers matched"
}


def orders(seed: int = SEED) -> list[list[str]]:
    rng = random.Random(seed)
    first = ["recorder", *rng.sample(NODES, 3)]
    last = [*rng.sample(NODES, 3), "recorder"]
    mid = list(rng.sample(NODES, 3))
    mid.insert(rng.randint(1, 2), "recorder")
    return [first, last, mid]


def recipe_lines(stdout: str) -> dict[str, str]:
    """The command lines `edl params` printed, by process (`# name` then the line)."""
    lines = stdout.splitlines()
    out = {}
    for i, ln in enumerate(lines[:-1]):
        m = re.fullmatch(r"# (recorder|sim_node|radar_node|fsw_node)", ln)
        if m:
            out[m.group(1)] = lines[i + 1]
    return out


@dataclass
class HandRun:
    order: list[str]
    out: Path
    lease: DomainLease
    lines: dict[str, str]
    tag: str = field(default_factory=lambda: uuid.uuid4().hex)
    procs: dict[str, Proc] = field(default_factory=dict)
    pause: list[float] = field(default_factory=list)
    sockets: SocketLog = field(default_factory=SocketLog)
    recorder_rc: int | None = None
    _up_at: float = 0.0

    @property
    def bag(self) -> Path:
        return self.out / "bag"

    def env(self) -> dict:
        import os

        return dict(os.environ, EDL_TEST_TAG=self.tag)

    def start_next(self) -> None:
        """Start the next process of the order once the previous one is up."""
        if len(self.procs) == len(self.order):
            return
        if self.procs:
            prev = self.order[len(self.procs) - 1]
            if READY[prev] not in self.procs[prev].log_path.read_text(errors="replace"):
                return
            if time.monotonic() < self._up_at + self.pause[len(self.procs) - 1]:
                return
        name = self.order[len(self.procs)]
        self.procs[name] = Proc(name, ["bash", "-c", self.lines[name]], self.env(), self.out)
        self._up_at = time.monotonic()

    def nodes_done(self) -> bool:
        return all(n in self.procs and self.procs[n].poll() is not None for n in NODES)

    def tails(self) -> str:
        return "\n".join(f"  {n}:\n{p.tail(8)}" for n, p in self.procs.items())


@pytest.fixture(scope="module")
def hand_runs(tmp_path_factory) -> list[HandRun]:
    runs: list[HandRun] = []
    rng = random.Random(SEED)
    try:
        for i, order in enumerate(orders()):
            out = tmp_path_factory.mktemp(f"hand_{i}")
            lease = DomainLease()
            res = run_edl(
                ["params", "--scenario", "drop", "--out", str(out)]
                + ["--domain-id", str(lease.domain_id)],
                timeout=120,
            )
            run = HandRun(order, out, lease, recipe_lines(res.stdout))
            runs.append(run)
            assert res.returncode == 0, res.stderr
            assert sorted(run.lines) == sorted(["recorder", *NODES]), res.stdout
            run.pause = [rng.uniform(0.0, 1.5) for _ in order]
        t0 = time.monotonic()
        while not all(r.nodes_done() for r in runs):
            for r in runs:
                r.start_next()
                r.sockets.sample(tagged_pids(r.tag))
            if time.monotonic() - t0 > 400:
                raise AssertionError(
                    "hand-started runs did not finish:\n" + "\n".join(r.tails() for r in runs)
                )
            time.sleep(0.3)
        for r in runs:
            r.recorder_rc = r.procs["recorder"].stop()  # SIGINT, as Ctrl-C
        yield runs
    finally:
        for r in runs:
            for p in r.procs.values():
                p.stop()
            r.lease.release()


def _plain(obj) -> dict:
    return {k: getattr(v, "tolist", lambda v=v: v)() for k, v in vars(obj).items()}


def test_the_orders_cover_recorder_first_last_and_between():
    o = orders()
    assert [x.index("recorder") for x in o][:2] == [0, 3] and o[2].index("recorder") in (1, 2)
    assert all(sorted(x) == sorted(["recorder", *NODES]) for x in o)


def test_every_order_flies_the_drop_to_touchdown(hand_runs):
    for r in hand_runs:
        codes = {n: r.procs[n].poll() for n in NODES}
        assert codes == dict.fromkeys(NODES, 0), f"{r.order}: {codes}\n{r.tails()}"
        assert r.recorder_rc == 0, f"{r.order}: recorder exit {r.recorder_rc}\n{r.tails()}"
        assert "touchdown" in r.procs["sim_node"].log_path.read_text()


def test_every_order_records_the_in_process_run_byte_for_byte(hand_runs, drop_inprocess):
    want = read_run(drop_inprocess)
    for r in hand_runs:
        diff = first_difference(drop_inprocess, r.bag)
        assert diff is None, f"order {r.order} (domain {r.lease.domain_id}): {diff}"
        got = read_run(r.bag)
        assert [(e.name, e.cycle) for e in got.events] == [(e.name, e.cycle) for e in want.events]
        assert _plain(got.touchdown) == _plain(want.touchdown)


def test_hand_started_processes_bind_only_loopback(hand_runs):
    for r in hand_runs:
        roles = r.sockets.by_role
        assert sorted(roles) == sorted(["edl_recorder", *NODES]), r.sockets.as_json()
        for name, socks in roles.items():
            assert socks, f"{name}: no socket seen (the check would prove nothing)"
            bad = exposed(sorted(socks))
            assert not bad, f"{name} bound outside loopback: {[str(s) for s in bad]}"


def test_the_readme_shows_the_lines_edl_params_prints(hand_runs):
    """The README's example is the recipe's output for --out /tmp/drop, repo at <repo>."""
    readme = (REPO / "README.md").read_text()
    r = hand_runs[0]
    for name, line in r.lines.items():
        line = line.replace(str(r.out), "/tmp/drop").replace(str(REPO), "<repo>")
        assert line in readme, f"README lacks the {name} line:\n{line}"


def test_the_nodes_fly_the_drop_without_a_recorder(tmp_path):
    """The README's way to fly without a recorder: each node's line from `edl params` with
    `-p min_subscribers:=1` (sim_node's with `-p recorder_lag:=0` too). No node waits for
    a reader of the topics only the recorder reads; the drop flies to touchdown and every
    node exits 0 by itself."""
    lease = DomainLease()
    procs: dict[str, Proc] = {}
    try:
        res = run_edl(
            ["params", "--scenario", "drop", "--out", str(tmp_path)]
            + ["--domain-id", str(lease.domain_id)],
            timeout=120,
        )
        assert res.returncode == 0, res.stderr
        lines = recipe_lines(res.stdout)
        for name in ("fsw_node", "radar_node", "sim_node"):
            extra = " -p min_subscribers:=1 -p discovery_timeout:=60.0"
            extra += " -p recorder_lag:=0" if name == "sim_node" else ""
            procs[name] = Proc(
                name, ["bash", "-c", lines[name] + extra], dict(os.environ), tmp_path
            )
        t0 = time.monotonic()
        while any(p.poll() is None for p in procs.values()):
            assert time.monotonic() - t0 < 240, "\n".join(p.tail(8) for p in procs.values())
            time.sleep(0.3)
        assert {n: p.poll() for n, p in procs.items()} == dict.fromkeys(procs, 0), "\n".join(
            p.tail(8) for p in procs.values()
        )
        assert "touchdown" in procs["sim_node"].log_path.read_text(errors="replace")
    finally:
        for p in procs.values():
            p.stop()
        lease.release()
