"""`edl mc case DIR I`: one case of a campaign flown again alone, in process or on the ROS 2
bench, with its full bag; its row computed from the bag and compared with the recorded one
(the same events at the same cycles, every figure equal). See edl_bench.mc."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from edl_bench import mc_case
from edl_bench.mc_case import (
    RUN_ONLY,
    bag_custom_data,
    case_name,
    input_columns,
    json_safe,
    outcome,
)
from edl_bench.mc_store import case_file, changed_files, load_manifest
from edl_core.seeds import case_seed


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
    disp = mc_case.dispersions(man["dispersions"])
    cons = mc_case.constraints(man["constraints"])
    spec0 = mc_case.scenario(man["scenario"])
    p = case_file(out, i)
    recorded = json.loads(p.read_text()) if p.is_file() else None
    label = f"case {i} of seed {seed}"
    applied = disp.apply(spec0, disp.sample(seed, i), label=label)
    notes = []
    if changed_files(man):
        notes.append("files changed since the campaign: " + ", ".join(changed_files(man)))
    if recorded is not None and recorded.get("edits_json") is not None:
        rec_edits = json.loads(recorded["edits_json"])
        rec_files = mc_case.resolved_files(json.loads(recorded["files_json"]), disp.path)
        if rec_edits != json_safe(applied.edits) or rec_files != applied.files:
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
    row = json_safe(row)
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


def cmd_case(args: argparse.Namespace) -> int:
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
