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

The code: this module (the campaign on Dask, the command line), edl_bench.mc_case (one
case: the worker's function and the row's columns), edl_bench.mc_store (the campaign
directory), edl_bench.mc_rerun (`edl mc case`), edl_bench.mc_report (the report).
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import os
import sys
import time
import traceback
import uuid
from pathlib import Path

from edl_bench import mc_case
from edl_bench.mc_case import (
    CASE_DIGITS,
    RUN_ONLY,
    STATUSES,
    bag_custom_data,
    case_figures,
    case_name,
    event_columns,
    fly_case,
    input_columns,
    json_safe,
    outcome,
)
from edl_bench.mc_rerun import compare_rows, rerun_case
from edl_bench.mc_store import (
    FORMAT,
    CampaignError,
    case_file,
    changed_files,
    load_manifest,
    manifest_path,
    merge,
    new_manifest,
    read_results,
    read_rows,
    write_manifest,
    write_row,
)
from edl_bench.provenance import git_revision
from edl_core.params import ParameterError
from edl_core.seeds import case_seed

__all__ = [  # the campaign's whole interface, from its three modules
    "CASE_DIGITS",
    "FORMAT",
    "RUN_ONLY",
    "STATUSES",
    "CampaignError",
    "bag_custom_data",
    "case_figures",
    "case_file",
    "case_name",
    "compare_rows",
    "dask_client",
    "event_columns",
    "fly_case",
    "input_columns",
    "load_manifest",
    "merge",
    "outcome",
    "read_results",
    "read_rows",
    "rerun_case",
    "run_campaign",
]

REPO = Path(__file__).resolve().parent.parent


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
    import dask

    with (
        dask.config.set(QUIET_WORKERS),  # the worker processes take the config at spawn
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


# A local cluster's workers without the dashboard's periodic work. A case is one long task
# of Python on one core; a worker's event loop, woken every 10-500 ms by the statistical
# profiler, the blocked-loop tick, the system and the memory monitors, took the GIL from it
# often enough that the same case flew 1.23-1.38 times as long in a default worker as in a
# plain process, and 1.05-1.12 times with these (paired, case 1 of seed 1, five pairs
# each). Nothing here reads those figures; the memory limit is still enforced, checked
# every 2 s instead of 0.1 s (a case holds a few hundred MB). What is left of the gap is the
# loop itself (the same case run inside the worker's loop thread took 1.00 of a plain
# process), mostly its heartbeat RPC every 0.5 s, whose interval the scheduler sets and no
# configuration key does; the system monitor's disk counters are not it (0.998 off).
QUIET_WORKERS = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.tick.limit": "30s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "2s",
}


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
    return json_safe(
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
    spec = mc_case.scenario(man["scenario"])
    return disp.apply(spec, disp.sample(seed, i), label="check").not_applied


# ------------------------------------------------------------------ command line
def cmd_mc(args: argparse.Namespace) -> int:
    sub = getattr(args, "mc_cmd", None)
    try:
        if sub == "case":
            from edl_bench.mc_rerun import cmd_case

            return cmd_case(args)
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
