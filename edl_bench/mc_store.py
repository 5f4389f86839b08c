"""A Monte Carlo campaign's directory (see edl_bench.mc): its manifest (mc.json: scenario,
seed, cases, the files and their hashes), one row per case (cases/case_NNNNNN.json, written
atomically as each case finishes) and the merged table (results.parquet, pyarrow).

The campaign flies a frozen copy of its inputs: at the start the whole config/ tree is
copied to DIR/inputs/config (under 1 MB) and the manifest names the copies, so editing
config/ while a campaign runs, or between its resumes, changes none of its cases (the
scenario's and the dispersions' relative references resolve inside the copy). A scenario,
dispersion or constraint file outside config/ is named where it is, and a resume refuses
to go on if its content changed (changed_files)."""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import sys
import time
from pathlib import Path

from edl_bench.mc_case import case_name, json_safe
from edl_bench.provenance import git_revision

FORMAT = 1


def _sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


class CampaignError(RuntimeError):
    pass


def manifest_path(out: Path) -> Path:
    return Path(out) / "mc.json"


def load_manifest(out: Path) -> dict:
    p = manifest_path(out)
    if not p.is_file():
        raise CampaignError(f"{out}: no Monte Carlo campaign here (no mc.json)")
    return json.loads(p.read_text())


def _spec_files(scenario: Path) -> dict[str, str]:
    """Every file a campaign's cases read, for the manifest's hashes: the scenario, the
    scenarios it starts from (`base:`) and each parameter file it names."""
    from edl_bench.scenario import load_scenario
    from edl_core.params import read_yaml

    spec = load_scenario(scenario)
    out = {"scenario": str(spec.path)}
    p: Path | None = spec.path
    while p is not None:
        raw = read_yaml(p)
        base = raw.get("base") if isinstance(raw, dict) else None
        p = (p.parent / base).resolve() if isinstance(base, str) else None
        if p is not None:
            out[f"base{len(out)}"] = str(p)
    out.update({f"files.{r}": str(f) for r, f in spec.files.items()})
    return out


def new_manifest(
    out: Path,
    scenario: str,
    seed: int,
    cases: int,
    dispersions: Path,
    constraints: Path,
    bags: bool,
) -> dict:
    from edl_bench.scenario import CONFIG_DIR, scenario_path

    spath = scenario_path(scenario).resolve()
    inputs = Path(out) / "inputs"
    inputs.mkdir(parents=True, exist_ok=True)
    frozen = inputs / "config"
    shutil.copytree(CONFIG_DIR, frozen, dirs_exist_ok=True)

    def copy_of(p: Path) -> Path:
        p = Path(p).resolve()
        return frozen / p.relative_to(CONFIG_DIR) if p.is_relative_to(CONFIG_DIR) else p

    spath, dispersions, constraints = copy_of(spath), copy_of(dispersions), copy_of(constraints)
    files = _spec_files(spath)
    return {
        "format": FORMAT,
        "scenario": str(spath),
        "seed": int(seed),
        "cases": int(cases),
        "dispersions": str(dispersions),
        "constraints": str(constraints),
        "bags": bool(bags),
        "files": files,
        "sha256": {k: _sha256(Path(v)) for k, v in files.items()}
        | {"dispersions": _sha256(dispersions), "constraints": _sha256(constraints)},
        "git": git_revision(),
        "created": time.strftime("%Y-%m-%d %H:%M:%S"),
        "command": " ".join(["edl", *sys.argv[1:]]) if sys.argv else "",
    }


def changed_files(man: dict) -> list[str]:
    """Files of the campaign whose content differs from when it started."""
    paths = dict(man["files"]) | {
        "dispersions": man["dispersions"],
        "constraints": man["constraints"],
    }
    bad = []
    for k, p in paths.items():
        if not Path(p).is_file() or _sha256(Path(p)) != man["sha256"].get(k):
            bad.append(f"{k} ({p})")
    return bad


def write_manifest(out: Path, man: dict) -> None:
    tmp = manifest_path(out).with_suffix(".json.tmp")
    tmp.write_text(json.dumps(man, indent=1) + "\n")
    tmp.replace(manifest_path(out))


def case_file(out: Path, i: int) -> Path:
    return Path(out) / "cases" / f"{case_name(i)}.json"


def write_row(out: Path, row: dict) -> Path:
    """One case's row, atomically (a killed run never leaves half a row)."""
    p = case_file(out, int(row["case"]))
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = p.with_name(f".{p.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(json_safe(row), sort_keys=True) + "\n")
    tmp.replace(p)
    return p


def read_rows(out: Path) -> list[dict]:
    rows = []
    for p in sorted((Path(out) / "cases").glob("case_*.json")):
        with contextlib.suppress(json.JSONDecodeError):
            rows.append(json.loads(p.read_text()))
    return sorted(rows, key=lambda r: int(r["case"]))


def merge(out: Path) -> Path:
    """cases/*.json -> results.parquet, one row per case in case order (pyarrow)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    rows = read_rows(out)
    keys: dict[str, None] = {}
    for r in rows:
        keys.update(dict.fromkeys(r))
    cols = {}
    for k in keys:
        vals = [r.get(k) for r in rows]
        if any(isinstance(v, float) for v in vals):
            vals = [None if v is None else float(v) for v in vals]
        cols[k] = pa.array(vals)
    table = pa.table(cols)
    path = Path(out) / "results.parquet"
    tmp = path.with_suffix(".parquet.tmp")
    pq.write_table(table, tmp)
    tmp.replace(path)
    return path


def read_results(out: Path):
    """results.parquet as a pyarrow Table (merged first if the rows are newer)."""
    import pyarrow.parquet as pq

    path = Path(out) / "results.parquet"
    rows = list((Path(out) / "cases").glob("case_*.json"))
    if not path.is_file() or any(p.stat().st_mtime > path.stat().st_mtime for p in rows):
        merge(out)
    return pq.read_table(path)
