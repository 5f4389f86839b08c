"""Checkpoints of a run (`edl run --checkpoint-at WHEN`, `edl run --from DIR`).

WHEN is an event name (edl_core.names.Ev: mortar_fire, heatshield_jettison, ...; the
first cycle in which the truth or the flight software reports it) or `cycle:N`. The
checkpoint is taken at the start of the next cycle (cycle N itself for `cycle:N`), before
anything of that cycle is computed: the cores (edl_core.checkpoint), the run's spec and
the rig's own state. It is written to <out>/checkpoints/<WHEN>/ by the in-process runner;
bench and in-process runs are equal to the last bit (tests/bench/test_bag_bytes.py), so it
is the bench's state too. A run from a checkpoint, in process or on the bench, lock-step
or (bench) real time, starts at that cycle; in lock-step its messages equal the original
run's from that cycle on, byte for byte.

Not yet: a fault plan together with checkpoints (the injector's state is not in one).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from edl_bench.provenance import git_revision
from edl_core import checkpoint as ck
from edl_core.checkpoint import CheckpointError
from edl_core.names import Ev

__all__ = ["CheckpointError", "Start", "Writer", "load", "parse_when"]

_CYCLE = re.compile(r"^cycle:(\d+)$")


def parse_when(items: list[str] | None) -> list[str]:
    """Checkpoint requests, checked: event names of Ev, or cycle:N."""
    out = []
    names = {str(e) for e in Ev}
    for it in items or []:
        for w in (x.strip() for x in it.split(",") if x.strip()):
            if w not in names and not _CYCLE.match(w):
                raise CheckpointError(
                    f"--checkpoint-at {w!r}: an event name ({', '.join(sorted(names))}) or cycle:N"
                )
            if w not in out:
                out.append(w)
    return out


class Writer:
    """Watches a run's events and writes the requested checkpoints at the cycle after."""

    def __init__(self, out: Path, when: list[str], spec, seed: int):
        self.dir = Path(out) / "checkpoints"
        self.spec, self.seed = spec, seed
        self.pending = {w: None for w in when}  # WHEN -> cycle to take it at (None: not yet)
        for w in when:
            m = _CYCLE.match(w)
            if m:
                self.pending[w] = int(m.group(1))
        self.written: dict[str, Path] = {}

    def seen(self, names, cycle: int) -> None:
        """Events reported in `cycle`: a checkpoint after each requested one."""
        for n in names:
            if n in self.pending and self.pending[n] is None:
                self.pending[n] = cycle + 1

    def due(self, cycle: int) -> list[str]:
        return [w for w, c in self.pending.items() if c == cycle and w not in self.written]

    def write(self, when: str, sim, radar, commander, rig: dict[str, Any]) -> Path:
        role = "fsw" if type(commander).__name__ == "FlightSoftware" else "script"
        meta = {
            "scenario": self.spec.name,
            "scenario_path": str(self.spec.path),
            "seed": int(self.seed),
            "cycle": int(sim.cycle),
            "t": float(sim.t),
            "when": when,
            "git": git_revision(),
            "rig": rig,
        }
        parts = {"sim": sim, "radar": radar, role: commander, "spec": self.spec}
        d = ck.write(self.dir / when.replace(":", "_"), parts, meta)
        self.written[when] = d
        return d


@dataclass
class Start:
    """A run's start from a checkpoint: the cores, the spec and the manifest."""

    path: Path
    spec: Any
    sim: Any
    radar: Any
    commander: Any  # FlightSoftware or ScriptedCommander
    manifest: dict = field(default_factory=dict)

    @property
    def seed(self) -> int:
        return int(self.manifest["seed"])

    @property
    def rig(self) -> dict:
        return dict(self.manifest.get("rig", {}))

    def describe(self) -> str:
        m = self.manifest
        return (
            f"checkpoint {self.path} ({m['scenario']}, seed {m['seed']}, after "
            f"{m.get('when', '?')}: cycle {m['cycle']}, t {m['t']:.3f} s)"
        )


def load(directory: Path) -> Start:
    """Every part of a checkpoint, checked (CheckpointError naming the problem)."""
    directory = Path(directory)
    man = ck.manifest(directory)
    role = "fsw" if "fsw" in man["parts"] else "script"
    spec, _ = ck.read_part(directory, "spec")
    sim, _ = ck.read_part(directory, "sim")
    radar, _ = ck.read_part(directory, "radar")
    cmdr, _ = ck.read_part(directory, role)
    if sim.cycle != man["cycle"]:
        raise CheckpointError(
            f"checkpoint {directory}: sim at cycle {sim.cycle}, not {man['cycle']}"
        )
    return Start(directory, spec, sim, radar, cmdr, man)


# what a run from a checkpoint publishes once at its own start (the original did at its)
START_ONLY = ("/tf_static",)


def tail_difference(original: Path, tail: Path) -> str | None:
    """Where a run from a checkpoint first differs from the run that wrote it, over every
    topic from the tail's first cycle on (log times and bytes), or None if it is equal:
    its start-only messages (START_ONLY, its RUNNING status) have no counterpart."""
    from edl_ros.bag import read_messages
    from edl_ros.topics import by_name

    status = by_name("sim/status").full

    def per_topic(bag: Path, t0: int | None) -> dict[str, list[tuple[int, bytes]]]:
        out: dict[str, list[tuple[int, bytes]]] = {}
        for m in read_messages(Path(bag), decode=False):
            if t0 is None or m.log_time_ns >= t0:
                out.setdefault(m.topic, []).append((m.log_time_ns, m.data))
        return out

    b = per_topic(tail, None)
    if "/clock" not in b:
        return f"{tail}: no /clock (not a run)"
    t0 = b["/clock"][0][0]
    for t in START_ONLY:
        b.pop(t, None)
    if status in b:
        b[status] = b[status][1:]
    a = per_topic(original, t0)
    for t in START_ONLY:
        a.pop(t, None)
    for topic in sorted(set(a) | set(b)):
        ma, mb = a.get(topic, []), b.get(topic, [])
        for i, (x, y) in enumerate(zip(ma, mb, strict=False)):
            if x != y:
                what = "log time" if x[0] != y[0] else "bytes"
                return f"{topic}: message {i} (log time {x[0]} ns) differs in its {what}"
        if len(ma) != len(mb):
            return (
                f"{topic}: {len(ma)} messages in the original's tail, {len(mb)} from the checkpoint"
            )
    return None
