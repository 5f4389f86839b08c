"""`edl benchmark truth|inprocess|bench`: speed figures, as ratios measured in one run.

- truth: the whole `scripted` EDL (E-10 min to touchdown; integration and configuration
  events, the commander reading the cheap probe, no snapshots, no recording); the floor
  of this design: the cost of one RK4 step of each train size times the steps the run
  took; and the parachute phase against the same right-hand side as plain Python/numpy
  (EDL_NO_JIT=1, in a child process: numba's switch is read at import).
- inprocess: the closed-loop `nominal`, sim + radar + flight software in one process,
  first without recording (a per-cycle breakdown: truth integration, truth snapshot,
  radar, flight software, glue, from a timed copy of the loop; then the plain runner
  twice, the quicker run quoted, both printed: this machine's speed drifts by ~20 %),
  then with the full bag (recording cost per cycle), then summary only (`edl run
  --record summary`: the truth snapshot every cycle into a trace, no bag).
- bench: the closed-loop `nominal` on the ROS 2 bench (separate processes over DDS,
  lock-step, recorded) and in process (recorded), in the same run; each process's CPU a
  cycle; and what the bench's messages cost: a stand-alone publisher and readers with the
  bench's DDS price one message here (edl_ros.dds_probe), and the bench's messages and
  deliveries a cycle (the bag's counts, the readers sim_node saw in the DDS graph) at that
  price are the CPU its DDS traffic takes, against the four processes' CPU.
- mc: Monte Carlo throughput, cases per hour of dispersed `nominal` cases with 1 and 2
  Dask worker processes (edl mc's machinery, warmed up) and the scaling efficiency.
One-time compilation is excluded (a warm-up compiles or loads the numba cache first).
The last line printed is one figure: whole-EDL truth wall time [s] (truth), the
in-process sim/wall ratio without recording (inprocess), the bench's (bench), the best
cases per hour (mc).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from edl_bench import cores
from edl_bench.scenario import load_scenario
from edl_core.contract import Command
from fsw_node.core import FswOutput


def _warm() -> None:
    """The compiled kernels loaded (or compiled) before anything is timed: the truth's,
    by a few drop cycles, and the flight software's (as fsw_node does at its start)."""
    from fsw_node.kernels import warm_up

    warm_up()
    sim = cores.make_sim(load_scenario("drop"), 0)
    for _ in range(20):
        sim.apply(Command(sim.cycle, sim.t))
        sim.advance()


def _whole_edl() -> tuple[float, object]:
    spec = load_scenario("scripted")
    sim = cores.make_sim(spec, 0)
    script = cores.make_commander(spec, sim)
    t0 = time.perf_counter()
    while not sim.finished:
        mach, agl = sim.probe()
        sim.apply(script.command_at(sim.cycle, sim.t, mach, agl))
        sim.advance()
    return time.perf_counter() - t0, sim


def _parachute(sim_seconds: float) -> tuple[float, float]:
    sim = cores.make_sim(load_scenario("drop"), 0)
    n = int(round(sim_seconds / sim.dt))
    t0 = time.perf_counter()
    for _ in range(n):
        sim.apply(Command(sim.cycle, sim.t))
        sim.advance()
    return time.perf_counter() - t0, sim.t


def _step_cost(scenario: str, n: int = 400) -> tuple[int, float]:
    """(bodies, wall seconds per RK4 step) of the scenario's first configuration."""
    from sim_node.integrator import STOP_NONE, rk4_steps

    sim = cores.make_sim(load_scenario(scenario), 0)
    y = sim.y.copy()
    args = (sim.model, sim.diag_b, sim.diag_l, STOP_NONE, -1, -1, np.zeros((1, 3)), 0.0)
    rk4_steps(0.0, y, 1e-4, 10, *args, True, np.zeros_like(y))
    t0 = time.perf_counter()
    rk4_steps(0.0, y, 1e-4, n, *args, True, np.zeros_like(y))
    return len(sim.train.bodies), (time.perf_counter() - t0) / n


def _child_plain(sim_seconds: float) -> float:
    """Wall time per simulated second of the parachute phase without numba."""
    env = dict(os.environ, EDL_NO_JIT="1")
    code = (
        "import json, edl_bench.benchmark as b; "
        f"w, s = b._parachute({sim_seconds!r}); "
        "print(json.dumps({'w': w, 's': s}))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )
    d = json.loads(out.stdout.strip().splitlines()[-1])
    return d["w"] / d["s"]


def run_truth(plain_seconds: float = 0.5, chute_seconds: float = 30.0) -> dict:
    _warm()
    w_edl, sim = _whole_edl()
    w_chute, s_chute = _parachute(chute_seconds)
    per_step = dict(_step_cost(s) for s in ("nominal", "drop"))
    # the floor: the steps the whole EDL took, each at the measured cost of its train size
    # (trains between 1 and 5 bodies interpolated linearly in the body count)
    sizes = sorted(per_step)
    floor = sum(
        n * float(np.interp(nb, sizes, [per_step[k] for k in sizes]))
        for nb, n in sim.rk4_steps.items()
    )
    per_s_chute = w_chute / s_chute
    per_s_plain = _child_plain(plain_seconds)
    return {
        "whole_edl_wall_s": w_edl,
        "whole_edl_sim_s": sim.t,
        "whole_edl_cycles": sim.cycle,
        "rk4_steps": dict(sim.rk4_steps),
        "junction": sim.junction_stats,
        "step_cost_s": per_step,
        "floor_s": floor,
        "parachute_wall_per_sim_s": per_s_chute,
        "plain_parachute_wall_per_sim_s": per_s_plain,
        "speedup_vs_plain": per_s_plain / per_s_chute,
    }


def main_truth() -> int:
    r = run_truth()
    print("edl benchmark truth (wall times on this machine, one core)")
    print(
        f"  whole EDL (scripted, E-10 min to touchdown): {r['whole_edl_sim_s']:.1f} s sim, "
        f"{r['whole_edl_cycles']} cycles, {r['whole_edl_wall_s']:.2f} s wall = "
        f"{r['whole_edl_wall_s'] / r['whole_edl_sim_s'] * 1e3:.2f} ms per sim s"
    )
    steps = ", ".join(f"{n} steps of {nb} bodies" for nb, n in sorted(r["rk4_steps"].items()))
    costs = ", ".join(f"{nb} bodies {c * 1e6:.2f} us" for nb, c in sorted(r["step_cost_s"].items()))
    print(f"  RK4 steps taken: {steps}")
    j = r["junction"]
    if j["solves"]:
        print(
            f"  massless junction: {j['solves']} solves, "
            f"{j['newton_iterations'] / j['solves']:.1f} Newton iterations each, "
            f"{j['slack']} slack, {j['unconverged']} unconverged (best point kept)"
        )
    print(f"  one RK4 step (4 right-hand sides): {costs}")
    print(
        f"  floor (steps x step cost): {r['floor_s']:.2f} s = "
        f"{r['floor_s'] / r['whole_edl_wall_s']:.0%} of the whole EDL"
    )
    print(
        f"  parachute phase (drop): {r['parachute_wall_per_sim_s'] * 1e3:.2f} ms per sim s; "
        f"the same RHS as plain Python/numpy: {r['plain_parachute_wall_per_sim_s'] * 1e3:.1f} "
        f"ms per sim s -> compiled is x{r['speedup_vs_plain']:.0f} faster"
    )
    print(f"{r['whole_edl_wall_s']:.3f}")
    return 0


def _timed_closed_loop(spec) -> dict:
    """The in-process loop of edl_bench.inprocess (no recording), each part timed, in all
    and in each flight-software phase (the phase at the cycle's start)."""
    sim = cores.make_sim(spec, 0)
    radar = cores.make_radar(spec, 0)
    fsw = cores.make_fsw(spec, 0)
    names = ("integration", "snapshot", "radar", "fsw", "glue")
    parts = dict.fromkeys(names, 0.0)
    phases: dict[str, list] = {}  # phase -> [cycles, snapshot, radar, fsw, integration]
    clock = time.perf_counter
    t_start = clock()
    while True:
        ph = phases.get(fsw.seq.phase)
        if ph is None:
            ph = phases[fsw.seq.phase] = [0, 0.0, 0.0, 0.0, 0.0]
        t0 = clock()
        truth = sim.motion() if sim.radar_power else None  # as run_inprocess, no sink
        t1 = clock()
        imu, disc = sim.imu(), sim.discrete()
        r = radar.measure(truth) if truth is not None else radar.off(sim.cycle, sim.t)
        t2 = clock()
        out: FswOutput = fsw.step(imu, r, disc)
        t3 = clock()
        if sim.finished:
            break
        sim.apply(out.command)
        sim.take_events()
        sim.advance()
        t4 = clock()
        parts["snapshot"] += t1 - t0
        parts["radar"] += t2 - t1
        parts["fsw"] += t3 - t2
        parts["integration"] += t4 - t3
        ph[0] += 1
        ph[1] += t1 - t0
        ph[2] += t2 - t1
        ph[3] += t3 - t2
        ph[4] += t4 - t3
    total = clock() - t_start
    parts["glue"] = total - sum(parts.values())
    by_phase = {
        k: {
            "cycles": v[0],
            "per_cycle_us": {
                "snapshot": v[1] / v[0] * 1e6,
                "radar": v[2] / v[0] * 1e6,
                "fsw": v[3] / v[0] * 1e6,
                "integration": v[4] / v[0] * 1e6,
            },
            "share": sum(v[1:]) / total,
        }
        for k, v in phases.items()
        if v[0]
    }
    return {
        "wall_s": total,
        "sim_s": sim.t,
        "cycles": sim.cycle,
        "parts_s": parts,
        "by_phase": by_phase,
    }


def run_inprocess_bench(scenario: str = "nominal") -> dict:
    from edl_bench.inprocess import run_inprocess

    _warm()
    spec = load_scenario(scenario)
    loop = _timed_closed_loop(spec)
    # the quicker of two plain runs (this machine's speed drifts by ~20 % between runs;
    # both are printed)
    plains = [run_inprocess(spec, 0, None) for _ in range(2)]
    plain = min(plains, key=lambda r: r["wall_time_s"])
    with tempfile.TemporaryDirectory(prefix="edl-bench-") as tmp:
        rec = run_inprocess(spec, 0, Path(tmp) / "bag")  # by a writer process if it can be
        local = run_inprocess(spec, 0, Path(tmp) / "bag_local", bag_process=False)
    from edl_bench.bagdata import TraceSink

    summ = run_inprocess(spec, 0, None, trace=TraceSink(start="run"))  # rows made aside
    summ_local = run_inprocess(spec, 0, None, trace=TraceSink(start="run"), bag_process=False)
    n = loop["cycles"]
    return {
        "scenario": scenario,
        "sim_s": loop["sim_s"],
        "cycles": n,
        "per_cycle_us": {k: v / n * 1e6 for k, v in loop["parts_s"].items()},
        "by_phase": loop["by_phase"],
        "timed_wall_s": loop["wall_s"],
        "no_recording_wall_s": plain["wall_time_s"],
        "no_recording_runs_s": [r["wall_time_s"] for r in plains],
        "recorded_wall_s": rec["wall_time_s"],
        "recording_us_per_cycle": (rec["wall_time_s"] - plain["wall_time_s"]) / n * 1e6,
        "no_recording_ratio": plain["sim_time_s"] / plain["wall_time_s"],
        "recorded_ratio": rec["sim_time_s"] / rec["wall_time_s"],
        "recorded_local_wall_s": local["wall_time_s"],
        "recorded_local_ratio": local["sim_time_s"] / local["wall_time_s"],
        "summary_wall_s": summ["wall_time_s"],
        "summary_ratio": summ["sim_time_s"] / summ["wall_time_s"],
        "summary_local_wall_s": summ_local["wall_time_s"],
        "summary_local_ratio": summ_local["sim_time_s"] / summ_local["wall_time_s"],
    }


def main_inprocess() -> int:
    r = run_inprocess_bench()
    print(
        f"edl benchmark inprocess ({r['scenario']}: {r['sim_s']:.1f} s of sim time, "
        f"{r['cycles']} cycles, closed loop)"
    )
    parts = "  ".join(f"{k} {v:.0f}" for k, v in r["per_cycle_us"].items())
    print(f"  per cycle [us], no recording: {parts}")
    print("  by flight-software phase (us per cycle; share of the timed loop's wall time):")
    for name, ph in r["by_phase"].items():
        pc = ph["per_cycle_us"]
        print(
            f"    {name:18s} {ph['cycles']:6d} cycles  integration {pc['integration']:5.0f}  "
            f"snapshot {pc['snapshot']:4.0f}  radar {pc['radar']:4.0f}  fsw {pc['fsw']:4.0f}"
            f"  {ph['share']:4.0%}"
        )
    print(
        f"  no recording: {r['no_recording_wall_s']:.2f} s wall -> "
        f"x{r['no_recording_ratio']:.0f} real time (the quicker of "
        + " and ".join(f"{w:.2f}" for w in r["no_recording_runs_s"])
        + " s)"
    )
    print(
        f"  full bag: {r['recorded_wall_s']:.2f} s wall -> x{r['recorded_ratio']:.0f} real "
        f"time (recording {r['recording_us_per_cycle']:.0f} us per cycle of the loop's; the bag "
        f"in the loop's own process: {r['recorded_local_wall_s']:.2f} s -> "
        f"x{r['recorded_local_ratio']:.0f}, {r['recorded_local_wall_s'] / r['recorded_wall_s']:.2f}"
        " times as long)"
    )
    print(
        f"  summary only (edl run --record summary: the truth snapshot every cycle, no bag): "
        f"{r['summary_wall_s']:.2f} s wall -> x{r['summary_ratio']:.0f} real time (the rows "
        f"in the loop's own process: {r['summary_local_wall_s']:.2f} s -> "
        f"x{r['summary_local_ratio']:.0f}, "
        f"{r['summary_local_wall_s'] / r['summary_wall_s']:.2f} times as long)"
    )
    print(f"{r['no_recording_ratio']:.1f}")
    return 0


def run_bench(scenario: str = "nominal", price: bool = True) -> dict:
    """Sim-time to wall-time ratios of the full scenario on the ROS 2 bench (separate
    processes over DDS, lock-step, recorded) and in process (recorded), in one run; with
    `price`, what the bench's DDS messages cost at this host's price of one (dds_price)."""
    from edl_bench.bench_dds import dds_or_error, dds_price
    from edl_bench.inprocess import run_inprocess
    from edl_bench.launcher import run_bench as bench
    from edl_ros.bag import topics as bag_topics

    spec = load_scenario(scenario)
    with tempfile.TemporaryDirectory(prefix="edl-bench-") as tmp:
        _warm()
        ip = run_inprocess(spec, 0, Path(tmp) / "inprocess")
        t0 = time.perf_counter()
        bn = bench(spec, 0, Path(tmp) / "bench")
        total = time.perf_counter() - t0
        counts = {name: info.count for name, info in bag_topics(Path(tmp) / "bench").items()}
    dds = None
    if price:
        dds, err = dds_or_error(dds_price, counts, bn["cycles"], bn.get("readers", {}))
    return {
        "scenario": scenario,
        "sim_time_s": ip["sim_time_s"],
        "inprocess_wall_s": ip["wall_time_s"],
        "bench_lockstep_wall_s": bn["wall_time_s"],
        "bench_total_wall_s": total,
        "inprocess_ratio": ip["sim_time_s"] / ip["wall_time_s"],
        "bench_ratio": bn["sim_time_s"] / bn["wall_time_s"],
        "bench_ms_per_cycle": bn["wall_time_s"] / bn["cycles"] * 1e3,
        "bench_cpu_ms_per_cycle": {
            n: c / bn["cycles"] * 1e3 for n, c in sorted(bn.get("cpu_s", {}).items())
        },
        "bench_recorder_holds": bn.get("recorder_holds", 0),
        "bench_recorder_wait_s": bn.get("recorder_wait_s", 0.0),
        "bench_recorder_end_wait_s": bn.get("recorder_end_wait_s", 0.0),
        "bench_dds": dds,
        "bench_dds_error": None if dds is not None or not price else err,
    }


def main_bench() -> int:
    r = run_bench()
    print(
        f"edl benchmark bench ({r['scenario']}: {r['sim_time_s']:.1f} s of sim time, "
        "recorded to MCAP in both modes)"
    )
    print(
        f"  in process: {r['inprocess_wall_s']:.1f} s wall -> x{r['inprocess_ratio']:.0f} "
        "faster than real time"
    )
    print(
        f"  ROS 2 bench, lock-step: {r['bench_lockstep_wall_s']:.1f} s wall "
        f"({r['bench_ms_per_cycle']:.2f} ms per cycle; {r['bench_total_wall_s']:.1f} s with "
        f"start-up and teardown) -> x{r['bench_ratio']:.1f} faster than real time"
    )
    cpu = r["bench_cpu_ms_per_cycle"]
    print(
        "  CPU per cycle on the bench: "
        + ", ".join(f"{n} {c:.2f} ms" for n, c in cpu.items())
        + f" (sum {sum(cpu.values()):.2f} ms on {os.cpu_count()} cores)"
    )
    print(
        f"  the sim held {r['bench_recorder_holds']} cycles for the recorder "
        f"({r['bench_recorder_wait_s']:.2f} s), and {r['bench_recorder_end_wait_s']:.2f} s "
        "after the last for its last messages"
    )
    d = r["bench_dds"]
    if r.get("bench_dds_error"):
        print(
            f"  one DDS message here: not priced (the probe failed twice; the last: "
            f"{r['bench_dds_error']})"
        )
    if d is not None:
        pr = d["price"]
        share = d["cpu_ms"] / sum(cpu.values()) if cpu else math.nan
        print(
            f"  one DDS message here (stand-alone, the bench's QoS, {pr['bytes']} B): a publish "
            f"{pr['publish_us'][1]:.0f} us to one reader, {pr['publish_us'][2]:.0f} to two; "
            f"a take {pr['take_us']:.0f} us"
        )
        print(
            f"  the bench's {d['messages']:.1f} messages and {d['deliveries']:.1f} deliveries "
            f"a cycle at that price: {d['cpu_ms']:.2f} ms of CPU a cycle, {share:.2f} of the "
            "four processes'"
        )
    print(f"{r['bench_ratio']:.2f}")
    return 0


def _warm_worker() -> bool:
    """Compile or load the numba cache in a worker process, before it is timed."""
    _warm()
    return True


def run_mc_bench(scenario: str = "nominal", cases: int = 4, workers=(1, 2)) -> dict:
    """Monte Carlo throughput (edl mc: dispersed cases, in process, on a Dask LocalCluster of
    single-threaded worker processes) with each number of workers, the same cases (seed 0)
    each time; the workers are warmed up first (numba's cache loaded), so the rate is the
    steady one a long campaign sees."""
    from edl_bench.mc import dask_client, run_campaign
    from edl_bench.mc_store import read_rows

    out: dict = {"scenario": scenario, "cases": cases, "runs": {}}
    for w in workers:
        with tempfile.TemporaryDirectory(prefix="edl-bench-mc-") as tmp:
            with dask_client(w, None) as client:
                client.run(_warm_worker)
                t0 = time.perf_counter()
                res = run_campaign(
                    Path(tmp) / "mc",
                    scenario=scenario,
                    seed=0,
                    cases=cases,
                    scheduler=client.scheduler.address,
                    progress=False,
                    report=False,
                    log=lambda *a: None,
                )
                wall = time.perf_counter() - t0
                case_s = sorted(float(r["wall_time_s"]) for r in read_rows(Path(tmp) / "mc"))
        out["runs"][w] = {
            "wall_s": wall,
            "cases_per_hour": 3600.0 * cases / wall,
            # each case's own time (a worker's, set-up to row): the campaign's overhead
            # (config copy, scheduling, rows, merge) is the rest of the wall time
            "case_s": case_s,
            "case_median_s": float(np.median(case_s)) if case_s else math.nan,
            "overhead_s": wall - sum(case_s) / w,
            **res,
        }
    if 1 in out["runs"]:
        base = out["runs"][1]["cases_per_hour"]
        for w, r in out["runs"].items():
            r["scaling_efficiency"] = r["cases_per_hour"] / (w * base)
    return out


def main_mc(scenario: str = "nominal", cases: int = 4) -> int:
    r = run_mc_bench(scenario, cases)
    print(
        f"edl benchmark mc ({r['scenario']}, {r['cases']} dispersed cases per run, in "
        f"process, Dask LocalCluster, {os.cpu_count()} cores)"
    )
    for w, x in r["runs"].items():
        print(
            f"  {w} worker(s): {x['wall_s']:.1f} s wall -> {x['cases_per_hour']:.0f} cases/h, "
            f"scaling efficiency {x.get('scaling_efficiency', float('nan')):.2f} "
            f"({x['ok']} ok, {x['violated']} violated, {x['incomplete']} incomplete, "
            f"{x['failed']} failed)"
        )
        print(
            f"    each case {x['case_median_s']:.2f} s median on its worker "
            f"({min(x['case_s'], default=math.nan):.2f}-{max(x['case_s'], default=math.nan):.2f}"
            f" s); the campaign's own overhead {x['overhead_s']:.1f} s of the wall time"
        )
    best = max(x["cases_per_hour"] for x in r["runs"].values())
    print(f"{best:.0f}")
    return 0
