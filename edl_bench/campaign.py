"""`edl faults`: a fault campaign, every plan of config/faults (or those named) flown in
process, lock-step, in parallel where cores allow, with one table of outcomes (a plan of
process faults flies on the bench in real time at x1: they need both).

    edl faults [PLAN ...] [--out docs/faults] [--bags DIR] [--jobs N] [--seed N]

Each plan flies on its own scenario (`scenario:` in the plan, else nominal); each run
keeps its bag and summary.json under `--bags` (default bags/faults/<plan>), and the
campaign writes `<out>/README.md` (the table, each fault's onset and end, each expected
outcome with its evidence, and the command that made it) and `<out>/campaign.json`. Exit
0 when every expectation of every plan held, 5 when one failed, 2 on a bad plan.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from edl_core.params import ParameterError

REPO = Path(__file__).resolve().parent.parent


def fly(plan_file: str, bags: str, seed: int) -> dict:
    """One plan in process: its summary with the fault checks (a worker process)."""
    from edl_bench.bagdata import read_run
    from edl_bench.cli import add_faults
    from edl_bench.cores import validate
    from edl_bench.inprocess import run_inprocess
    from edl_bench.summary import write_summary
    from fault_node.plan import load_plan

    plan = load_plan(plan_file)
    spec = validate(plan.scenario or "nominal", seed)
    out = Path(bags) / plan.name
    if out.exists():
        for f in out.iterdir():
            if f.is_file():
                f.unlink()
    out.mkdir(parents=True, exist_ok=True)
    if plan.process_only:  # process faults: on the bench, in real time (x1)
        from edl_bench.cli import add_timing
        from edl_bench.launcher import run_bench

        mode = "bench"
        with tempfile.TemporaryDirectory(prefix="edl-campaign-") as tmp:
            start = None
            if plan.checkpoint is not None:  # from the minutes that matter (fault_node.plan)
                start = _checkpoint(spec, seed, Path(tmp), plan.checkpoint)
            res = run_bench(
                spec, seed, out, plan=plan, pacing=("realtime", 1.0, "count"), checkpoint=start
            )
    else:
        mode = "inprocess"
        res = run_inprocess(spec, seed, out, plan=plan)
    extra = {"run_wall_time_s": res["wall_time_s"]}
    summary = write_summary(out, out, spec.name, mode, seed, extra, data=read_run(out))
    if mode == "bench":
        summary = add_timing(out, summary)
    return add_faults(out, summary, plan, res["finish_reason"])


def _checkpoint(spec, seed: int, out: Path, when: str) -> Path:
    """Fly the scenario in process without a bag to a checkpoint after `when`, written to
    OUT/checkpoints/WHEN (what the bench run then starts from)."""
    from edl_bench.checkpoints import Writer
    from edl_bench.inprocess import run_inprocess

    writer = Writer(out, [when], spec, seed)
    run_inprocess(spec, seed, None, checkpoints=writer)
    if when not in writer.written:
        raise ValueError(f"checkpoint after {when}: the {spec.name} run never got there")
    return writer.written[when]


def _fmt(v, unit: str = "", nd: int = 2) -> str:
    return "-" if v is None else f"{v:.{nd}f}{unit}"


def table(rows: list[dict], command: str, seed: int) -> str:
    ok = sum(1 for r in rows if r["faults"]["passed"])
    lines = [
        "# Fault campaign",
        "",
        f"Made by `{command}` (in process, lock-step, seed {seed}; the same plans fly on the",
        "bench with `edl run --faults PLAN`, and a bench test holds the two equal byte for",
        "byte; a plan of process faults flies on the bench in real time at x1, as it must).",
        f"{ok} of {len(rows)} plans met every expected outcome. A failed expectation",
        "is a finding about the flight software (or the plan), not a broken run. The drop has",
        "no descent engines: its lander falls freely from separation, hence its touchdown",
        "speeds.",
        "",
        "| plan | scenario | faults (onset to end; messages or commands changed, for the "
        "radar's own faults cycles) | expected "
        "outcomes | touchdown v / h [m/s] | result |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        fr = r["faults"]
        faults = "<br>".join(
            f"{f['kind']} `{f['name']}`: "
            + (
                "never active"
                if f["onset_t"] is None
                else f"{f['onset_t']:.2f} s to "
                + ("the end" if f["end_t"] is None else f"{f['end_t']:.2f} s")
                + ("" if f["affected"] is None else f", {f['affected']}")
            )
            for f in fr["faults"]
        )
        exp = f"{sum(e['passed'] for e in fr['expectations'])}/{len(fr['expectations'])}"
        fig = r["figures"]
        td = (
            f"{_fmt(fig.get('touchdown_vertical_speed_mps'))} / "
            f"{_fmt(fig.get('touchdown_horizontal_speed_mps'))}"
        )
        verdict = "pass" if fr["passed"] else "**FAIL**"
        where = r["scenario"] + (" (bench, real time x1)" if r.get("mode") == "bench" else "")
        lines.append(f"| {fr['plan']} | {where} | {faults} | {exp} | {td} | {verdict} |")
    lines += ["", "## Expected outcomes and evidence", ""]
    for r in rows:
        fr = r["faults"]
        lines += [f"### {fr['plan']}", "", fr["description"], ""]
        lines += [f"Plan: `{Path(fr['file']).relative_to(REPO)}`", ""]
        for e in fr["expectations"]:
            mark = "pass" if e["passed"] else "**FAIL**"
            lines.append(f"- {mark}: {e['expect']} ({e['evidence']})")
        evs = [e for e in r["events"] if e["name"].startswith("fault_")]
        names = sorted({e["name"] for e in evs})
        lines += [
            "",
            "Flight-software fault events: "
            + (", ".join(f"{n} x{sum(e['name'] == n for e in evs)}" for n in names) or "none"),
            "",
        ]
    return "\n".join(lines) + "\n"


def main(args: argparse.Namespace) -> int:
    from fault_node.plan import known_plans, load_plan, plan_path

    names = args.plans or known_plans()
    try:
        plans = [load_plan(plan_path(n)) for n in names]
    except ParameterError as exc:
        print(f"edl faults: {exc}", file=sys.stderr)
        return 2
    out = Path(args.out)
    bags = Path(args.bags)
    out.mkdir(parents=True, exist_ok=True)
    jobs = max(1, min(args.jobs or (os.cpu_count() or 1), len(plans)))
    print(f"edl faults: {len(plans)} plans, {jobs} at a time")
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        futs = [pool.submit(fly, str(p.path), str(bags), args.seed) for p in plans]
        rows = []
        for p, f in zip(plans, futs, strict=True):
            r = f.result()
            rows.append(r)
            fr = r["faults"]
            n_ok = sum(e["passed"] for e in fr["expectations"])
            print(
                f"  {'pass' if fr['passed'] else 'FAIL'}  {p.name}: "
                f"{n_ok}/{len(fr['expectations'])} expected outcomes"
            )
    command = "edl faults " + " ".join(
        shlex.quote(a) for a in (args.plans or []) + ["--out", str(args.out)]
    )
    (out / "README.md").write_text(table(rows, command, args.seed))
    slim = [
        {
            "scenario": r["scenario"],
            "finish_reason": r["finish_reason"],
            **r["faults"],
            "file": str(Path(r["faults"]["file"]).relative_to(REPO)),
        }
        for r in rows
    ]
    (out / "campaign.json").write_text(json.dumps(slim, indent=2, default=str) + "\n")
    n_ok = sum(1 for r in rows if r["faults"]["passed"])
    print(
        f"edl faults: {n_ok}/{len(rows)} plans met every expectation "
        f"({time.perf_counter() - t0:.0f} s); table {out / 'README.md'}"
    )
    return 0 if n_ok == len(rows) else 5


def add_parser(sub) -> None:
    p = sub.add_parser("faults", help="a fault campaign: every plan of config/faults, in process")
    p.add_argument("plans", nargs="*", help="plan names or paths (default: all of config/faults)")
    p.add_argument("--out", default="docs/faults", help="where the table goes")
    p.add_argument("--bags", default=str(REPO / "bags" / "faults"), help="the runs' bags")
    p.add_argument("--jobs", type=int, default=0, help="runs at a time (default: the cores)")
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(func=main)
