"""Checkpoints: the complete state of the cores at the start of one lock-step cycle.

A checkpoint is a directory::

    checkpoint.json   what it is: format, scenario, seed, cycle, time, the event it was
                      taken after, the code revision, each part's SHA-256 and its code's
                      fingerprint (code_fingerprint: a part of other code is refused),
                      the rig's state
    sim.pkl           the truth core (sim_node.core.TruthSim)
    radar.pkl         the radar core (radar_node.core.Radar)
    fsw.pkl           the flight software (fsw_node.core.FlightSoftware), or
    script.pkl        the scripted timeline (sim_node.scripted), in a run without one
    spec.pkl          the run's specification (edl_bench.scenario.RunSpec: files, edits)

Each part is one core pickled whole (its random generators included), so a run started
from it continues exactly as the run that wrote it: a lock-step tail equals the original's
to the last bit (tests/integration/test_checkpoint.py, tests/bench/test_checkpoint_bench.py).
Each process loads only its own part: `read_part` restricts what a part may name to the
modules of its own node and the floor (a flight-software part that names a sim_node or
radar_node class is refused, so fsw_node never loads truth code through a checkpoint), and
checks the part's hash and type before anything runs. Pickle runs code named in the file:
load only checkpoints this rig wrote (the restriction bounds it to the bench's own
modules, it is not a sandbox).

A warm-restart record (`write_warm`, `read_warm`) is one core in one file, rewritten
atomically (a new file renamed over the old) at every frame of a flight computer that keeps
its state in memory surviving a processor reset: a header line (JSON: format, role, cycle,
t, seed, the part's SHA-256) and the part, checked as a checkpoint's part is. The rename
makes a process killed mid-write leave the previous record whole (fsw_node's warm restart,
a `process_kill` of fsw_node).

This module is ROS-free and below the nodes (edl_core): the in-process runner writes
checkpoints (edl_bench.checkpoints), every runner and node reads them.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import pickle
from pathlib import Path
from typing import Any

FORMAT = 1
MANIFEST = "checkpoint.json"
# what each part is, and the top-level packages its pickle may name beside the floor's
PARTS = {
    "sim": ("sim_node.core.TruthSim", ("sim_node",)),
    "radar": ("radar_node.core.Radar", ("radar_node",)),
    "fsw": ("fsw_node.core.FlightSoftware", ("fsw_node",)),
    "script": ("sim_node.scripted.ScriptedCommander", ("sim_node",)),
    # the run's specification (files, edits, timing), which only the rig reads
    "spec": ("edl_bench.scenario.RunSpec", ("edl_bench", "sim_node", "radar_node", "fsw_node")),
}
WARM_MAGIC = b"edl-bench warm-restart record\n"
_ROOT = Path(__file__).resolve().parent.parent
_FINGERPRINTS: dict[str, str] = {}


def code_fingerprint(role: str) -> str:
    """The SHA-256 (16 hex digits) of the source files of the packages a part's pickle may
    name (its node's and edl_core's): a core pickled by other code need not load into this
    code's classes (a field added or renamed fails later, far from its cause), so a
    checkpoint records it per part and a part of other code is refused by name."""
    fp = _FINGERPRINTS.get(role)
    if fp is None:
        h = hashlib.sha256()
        for pkg in sorted({"edl_core", *PARTS[role][1]}):
            for f in sorted((_ROOT / pkg).glob("*.py")):
                h.update(f"{pkg}/{f.name}\n".encode())
                h.update(f.read_bytes())
        fp = _FINGERPRINTS[role] = h.hexdigest()[:16]
    return fp


FLOOR = ("edl_core", "numpy", "builtins", "copyreg", "collections", "_codecs", "pathlib")


class CheckpointError(ValueError):
    """A checkpoint that cannot be used; the message names the file and the reason."""


def _type_name(obj: Any) -> str:
    return f"{type(obj).__module__}.{type(obj).__qualname__}"


def write(directory: Path, parts: dict[str, Any], meta: dict[str, Any]) -> Path:
    """Write the cores `parts` (role -> object, roles of PARTS) and the manifest with
    `meta` (scenario, seed, cycle, t, event, ...) into `directory` (created; must be new)."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=False)
    digests = {}
    for role, obj in parts.items():
        want = PARTS[role][0]
        if _type_name(obj) != want:
            raise CheckpointError(f"checkpoint part {role}: a {_type_name(obj)}, not a {want}")
        blob = pickle.dumps(obj, protocol=5)
        (directory / f"{role}.pkl").write_bytes(blob)
        digests[role] = hashlib.sha256(blob).hexdigest()
    man = {
        "format": FORMAT,
        **meta,
        "parts": digests,
        "code": {role: code_fingerprint(role) for role in parts},
    }
    (directory / MANIFEST).write_text(json.dumps(man, indent=1, sort_keys=True) + "\n")
    return directory


def manifest(directory: Path) -> dict[str, Any]:
    """The checkpoint's manifest, checked for form (CheckpointError naming what is wrong)."""
    directory = Path(directory)
    path = directory / MANIFEST
    if not directory.is_dir():
        raise CheckpointError(f"checkpoint {directory}: no such directory")
    try:
        man = json.loads(path.read_text())
    except FileNotFoundError:
        raise CheckpointError(f"checkpoint {directory}: no {MANIFEST} (not a checkpoint)") from None
    except (OSError, ValueError) as exc:
        raise CheckpointError(f"checkpoint {path}: unreadable ({exc})") from None
    if not isinstance(man, dict) or man.get("format") != FORMAT:
        got = man.get("format") if isinstance(man, dict) else None
        raise CheckpointError(f"checkpoint {path}: format {got!r}, this rig reads {FORMAT}")
    for key in ("scenario", "seed", "cycle", "t", "parts"):
        if key not in man:
            raise CheckpointError(f"checkpoint {path}: no {key!r}")
    return man


class _Restricted(pickle.Unpickler):
    def __init__(self, data: bytes, role: str, path: Path):
        super().__init__(io.BytesIO(data))
        self.allowed = (*FLOOR, *PARTS[role][1])
        self.role, self.path = role, path

    def find_class(self, module: str, name: str) -> Any:
        if module.split(".")[0] not in self.allowed:
            raise CheckpointError(
                f"checkpoint {self.path}: the {self.role} part names {module}.{name}; a "
                f"{self.role} part may name only {', '.join(self.allowed)}"
            )
        return super().find_class(module, name)


def read_part(directory: Path, role: str) -> tuple[Any, dict[str, Any]]:
    """One core of the checkpoint (and the manifest): hash, allowed modules and type checked."""
    if role not in PARTS:
        raise CheckpointError(f"checkpoint part {role!r}: one of {', '.join(PARTS)}")
    man = manifest(directory)
    path = Path(directory) / f"{role}.pkl"
    if role not in man["parts"]:
        raise CheckpointError(f"checkpoint {directory}: holds no {role} part")
    try:
        blob = path.read_bytes()
    except OSError as exc:
        raise CheckpointError(f"checkpoint {path}: unreadable ({exc})") from None
    code = man.get("code", {}).get(role)
    if code != code_fingerprint(role):
        rev = man.get("git", "unknown")
        was = (
            f"by other code (its {role} source {code}, revision {rev})"
            if code
            else f"before checkpoints recorded their code (revision {rev})"
        )
        raise CheckpointError(
            f"checkpoint {path}: written {was}; this checkout's {role} source is "
            f"{code_fingerprint(role)}: a core pickled by other code need not load into this "
            "code's classes; take the checkpoint again with this code"
        )
    return _load(blob, role, path, man["parts"][role], "the manifest's"), man


def _load(blob: bytes, role: str, path: Path, sha256: str, whose: str) -> Any:
    """One part from its bytes: hash (against `whose`), allowed modules and type checked."""
    if hashlib.sha256(blob).hexdigest() != sha256:
        raise CheckpointError(f"checkpoint {path}: its SHA-256 is not {whose} (damaged)")
    try:
        obj = _Restricted(blob, role, path).load()
    except CheckpointError:
        raise
    except Exception as exc:  # a pickle that does not load names its reason
        raise CheckpointError(f"checkpoint {path}: does not load ({exc})") from None
    if _type_name(obj) != PARTS[role][0]:
        raise CheckpointError(f"checkpoint {path}: a {_type_name(obj)}, not a {PARTS[role][0]}")
    return obj


def write_warm(path: Path, role: str, obj: Any, meta: dict[str, Any]) -> None:
    """Replace the warm-restart record at `path` with core `obj` of `role` (module doc)."""
    path = Path(path)
    if _type_name(obj) != PARTS[role][0]:
        raise CheckpointError(f"warm record {role}: a {_type_name(obj)}, not a {PARTS[role][0]}")
    blob = pickle.dumps(obj, protocol=5)
    head = {"format": FORMAT, **meta, "role": role, "sha256": hashlib.sha256(blob).hexdigest()}
    tmp = path.with_name(path.name + ".new")
    tmp.write_bytes(WARM_MAGIC + json.dumps(head, sort_keys=True).encode() + b"\n" + blob)
    os.replace(tmp, path)


def read_warm(path: Path, role: str) -> tuple[Any, dict[str, Any]]:
    """The core and header of the warm-restart record at `path` (CheckpointError naming the
    file and what is wrong: missing, not a record, another role, damaged)."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise CheckpointError(f"warm record {path}: unreadable ({exc})") from None
    if not data.startswith(WARM_MAGIC):
        raise CheckpointError(f"warm record {path}: not a warm-restart record")
    line, _, blob = data[len(WARM_MAGIC) :].partition(b"\n")
    try:
        head = json.loads(line)
    except ValueError as exc:
        raise CheckpointError(f"warm record {path}: header unreadable ({exc})") from None
    if not isinstance(head, dict) or head.get("format") != FORMAT:
        raise CheckpointError(f"warm record {path}: format {head!r}, this rig reads {FORMAT}")
    if head.get("role") != role:
        raise CheckpointError(f"warm record {path}: a {head.get('role')!r} record, not {role!r}")
    return _load(blob, role, path, str(head.get("sha256")), "its header's"), head
