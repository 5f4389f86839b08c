"""One Monte Carlo case, start to row: what a Dask worker runs (`fly_case`), and the row's
columns (the inputs drawn and applied, the Table 3 and Table 1 figures, the events, each
constraint's margin and the status) computed from a run's trace or bag. See edl_bench.mc
for the campaign."""

from __future__ import annotations

import json
import math
import os
import shutil
import socket
import time
import traceback
from functools import lru_cache
from pathlib import Path
from typing import Any

from edl_core.names import Ev, Source
from edl_core.seeds import case_seed

CASE_DIGITS = 6
# columns that differ between two flights of the same case (where and how fast it ran)
RUN_ONLY = ("wall_time_s", "run_wall_time_s", "worker")
STATUSES = ("ok", "violated", "incomplete", "failed")


def case_name(i: int) -> str:
    return f"case_{i:0{CASE_DIGITS}d}"


def json_safe(x: Any) -> Any:
    """JSON-safe: NaN and infinities become null, numpy scalars plain numbers."""
    if isinstance(x, dict):
        return {str(k): json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [json_safe(v) for v in x]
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


def scenario(path: str):
    """The scenario file's RunSpec, loaded once per worker while the file is unchanged."""
    return _load(_scenario, path)


def dispersions(path: str):
    return _load(_dispersions, path)


def constraints(path: str):
    return _load(_constraints, path)


def portable_files(files: dict[str, str], dispersions: Path) -> dict[str, str]:
    """The files a case swapped in (a wind profile), relative to the dispersion file's
    directory, as its options are written: the same row whichever copy of the inputs the
    campaign flies (edl_bench.mc_store: each campaign its own)."""
    base = Path(dispersions).resolve().parent
    return {k: os.path.relpath(Path(v).resolve(), base) for k, v in files.items()}


def resolved_files(files: dict[str, str], dispersions: Path) -> dict[str, str]:
    """portable_files undone: absolute paths beside the campaign's dispersion file."""
    base = Path(dispersions).resolve().parent
    return {k: str((base / v).resolve()) for k, v in files.items()}


def input_columns(disp, applied) -> dict[str, Any]:
    row: dict[str, Any] = {}
    for r in disp.rows:
        row[f"in_{r.name}"] = applied.draws.get(r.name)
        row[f"applied_{r.name}"] = bool(applied.applied.get(r.name, False))
    row["edits_json"] = json.dumps(json_safe(applied.edits), sort_keys=True)
    row["files_json"] = json.dumps(portable_files(applied.files, disp.path), sort_keys=True)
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
        "edl_mc.applied": json.dumps(json_safe(applied.record()), sort_keys=True),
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
        spec = scenario(job["scenario"])
        disp = dispersions(job["dispersions"])
        cons = constraints(job["constraints"])
        row["scenario"] = spec.name
        from edl_bench.dispersions import Applied

        draws = disp.sample(seed, i)
        row.update(input_columns(disp, Applied(draws, {}, {}, {}, {})))
        applied = disp.apply(spec, draws, label=f"case {i} of seed {seed}")
        row.update(input_columns(disp, applied))
        bag = Path(job["bag_dir"]) if job.get("bag_dir") else None
        if bag is not None:
            shutil.rmtree(bag, ignore_errors=True)  # a partial bag of an interrupted run
        trace = TraceSink(start="mortar_fire")  # every figure is of the flight from there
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
    return json_safe(row)
