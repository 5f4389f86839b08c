"""`edl mc`: the paper's Monte Carlo (sec. VI.D), dispersed cases of a scenario on Dask.

    edl mc --cases 2000 --seed S --out DIR [--scenario nominal] [--workers N]
           [--scheduler ADDRESS] [--resume] [--bags] [--dispersions FILE]
    edl mc case DIR I [--mode inprocess|bench]     re-fly case I alone, with its full bag
    edl mc report DIR                              merge the rows, write the report

Each case is the scenario with its dispersions applied (config/dispersions/phoenix_mc.yaml:
edits of named parameters, edl_bench/dispersions.py) and run seed case_seed(S, I) (the IMU's
and the radar's own random errors), flown in process by a Dask worker: a LocalCluster of
one single-threaded worker process per core by default (the cores are not thread-safe, and
numba and numpy hold the GIL), or the cluster of `--scheduler`. The worker keeps a light
trace of the run (edl_bench.bagdata.TraceSink, no bag) and returns the case's row: every
drawn input and whether it was applied, the applied edits, the Table 3 and Table 1
figures, the deploy conditions, the event times, each constraint's figure, margin and
status (config/constraints/phoenix.yaml), the case's status and wall time. A case that
raises returns a row with its error and traceback; the run goes on.

DIR holds: mc.json (the campaign: scenario, seed, cases, files and their hashes), inputs/
(copies of the dispersion and constraint files), cases/case_NNNNNN.json (one row per case,
written by the client as each case finishes, so an interrupted run loses only the cases in
flight and `--resume` flies the rest), results.parquet (the rows merged, one per case, at
the end and by `edl mc report`), report/ (edl_bench/mc_report.py) and, with --bags,
bags/case_NNNNNN/ (each case's bag, zstd chunks, written by the worker: on a cluster of
several machines DIR must then be on a file system they share).

A case's row depends only on (S, I) and the files: not on the worker, the number of
workers or the order in which cases finish (the wall time and the worker's name aside).
`edl mc case` flies one case again from its recorded edits, in process or on the ROS 2
bench, records its full bag (the bag's custom metadata says which case it is and holds the
applied dispersions), computes the row from the bag and compares it with the recorded one.
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import json
import logging
import math
import os
import shutil
import socket
import sys
import time
import traceback
import uuid
from functools import lru_cache
from pathlib import Path
from typing import Any

from edl_bench.provenance import git_revision
from edl_core.names import Ev, Source
from edl_core.params import ParameterError
from edl_core.seeds import case_seed

REPO = Path(__file__).resolve().parent.parent
FORMAT = 1
CASE_DIGITS = 6
# columns that differ between two flights of the same case (where and how fast it ran)
RUN_ONLY = ("wall_time_s", "run_wall_time_s", "worker")
STATUSES = ("ok", "violated", "incomplete", "failed")


def case_name(i: int) -> str:
    return f"case_{i:0{CASE_DIGITS}d}"


def _sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _clean(x: Any) -> Any:
    """JSON-safe: NaN and infinities become null, numpy scalars plain numbers."""
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if hasattr(x, "item") and not isinstance(x, (str, bytes)):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


# ------------------------------------------------------------------ one case's outcome
def case_figures(data) -> dict[str, float]:
    """Every figure of a case row, from the run's decoded data (a trace or a bag): the
    paper's Table 3 and Table 1 quantities, the deploy conditions, the antenna rate while
    the radar is on, where and how it landed (edl_bench.metrics)."""
    import numpy as np

    from edl_bench import metrics

    f: dict[str, float] = {}
    f.update(metrics.table3(data))
    f.update(metrics.table1(data))
    f.update(metrics.deploy_conditions(data))
    f["max_rate_radar_on_dps"] = metrics.max_rate_with_radar_on(data)
    tr = data.truth
    if tr is not None and len(tr):
        if np.any(np.isfinite(tr.chute_drag)):
            f["peak_parachute_drag_n"] = float(np.nanmax(tr.chute_drag))
        riser = tr.line_peak.get("riser")
        if riser is not None and np.any(np.isfinite(riser)):
            f["peak_riser_force_n"] = float(np.nanmax(riser))
        sep = data.event(Ev.LANDER_SEPARATION, Source.SIM)
        if sep is not None:
            k = tr.index_of_cycle(sep.cycle)
            f["separation_agl_m"] = float(tr.agl[k])
            f["descent_speed_at_separation_mps"] = float(-tr.v_enu[k, 2])
    td = data.touchdown
    if td is not None:
        f["touchdown_east_m"] = float(td.position_enu[0])
        f["touchdown_north_m"] = float(td.position_enu[1])
        f["touchdown_attitude_deg"] = math.degrees(td.attitude)
        f["touchdown_rate_dps"] = math.degrees(td.rate)
    return {k: float(v) for k, v in f.items()}


def event_columns(data) -> dict[str, Any]:
    """Time [s] and cycle of the first event of each name from each source."""
    out: dict[str, Any] = {}
    for src in (Source.SIM, Source.FSW):
        for ev in Ev:
            e = data.event(ev, src)
            out[f"t_{src}_{ev}_s"] = None if e is None else float(e.t)
            out[f"cycle_{src}_{ev}"] = None if e is None else int(e.cycle)
    return out


def outcome(data, result: dict, constraints) -> dict[str, Any]:
    """The flown part of a case row: figures, events, constraints, status."""
    figs = case_figures(data)
    row: dict[str, Any] = {
        "finish_reason": str(result.get("finish_reason", "")),
        "sim_time_s": float(result.get("sim_time_s", math.nan)),
        "cycles": int(result.get("cycles", -1)),
        "landed": data.touchdown is not None,
        "run_wall_time_s": float(result.get("wall_time_s", math.nan)),
    }
    row.update(figs)
    row.update(event_columns(data))
    row["events_json"] = json.dumps(
        [[str(e.name), str(e.source), int(e.cycle), float(e.t)] for e in data.events]
    )
    violated = []
    for c in constraints:
        v, margin, status = c.check(figs)
        row[f"value_{c.name}"] = v
        row[f"margin_{c.name}"] = margin
        row[f"status_{c.name}"] = status
        if status == "violated":
            violated.append(c.name)
    row["violations"] = ",".join(violated)
    if violated:
        row["status"] = "violated"
    elif data.touchdown is None:
        row["status"] = "incomplete"
    else:
        row["status"] = "ok"
    return row


# ------------------------------------------------------------------ the worker's function
@lru_cache(maxsize=8)
def _scenario(path: str, mtime: float):
    from edl_bench.scenario import load_scenario

    return load_scenario(path)


@lru_cache(maxsize=8)
def _dispersions(path: str, mtime: float):
    from edl_bench.dispersions import load_dispersions

    return load_dispersions(path)


@lru_cache(maxsize=8)
def _constraints(path: str, mtime: float):
    from edl_bench.constraints import load_constraints

    return load_constraints(path)


def _load(kind, path: str):
    return kind(str(path), Path(path).stat().st_mtime)


def input_columns(disp, applied) -> dict[str, Any]:
    row: dict[str, Any] = {}
    for r in disp.rows:
        row[f"in_{r.name}"] = applied.draws.get(r.name)
        row[f"applied_{r.name}"] = bool(applied.applied.get(r.name, False))
    row["edits_json"] = json.dumps(_clean(applied.edits), sort_keys=True)
    row["files_json"] = json.dumps(applied.files, sort_keys=True)
    row["not_applied_json"] = json.dumps(applied.not_applied, sort_keys=True)
    return row


def bag_custom_data(job: dict, applied) -> dict[str, str]:
    """The bag's custom metadata: which case of which campaign it is, and what it applied."""
    return {
        "edl_mc.case": str(job["case"]),
        "edl_mc.campaign_seed": str(job["seed"]),
        "edl_mc.run_seed": str(case_seed(job["seed"], job["case"])),
        "edl_mc.scenario": str(job["scenario"]),
        "edl_mc.dispersions": str(job["dispersions"]),
        "edl_mc.applied": json.dumps(_clean(applied.record()), sort_keys=True),
    }


def fly_case(job: dict) -> dict[str, Any]:
    """One case, start to row (runs on a Dask worker; never raises for the case's own
    errors: they are the row's)."""
    from edl_bench.bagdata import TraceSink
    from edl_bench.inprocess import run_inprocess

    t0 = time.perf_counter()
    i, seed = int(job["case"]), int(job["seed"])
    row: dict[str, Any] = {
        "case": i,
        "status": "failed",
        "campaign_seed": seed,
        "run_seed": case_seed(seed, i),
        "worker": f"{socket.gethostname()}:{os.getpid()}",
        "error": None,
        "traceback": None,
    }
    try:
        spec = _load(_scenario, job["scenario"])
        disp = _load(_dispersions, job["dispersions"])
        cons = _load(_constraints, job["constraints"])
        row["scenario"] = spec.name
        from edl_bench.dispersions import Applied

        draws = disp.sample(seed, i)
        row.update(input_columns(disp, Applied(draws, {}, {}, {}, {})))
        applied = disp.apply(spec, draws, label=f"case {i} of seed {seed}")
        row.update(input_columns(disp, applied))
        bag = Path(job["bag_dir"]) if job.get("bag_dir") else None
        if bag is not None:
            shutil.rmtree(bag, ignore_errors=True)  # a partial bag of an interrupted run
        trace = TraceSink()
        res = run_inprocess(
            applied.spec,
            row["run_seed"],
            bag,
            custom_data=bag_custom_data(job, applied) if bag is not None else None,
            trace=trace,
            compression="zstd" if bag is not None else None,
        )
        row.update(outcome(trace.data(), res, cons))
    except Exception as exc:  # noqa: BLE001 - a case's failure is recorded, not raised
        row["status"] = "failed"
        row["error"] = f"{type(exc).__name__}: {exc}"
        row["traceback"] = traceback.format_exc()
    row["wall_time_s"] = time.perf_counter() - t0
    return _clean(row)


# ------------------------------------------------------------------ the campaign directory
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
    from edl_bench.scenario import scenario_path

    spath = scenario_path(scenario).resolve()
    files = _spec_files(spath)
    inputs = Path(out) / "inputs"
    inputs.mkdir(parents=True, exist_ok=True)
    shutil.copy2(dispersions, inputs / Path(dispersions).name)
    shutil.copy2(constraints, inputs / Path(constraints).name)
    return {
        "format": FORMAT,
        "scenario": str(spath),
        "seed": int(seed),
        "cases": int(cases),
        "dispersions": str(Path(dispersions).resolve()),
        "constraints": str(Path(constraints).resolve()),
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
    tmp.write_text(json.dumps(_clean(row), sort_keys=True) + "\n")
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


# ------------------------------------------------------------------ running on Dask
@contextlib.contextmanager
def dask_client(workers: int, scheduler: str | None):
    """A client of the given scheduler, or of a LocalCluster of `workers` processes with
    one thread each (closed on exit)."""
    from distributed import Client, LocalCluster

    if scheduler:
        with Client(scheduler) as client:
            yield client
        return
    with (
        LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client


class _Bar:
    """The progress bar (rich): cases done of all, failed, rate, elapsed and time left."""

    def __init__(self, total: int, done: int, failed: int, show: bool):
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self.t0 = time.perf_counter()
        self.new = 0
        self.progress = Progress(
            TextColumn("edl mc"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("failed {task.fields[failed]}"),
            TextColumn("{task.fields[rate]}"),
            TimeElapsedColumn(),
            TextColumn("left"),
            TimeRemainingColumn(),
            console=Console(stderr=True),
            disable=not show,
        )
        self.task = self.progress.add_task(
            "mc", total=total, completed=done, failed=failed, rate="- cases/h"
        )
        self.failed = failed

    def __enter__(self):
        self.progress.__enter__()
        return self

    def __exit__(self, *exc):
        self.progress.__exit__(*exc)

    def advance(self, failed: bool) -> None:
        self.new += 1
        self.failed += int(failed)
        dt = time.perf_counter() - self.t0
        rate = f"{3600.0 * self.new / dt:.0f} cases/h" if dt > 0 else "- cases/h"
        self.progress.update(self.task, advance=1, failed=self.failed, rate=rate)


def _failed_row(i: int, seed: int, exc: BaseException) -> dict:
    """A case whose task itself failed on the cluster (its worker died, say)."""
    return _clean(
        {
            "case": i,
            "status": "failed",
            "campaign_seed": seed,
            "run_seed": case_seed(seed, i),
            "error": f"{type(exc).__name__}: {exc}",
            "traceback": "".join(traceback.format_exception(type(exc), exc, exc.__traceback__)),
            "worker": None,
            "wall_time_s": None,
        }
    )


def run_campaign(
    out: Path,
    scenario: str | None = None,
    seed: int | None = None,
    cases: int | None = None,
    dispersions: Path | None = None,
    constraints: Path | None = None,
    workers: int = 0,
    scheduler: str | None = None,
    resume: bool = False,
    bags: bool = False,
    retry_failed: bool = False,
    progress: bool = True,
    report: bool = True,
    log=print,
) -> dict:
    """Fly the campaign's cases that have no row yet; returns counts by status."""
    from edl_bench.constraints import DEFAULT_CONSTRAINTS
    from edl_bench.dispersions import DEFAULT_DISPERSIONS, load_dispersions

    out = Path(out)
    if manifest_path(out).is_file():
        if not resume:
            raise CampaignError(f"{out} holds a campaign; --resume to finish it, or another --out")
        man = load_manifest(out)
        for key, val in (("seed", seed), ("scenario", scenario)):
            if key == "scenario" and val is not None:
                from edl_bench.scenario import scenario_path

                val = str(scenario_path(val).resolve())
            if val is not None and val != man[key]:
                raise CampaignError(f"--{key} {val} differs from the campaign's {man[key]}")
        if cases is not None and cases < man["cases"]:
            raise CampaignError(f"--cases {cases}: the campaign has {man['cases']} already")
        bad = changed_files(man)
        if bad:
            raise CampaignError(
                "files changed since the campaign started (a resumed campaign would mix two "
                "models): " + ", ".join(bad) + "; start a new --out"
            )
        if cases is not None and cases > man["cases"]:
            man["cases"] = int(cases)
        bags = bool(man["bags"])
        rev = git_revision()
        if rev != man["git"]:
            log(
                f"edl mc: WARNING the code changed since the campaign started ({man['git']} -> "
                f"{rev}): the cases flown now fly this code"
            )
    else:
        if resume and out.exists() and any(out.iterdir()):
            raise CampaignError(f"{out}: --resume, but no campaign here (no mc.json)")
        if cases is None or seed is None:
            raise CampaignError("a new campaign needs --cases and --seed")
        out.mkdir(parents=True, exist_ok=True)
        man = new_manifest(
            out,
            scenario or "nominal",
            seed,
            cases,
            dispersions or DEFAULT_DISPERSIONS,
            constraints or DEFAULT_CONSTRAINTS,
            bags,
        )
    write_manifest(out, man)
    disp = load_dispersions(man["dispersions"])
    seed, n = int(man["seed"]), int(man["cases"])
    rows = {int(r["case"]): r for r in read_rows(out)}
    todo = [
        i for i in range(n) if i not in rows or (retry_failed and rows[i].get("status") == "failed")
    ]
    done = n - len(todo)
    failed = sum(1 for i, r in rows.items() if i < n and i not in todo and r["status"] == "failed")
    workers = workers or os.cpu_count() or 1
    where = scheduler or f"a local cluster of {workers} worker process(es)"
    log(
        f"edl mc: {man['scenario']} seed {seed}: {n} cases, {done} done, {len(todo)} to fly "
        f"on {where}"
    )
    for name, why in _not_applied(disp, man, seed, 0).items():
        log(f"edl mc: WARNING dispersion {name} is not applied: {why}")
    counts = {s: 0 for s in STATUSES}
    interrupted = False
    if todo:
        jobs = {
            i: {
                "case": i,
                "seed": seed,
                "scenario": man["scenario"],
                "dispersions": man["dispersions"],
                "constraints": man["constraints"],
                "bag_dir": str(out / "bags" / case_name(i)) if bags else None,
            }
            for i in todo
        }
        tag = uuid.uuid4().hex[:8]
        try:
            with dask_client(workers, scheduler) as client, _Bar(n, done, failed, progress) as bar:
                from distributed import as_completed

                futs = {
                    client.submit(
                        fly_case, jobs[i], key=f"edl-mc-{tag}-{case_name(i)}", pure=False
                    ): i
                    for i in todo
                }
                for fut in as_completed(futs):
                    i = futs[fut]
                    try:
                        row = fut.result()
                    except Exception as exc:  # noqa: BLE001 - the task died, not the case
                        row = _failed_row(i, seed, exc)
                    write_row(out, row)
                    fut.release()
                    bar.advance(row["status"] == "failed")
        except KeyboardInterrupt:
            interrupted = True
    rows = {int(r["case"]): r for r in read_rows(out)}
    for i in range(n):
        if i in rows:
            counts[rows[i]["status"]] = counts.get(rows[i]["status"], 0) + 1
    if rows:
        merge(out)
    missing = n - sum(counts.values())
    log(
        "edl mc: "
        + ", ".join(f"{v} {k}" for k, v in counts.items())
        + (f", {missing} not flown" if missing else "")
    )
    if interrupted:
        log(f"edl mc: interrupted; `edl mc --out {out} --resume` flies the rest")
        raise KeyboardInterrupt
    if report and rows:
        from edl_bench.mc_report import write_report

        log(f"edl mc: results {out / 'results.parquet'}")
        log(f"edl mc: report  {write_report(out)}")
    return {**counts, "missing": missing}


def _not_applied(disp, man: dict, seed: int, i: int) -> dict[str, str]:
    """The rows case i's scenario cannot take (the same for every case unless a file choice
    brings a file that has a key the others lack)."""
    spec = _load(_scenario, man["scenario"])
    return disp.apply(spec, disp.sample(seed, i), label="check").not_applied


# ------------------------------------------------------------------ one case again
def rerun_case(
    out: Path,
    i: int,
    mode: str = "inprocess",
    dest: Path | None = None,
    timeout: float = 30.0,
    log=print,
) -> dict:
    """Fly case i of the campaign in `out` again, alone, with its full bag; compare the row
    computed from the bag with the recorded one. Returns the comparison."""
    from edl_bench.bagdata import read_run
    from edl_bench.summary import write_summary

    man = load_manifest(out)
    seed = int(man["seed"])
    disp = _dispersions(man["dispersions"], Path(man["dispersions"]).stat().st_mtime)
    cons = _constraints(man["constraints"], Path(man["constraints"]).stat().st_mtime)
    spec0 = _load(_scenario, man["scenario"])
    p = case_file(out, i)
    recorded = json.loads(p.read_text()) if p.is_file() else None
    label = f"case {i} of seed {seed}"
    applied = disp.apply(spec0, disp.sample(seed, i), label=label)
    notes = []
    if changed_files(man):
        notes.append("files changed since the campaign: " + ", ".join(changed_files(man)))
    if recorded is not None and recorded.get("edits_json") is not None:
        rec_edits = json.loads(recorded["edits_json"])
        rec_files = json.loads(recorded["files_json"])
        if rec_edits != _clean(applied.edits) or rec_files != applied.files:
            notes.append(
                "the dispersions drawn now differ from the recorded ones: flying the recorded edits"
            )
            spec = spec0.with_files(rec_files) if rec_files else spec0
            applied.edits, applied.files = rec_edits, rec_files
            applied.spec = spec.with_edits(rec_edits, label) if rec_edits else spec
            from edl_bench.uplink import with_case_uplink

            applied.spec = with_case_uplink(applied.spec, label)
    dest = Path(dest) if dest else Path(out) / "rerun" / f"{case_name(i)}_{mode}"
    if dest.exists() and any(dest.iterdir()):
        dest = dest.with_name(f"{dest.name}_{time.strftime('%Y%m%d-%H%M%S')}")
    dest.mkdir(parents=True, exist_ok=True)
    job = {"case": i, "seed": seed, "scenario": man["scenario"], "dispersions": man["dispersions"]}
    custom = bag_custom_data(job, applied)
    run_seed = case_seed(seed, i)
    t0 = time.perf_counter()
    if mode == "bench":
        from edl_bench.launcher import run_bench

        res = run_bench(applied.spec, run_seed, dest, timeout=timeout, custom=custom)
    else:
        from edl_bench.inprocess import run_inprocess

        res = run_inprocess(applied.spec, run_seed, dest, custom_data=custom)
    data = read_run(dest)
    row = {"case": i, "campaign_seed": seed, "run_seed": run_seed, "scenario": spec0.name}
    row.update(input_columns(disp, applied))
    row.update(outcome(data, res, cons))
    row = _clean(row)
    write_summary(
        dest,
        dest,
        applied.spec.name,
        mode,
        run_seed,
        {"wall_time_s": time.perf_counter() - t0},
        data=data,
    )
    cmp = compare_rows(recorded, row) if recorded is not None else {"recorded": False}
    cmp.update(case=i, mode=mode, bag=str(dest), notes=notes)
    (dest / "comparison.json").write_text(json.dumps(cmp, indent=1) + "\n")
    (dest / "row.json").write_text(json.dumps(row, sort_keys=True, indent=1) + "\n")
    return cmp


def compare_rows(recorded: dict, row: dict) -> dict:
    """Where a re-flown row differs from the recorded one (run-only columns aside): events
    (name, source, cycle, time) and every figure, exactly."""
    if recorded.get("status") == "failed":
        return {
            "recorded": True,
            "same": False,
            "differences": ["the recorded case failed: " + str(recorded.get("error"))],
        }
    diffs = []
    ev_a, ev_b = json.loads(recorded["events_json"]), json.loads(row["events_json"])
    if ev_a != ev_b:
        diffs.append(
            f"events: recorded {len(ev_a)}, now {len(ev_b)}; first difference "
            + str(
                next(
                    ((a, b) for a, b in zip(ev_a, ev_b, strict=False) if a != b),
                    (ev_a[len(ev_b) :] or ev_b[len(ev_a) :])[:1],
                )
            )
        )
    keys = (set(recorded) | set(row)) - set(RUN_ONLY) - {"traceback", "events_json"}
    n_equal = 0
    for k in sorted(keys):
        a, b = recorded.get(k), row.get(k)
        if a == b:
            n_equal += 1
        else:
            diffs.append(f"{k}: recorded {a!r}, now {b!r}")
    return {
        "recorded": True,
        "same": not diffs,
        "equal_columns": n_equal,
        "events": len(ev_b),
        "differences": diffs,
    }


# ------------------------------------------------------------------ command line
def cmd_mc(args: argparse.Namespace) -> int:
    sub = getattr(args, "mc_cmd", None)
    try:
        if sub == "case":
            return _cmd_case(args)
        if sub == "report":
            from edl_bench.mc_report import write_report

            merge(args.dir)
            print(f"edl mc: results {Path(args.dir) / 'results.parquet'}")
            print(f"edl mc: report  {write_report(Path(args.dir))}")
            return 0
        if not args.out:
            print("edl mc: --out DIR is required", file=sys.stderr)
            return 2
        res = run_campaign(
            Path(args.out),
            scenario=args.scenario,
            seed=args.seed,
            cases=args.cases,
            dispersions=Path(args.dispersions) if args.dispersions else None,
            constraints=Path(args.constraints) if args.constraints else None,
            workers=args.workers,
            scheduler=args.scheduler,
            resume=args.resume,
            bags=args.bags,
            retry_failed=args.retry_failed,
            progress=not args.no_progress,
        )
    except (CampaignError, ParameterError, FileNotFoundError) as exc:
        print(f"edl mc: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    return 0 if res["missing"] == 0 else 1


def _cmd_case(args: argparse.Namespace) -> int:
    cmp = rerun_case(
        Path(args.dir),
        int(args.case),
        args.mode,
        Path(args.out) if args.out else None,
        args.timeout,
    )
    for note in cmp.get("notes", []):
        print(f"edl mc case: note: {note}")
    print(f"edl mc case: bag {cmp['bag']}")
    if not cmp.get("recorded"):
        print("edl mc case: no recorded row to compare with")
        return 0
    if cmp["same"]:
        print(
            f"edl mc case: {args.mode} run equals the recorded row: the same "
            f"{cmp['events']} events at the same cycles, {cmp['equal_columns']} columns "
            "equal"
        )
        return 0
    print(f"edl mc case: {args.mode} run differs from the recorded row:")
    for d in cmp["differences"][:40]:
        print(f"  {d}")
    return 1


def add_parser(sub) -> None:
    m = sub.add_parser(
        "mc",
        help="Monte Carlo: dispersed cases of a scenario on Dask",
        description=__doc__.split("\n\n")[1],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    m.add_argument("--cases", type=int, default=None, help="number of cases (a new campaign)")
    m.add_argument("--seed", type=int, default=None, help="campaign seed")
    m.add_argument("--out", default=None, help="campaign directory")
    m.add_argument(
        "--scenario", default=None, help="name in config/scenarios or path (default nominal)"
    )
    m.add_argument(
        "--workers", type=int, default=0, help="local worker processes (default: one per core)"
    )
    m.add_argument(
        "--scheduler",
        default=None,
        help="address of a running Dask scheduler (tcp://host:8786) instead of a local cluster",
    )
    m.add_argument("--resume", action="store_true", help="fly the cases DIR has no row for")
    m.add_argument(
        "--retry-failed", action="store_true", help="with --resume: fly failed cases again too"
    )
    m.add_argument("--bags", action="store_true", help="keep each case's bag (zstd)")
    m.add_argument(
        "--dispersions",
        default=None,
        help="dispersion file (default config/dispersions/phoenix_mc.yaml)",
    )
    m.add_argument(
        "--constraints",
        default=None,
        help="constraint file (default config/constraints/phoenix.yaml)",
    )
    m.add_argument("--no-progress", action="store_true", help="no progress bar")
    m.set_defaults(func=cmd_mc)
    ms = m.add_subparsers(dest="mc_cmd")
    c = ms.add_parser("case", help="fly one case again alone, with its full bag")
    c.add_argument("dir")
    c.add_argument("case", type=int)
    c.add_argument("--mode", choices=("inprocess", "bench"), default="inprocess")
    c.add_argument("--out", default=None, help="default DIR/rerun/case_NNNNNN_<mode>")
    c.add_argument("--timeout", type=float, default=30.0, help="bench stall timeout [s]")
    c.set_defaults(func=cmd_mc)
    r = ms.add_parser("report", help="merge the rows and write the report")
    r.add_argument("dir")
    r.set_defaults(func=cmd_mc)
