"""`edl`: the rig's command line.

    edl run [--scenario drop] [--mode bench|inprocess] [--out DIR] [--seed N] [--faults PLAN]
            [--pacing lockstep|realtime [--rate R] [--deadline-policy count|warn|fail]]
            [--dds-interface IFACE --dds-peer ADDR]   (opt-in: DDS beyond loopback)
    edl params --scenario drop --out DIR   (start the bench by hand: params files, env, commands)
            [--live [PORT] [--live-wait S]]
    edl validate [--scenario NAME]
    edl report BAG | edl replay BAG --node fsw --out DIR | edl compare BAG_A BAG_B
    edl benchmark truth|inprocess|bench|mc
    edl study --list | edl study NAME [--short] [--mode bench]
    edl faults [PLAN ...] [--out docs/faults]   (a fault campaign, in process)
    edl mc --cases N --seed S --out DIR [--scenario nominal] [--workers N] [--scheduler ADDR]
           [--resume] [--bags] | edl mc case DIR I [--mode bench] | edl mc report DIR

Every parameter file is validated before anything is started or recorded.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from edl_bench import checkpoints as ckpts
from edl_core.params import ParameterError

REPO = Path(__file__).resolve().parent.parent
DEFAULT_SCENARIO = "nominal"


class UsageError(ValueError):
    """Options of `edl run` that do not go together (the message names them)."""


def _validate(scenario: str, seed: int):
    from edl_bench.cores import validate

    return validate(scenario, seed)


def _default_out(scenario: str, mode: str) -> Path:
    stamp = time.strftime("%Y%m%d-%H%M%S")
    return REPO / "bags" / f"{Path(scenario).stem}_{mode}_{stamp}"


def cmd_run(args: argparse.Namespace) -> int:
    from edl_bench.dds import DdsError, opt_in

    try:
        dds = opt_in(args.dds_interface, args.dds_peer)
        if dds is not None and args.mode != "bench":
            raise DdsError("--dds-interface: only for --mode bench (in process there is no DDS)")
        if dds is not None and args.domain_id is None:
            raise DdsError(
                "--dds-interface: give --domain-id N too: the flight computer must join the "
                "same ROS_DOMAIN_ID (without it a run gets a random free one of 1..100)"
            )
        start, when = None, ckpts.parse_when(args.checkpoint_at)
        if args.from_ is not None:
            start = ckpts.load(Path(args.from_))
            if args.scenario is not None and args.scenario != start.spec.name:
                raise UsageError(
                    f"--from {args.from_}: a checkpoint of {start.spec.name}, not of "
                    f"{args.scenario} (leave --scenario out)"
                )
            if args.seed is not None and args.seed != start.seed:
                raise UsageError(f"--from {args.from_}: seed {start.seed}, not {args.seed}")
            sc, args.seed = start.spec, start.seed
            print(f"edl run: from {start.describe()}", flush=True)
        else:
            args.seed = 0 if args.seed is None else args.seed
            sc = _validate(args.scenario or DEFAULT_SCENARIO, args.seed)
        if when and args.mode != "inprocess":
            raise UsageError(
                "--checkpoint-at: checkpoints are written in process (--mode inprocess); the "
                "bench equals it to the last bit, and starts from one with --from"
            )
        plan = _plan(args.faults or sc.faults, sc)
        if plan is not None and when:
            raise UsageError("--faults: not with --checkpoint-at (take the checkpoint first)")
        if plan is not None and start is not None and not plan.process_only:
            raise UsageError(
                f"--faults {plan.name}: a plan of bus faults not with --from (its injector "
                "starts with the run; a plan of process faults only may start from one)"
            )
        procs = plan is not None and plan.process_only
        if args.pacing == "realtime" and (args.mode != "bench" or (plan is not None and not procs)):
            raise UsageError(
                "--pacing realtime: on the bench only (--mode bench), without a fault plan "
                "of bus faults (a plan of process faults only flies in real time)"
            )
        if plan is not None and any(f.cls == "process" for f in plan.faults):
            if not procs or args.mode != "bench" or args.pacing != "realtime":
                raise UsageError(
                    f"fault plan {plan.name}: process faults fly on the bench in real time "
                    "(--mode bench --pacing realtime), in a plan of process faults only"
                )
        if args.rate <= 0.0:
            raise UsageError(f"--rate {args.rate:g}: must be positive (sim s per wall s)")
        if args.record == "summary" and (
            args.mode != "inprocess" or plan is not None or args.live is not None
        ):
            raise UsageError(
                "--record summary: in process only (--mode inprocess), without a fault plan "
                "or a live view (both read the bag)"
            )
        if args.record == "none" and (
            args.mode != "inprocess" or plan is not None or args.live is not None or when
        ):
            raise UsageError(
                "--record none: in process only (--mode inprocess), without a fault plan, a "
                "live view or checkpoints (it writes nothing)"
            )
        if args.record == "none" and args.out:
            raise UsageError("--record none writes nothing: leave --out out")
    except (ParameterError, DdsError, UsageError, ckpts.CheckpointError) as exc:
        print(f"edl run: {exc}", file=sys.stderr)
        print("edl run: nothing was run or recorded", file=sys.stderr)
        return 2
    if args.record == "none":
        return _run_unrecorded(sc, args.seed, start)
    out = Path(args.out) if args.out else _default_out(sc.name, args.mode)
    if out.exists() and any(out.iterdir()):
        print(
            f"edl run: output directory {out} is not empty; choose another --out", file=sys.stderr
        )
        return 2
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    if args.mode == "inprocess":
        from edl_bench.bagproc import BagWriterError
        from edl_bench.inprocess import run_inprocess

        live = None
        if args.live is not None:
            from edl_ros.live import LiveView

            live = LiveView(args.live)
            print(f"edl run: Foxglove live view on {live.url}", flush=True)
        trace = None
        if args.record == "summary":
            from edl_bench.bagdata import TraceSink

            trace = TraceSink(start="run")  # the whole run, for its figures
        try:
            writer = ckpts.Writer(out, when, sc, args.seed) if when else None
            res = run_inprocess(
                sc,
                args.seed,
                out if trace is None else None,
                trace=trace,
                plan=plan,
                live=live,
                live_wait_s=args.live_wait,
                checkpoints=writer,
                start=start,
            )
        except BagWriterError as exc:
            print(f"edl run: {exc}", file=sys.stderr)
            print(f"edl run: what was recorded is in {out}", file=sys.stderr)
            return 1
        else:
            for w, d in (writer.written if writer else {}).items():
                print(f"edl run: checkpoint after {w}: {d}")
            for w in sorted(set(when) - set(writer.written if writer else ())):
                print(f"edl run: checkpoint after {w}: not taken (the run never got there)")
        finally:
            if live is not None:
                live.close()
    else:
        from edl_bench.launcher import BenchError, run_bench

        live = None if args.live is None else (args.live, args.live_wait)
        if live is not None:
            print(f"edl run: Foxglove live view on ws://127.0.0.1:{args.live}", flush=True)
        if dds is not None:
            print(f"edl run: {dds.warning()}", file=sys.stderr)
            print(
                f"edl run: the flight computer joins ROS_DOMAIN_ID {args.domain_id} with "
                f"{dds.address} as its discovery peer",
                file=sys.stderr,
            )
        try:
            res = run_bench(
                sc,
                args.seed,
                out,
                timeout=args.timeout,
                dds=dds,
                domain_id=args.domain_id,
                plan=plan,
                live=live,
                pacing=(args.pacing, args.rate, args.deadline_policy),
                checkpoint=None if start is None else start.path,
            )
        except BenchError as exc:
            print(f"edl run: bench failed: {exc}", file=sys.stderr)
            print(f"edl run: what was recorded is in {out}", file=sys.stderr)
            return 1
    wall = time.perf_counter() - t0
    from edl_bench.bagdata import read_run
    from edl_bench.summary import write_summary

    extra = {"wall_time_s": wall, "run_wall_time_s": res["wall_time_s"]}
    if res["wall_time_s"] > 0:
        flown = res["sim_time_s"] - res.get("sim_start_s", 0.0)
        extra["sim_to_wall_ratio"] = flown / res["wall_time_s"]
    bagged = args.record == "all"
    data = read_run(out) if bagged else trace.data()
    summary = write_summary(
        out, out if bagged else None, sc.name, args.mode, args.seed, extra, data=data
    )
    f = summary["figures"]
    print(
        f"edl run: {sc.name} ({args.mode}) finished: {res['finish_reason']}, "
        f"{f.get('sim_time_s', 0):.2f} s sim in {res['wall_time_s']:.2f} s wall "
        f"(x{extra.get('sim_to_wall_ratio', 0):.1f})"
    )
    for e in summary["events"]:
        print(f"  {e['t']:9.3f} s  cycle {e['cycle']:6d}  {e['source']:3s}  {e['name']}")
    code = 0
    if args.pacing == "realtime":
        summary = add_timing(out, summary)
        _print_timing(summary["timing"])
    if plan is not None:
        summary = add_faults(out, summary, plan, res["finish_reason"])
        code = _print_faults(summary["faults"])
    print(f"edl run: bag     {out}" if bagged else "edl run: bag     none (--record summary)")
    print(f"edl run: summary {out / 'summary.json'}")
    if not args.no_report and not bagged:
        print("edl run: report  none (the plots read the bag: --record all)")
    elif not args.no_report:
        from edl_bench.report import write_report

        print(f"edl run: report  {write_report(out, data=data)}")
    return code


def _run_unrecorded(sc, seed: int, start) -> int:
    """`edl run --record none`: the closed loop in process with no sink at all (as `edl
    benchmark inprocess` times it): no bag, no summary, no directory; the result line only."""
    from edl_bench.inprocess import run_inprocess

    res = run_inprocess(sc, seed, None, start=start)
    flown = res["sim_time_s"] - res.get("sim_start_s", 0.0)
    ratio = flown / res["wall_time_s"] if res["wall_time_s"] > 0 else 0.0
    print(
        f"edl run: {sc.name} (inprocess) finished: {res['finish_reason']}, {flown:.2f} s sim "
        f"in {res['wall_time_s']:.2f} s wall (x{ratio:.1f})"
    )
    print("edl run: nothing recorded (--record none)")
    return 0


def _plan(name: str | None, spec):
    """The fault plan of `edl run --faults` (a path, or a name in config/faults), else the
    scenario's (`faults:`), else None."""
    if name is None:
        return None
    from fault_node.plan import load_plan, plan_path

    plan = load_plan(plan_path(name))
    if spec.commander == "scripted":
        raise ParameterError(plan.path, ["a scripted run has no flight software to fault"])
    return plan


def add_faults(out: Path, summary: dict, plan, finish_reason: str) -> dict:
    """The plan's records and expectations (pass/fail) added to summary.json."""
    import json

    from edl_bench.faults import check

    summary["finish_reason"] = finish_reason
    summary["faults"] = check(plan, out, summary)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def add_timing(out: Path, summary: dict) -> dict:
    """The nodes' last timing statistics (/diagnostics in the bag) added to summary.json."""
    import json

    from edl_ros import convert
    from edl_ros.bag import read_messages
    from edl_ros.timing import DIAGNOSTICS_TYPE, read_timing

    msgs = [
        convert.decode(DIAGNOSTICS_TYPE, m.data)
        for m in read_messages(out, ["/diagnostics"], decode=False)
    ]
    summary["timing"] = read_timing(msgs)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def _print_timing(t: dict) -> None:
    s, f = t.get("sim_node", {}), t.get("fsw_node", {})
    print(
        f"edl run: real time x{s.get('rate', 0):g}: cycle period p50/p99/max "
        f"{s.get('period_p50_ms', 0):.2f}/{s.get('period_p99_ms', 0):.2f}/"
        f"{s.get('period_max_ms', 0):.2f} ms (budget {s.get('cycle_budget_ms', 0):.2f}), "
        f"sensor-to-command p99 {s.get('sensor_to_command_p99_ms', 0):.2f} ms, "
        f"late commands {s.get('late_commands', '?')}, overruns {s.get('overruns', '?')}; "
        f"fsw compute p50/p99/max {f.get('compute_p50_ms', 0):.2f}/"
        f"{f.get('compute_p99_ms', 0):.2f}/{f.get('compute_max_ms', 0):.2f} ms"
    )


def _print_faults(res: dict) -> int:
    print(f"edl run: fault plan {res['plan']}")
    for f in res["faults"]:
        on = "never active" if f["onset_t"] is None else f"on at {f['onset_t']:.3f} s"
        off = "" if f["end_t"] is None else f", off at {f['end_t']:.3f} s"
        n = "" if f["affected"] is None else f", {f['affected']} affected"
        print(f"  fault {f['name']} ({f['kind']}): {on}{off}{n}")
    for e in res["expectations"]:
        print(f"  {'PASS' if e['passed'] else 'FAIL'}  {e['expect']}: {e['evidence']}")
    verdict = "every expectation met" if res["passed"] else "an expectation FAILED"
    print(f"edl run: fault plan {res['plan']}: {verdict}")
    return 0 if res["passed"] else 5


def cmd_validate(args: argparse.Namespace) -> int:
    try:
        sc = _validate(args.scenario, 0)
    except ParameterError as exc:
        print(f"edl validate: {exc}", file=sys.stderr)
        return 2
    print(f"edl validate: {sc.path} and the files it names are valid")
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from edl_bench.report import write_report
    from edl_ros.bag import BagReadError

    try:
        page = write_report(Path(args.bag), Path(args.out) if args.out else None)
    except (BagReadError, FileNotFoundError) as exc:
        print(f"edl report: {exc}", file=sys.stderr)
        return 2
    print(f"edl report: {page}")
    return 0


def cmd_benchmark(args: argparse.Namespace) -> int:
    from edl_bench import benchmark

    if args.what == "mc":
        return benchmark.main_mc(args.scenario or "nominal", args.cases)
    return {
        "truth": benchmark.main_truth,
        "inprocess": benchmark.main_inprocess,
        "bench": benchmark.main_bench,
    }[args.what]()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="edl", description="edl-bench rig")
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="fly a scenario, record it to MCAP, write summary.json")
    r.add_argument(
        "--scenario", default=None, help=f"name in config/scenarios or path ({DEFAULT_SCENARIO})"
    )
    r.add_argument("--mode", choices=("bench", "inprocess"), default="bench")
    r.add_argument("--out", default=None, help="output (bag) directory; default bags/<run>")
    r.add_argument("--seed", type=int, default=None, help="run seed (0; --from: its own)")
    r.add_argument(
        "--checkpoint-at",
        action="append",
        default=None,
        metavar="WHEN",
        help="in process: write a checkpoint after event WHEN (or at cycle:N) to "
        "OUT/checkpoints/WHEN (repeat, or comma-separate)",
    )
    r.add_argument(
        "--from",
        dest="from_",
        default=None,
        metavar="CHECKPOINT",
        help="start from a checkpoint directory (its scenario and seed), bench or in process",
    )
    r.add_argument(
        "--faults",
        default=None,
        metavar="PLAN",
        help="fault plan: a name in config/faults or a path (exit 5 if an expectation fails)",
    )
    r.add_argument(
        "--pacing",
        choices=("lockstep", "realtime"),
        default="lockstep",
        help="bench: lock-step (the default: bit-identical) or paced on the wall clock",
    )
    r.add_argument("--rate", type=float, default=1.0, help="realtime: sim s per wall s")
    r.add_argument(
        "--deadline-policy",
        choices=("count", "warn", "fail"),
        default="count",
        help="realtime: a command late for its cycle is counted, logged, or fails the run",
    )
    r.add_argument("--no-report", action="store_true", help="skip the plots and report page")
    r.add_argument(
        "--record",
        choices=("all", "summary", "none"),
        default="all",
        help="all: the MCAP bag (the default); summary: in process, summary.json only "
        "(events, touchdown and the figures, from the cores' outputs: no bag, no report); "
        "none: in process, nothing written (the result line only: timing, smoke runs)",
    )
    r.add_argument(
        "--live",
        type=int,
        nargs="?",
        const=8765,
        default=None,
        metavar="PORT",
        help="serve the run to Foxglove live (WebSocket, default port 8765)",
    )
    r.add_argument(
        "--live-wait",
        type=float,
        default=0.0,
        metavar="S",
        help="with --live: hold the first cycle until a Foxglove client connects (S s at most)",
    )
    r.add_argument(
        "--timeout",
        type=float,
        default=30.0,
        help="bench: seconds without lock-step progress before it is declared stalled",
    )
    from edl_bench import compare, handstart, replay
    from edl_bench.dds import add_dds_options, domain_id_arg

    r.add_argument(
        "--domain-id",
        type=domain_id_arg,
        default=None,
        help="bench: this ROS_DOMAIN_ID (0..232) instead of a free one of 1..100",
    )
    add_dds_options(r)
    r.set_defaults(func=cmd_run)
    v = sub.add_parser("validate", help="validate a scenario and every file it names")
    v.add_argument("--scenario", default=DEFAULT_SCENARIO)
    v.set_defaults(func=cmd_validate)
    rp = sub.add_parser("report", help="plots and a markdown page from a bag directory")
    rp.add_argument("bag")
    rp.add_argument("--out", default=None, help="default: BAG/report")
    rp.set_defaults(func=cmd_report)
    b = sub.add_parser("benchmark", help="speed figures as ratios measured in the same run")
    b.add_argument("what", choices=("truth", "inprocess", "bench", "mc"))
    b.add_argument("--cases", type=int, default=4, help="mc: cases per run (default 4)")
    b.add_argument("--scenario", default=None, help="mc: scenario (default nominal)")
    b.set_defaults(func=cmd_benchmark)
    from edl_bench import campaign, mc, study

    campaign.add_parser(sub)
    replay.add_parser(sub)
    compare.add_parser(sub)
    handstart.add_parser(sub)
    study.add_parser(sub)
    mc.add_parser(sub)
    args = ap.parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
