"""`edl run --mode bench`: a RunSpec flown by the ROS 2 bench.

The recorder, fsw_node, radar_node and sim_node run as separate processes of this venv
(edl_bench.harness) on a fresh ROS_DOMAIN_ID, with DDS on loopback and shared memory only
(edl_bench.dds; `dds` opts one interface in for a flight computer). Each node gets
its core's inputs, the seed, the clock epoch and the run's edits as ROS parameters (no
node knows what a scenario is). The nodes wait for each other's endpoints before the first
cycle, so nothing is lost at start. A scripted run (the truth's own timeline) starts no
flight software. The sim's result (finish reason, wall and sim time) comes back as JSON.

With a fault plan a fifth process, fault_node (the injector), sits between the vehicle
and the flight software: fsw_node reads its inputs behind it, sim_node its commands, and
radar_node waits for its radar faults of each cycle (fault_node.node); the recorder also
records fault/records and fault/command.

In real time (`pacing` ("realtime", rate, deadline policy)) sim_node paces the cycles on
the wall clock and applies the newest command it holds; sim_node and fsw_node publish
their timing on /diagnostics, which the recorder records.

From a checkpoint (`checkpoint`, edl_bench.checkpoints) every node gets its directory as
the `checkpoint` parameter and loads its own part only (fsw_node the flight software's);
the run starts at the checkpoint's cycle, in lock-step or in real time.

With a plan of process faults (real time only), the process-fault watcher
(fault_node.process_node) follows the cycles and the events and writes its requests; the
harness kills the node (SIGKILL) at each fault's onset and starts it again at its end, and
the watch loop counts neither as a failure. A plan that kills fsw_node gives it a
warm-restart record (`warm_store`, in the run's work directory), and its restart resumes
from it (`warm_start`: fsw_node.node). Such a plan may start from a checkpoint (a plan of
bus faults may not: its injector starts with the run).

With a live view (`live`), the live bridge (edl_ros.live_bridge) starts before the nodes,
and every node waits for one reader more (the bridge) before its first cycle.

In lock-step the sim waits while the recorder is more than RECORDER_LAG cycles behind on
the slowest of the streams the run's nodes publish every cycle (edl_ros.recorder: why the
slowest), and once the recorder has closed the bag, every one of those streams must be in
it as many times as truth/state, and truth/state as many times as the sim published it
(`check_recording`). A bag short of any is a BenchError naming the streams and their
counts; the bag stays as recorded.
"""

from __future__ import annotations

import json
from pathlib import Path

from edl_bench.dds import DdsOptIn
from edl_bench.harness import BenchError, Harness, read_json, ros_args
from edl_bench.scenario import RunSpec
from edl_ros import executors
from edl_ros.bag import BagReadError
from edl_ros.bag import topics as bag_topics
from edl_ros.topics import FAULT_TOPICS, TIMING_TOPICS, TOPICS, by_name, per_cycle
from fault_node.plan import FaultPlan

# Cycles the recorder may fall behind a lock-step run, on the slowest of the streams the
# run's nodes publish every cycle, before the sim waits for it (below the streams' writer
# history of 1000: sim_node.node, edl_ros.recorder).
RECORDER_LAG = 400

__all__ = [
    "BenchError",
    "bench_nodes",
    "check_recording",
    "node_parameters",
    "run_bench",
    "run_parameters",
]


def node_parameters(
    spec: RunSpec, seed: int, edits_file: Path | None, discovery_timeout: float = 60.0
) -> dict[str, dict]:
    """Each node's ROS parameters for this run (beside the harness's use_sim_time)."""
    common = {
        "seed": int(seed),
        "clock_epoch": float(spec.clock_epoch),
        "edits_file": str(edits_file or ""),
        "discovery_timeout": float(discovery_timeout),
    }
    return {
        "sim_node": {**common, **spec.truth.ros_parameters()},
        "radar_node": {**common, **spec.radar.ros_parameters()},
        "fsw_node": {**common, **spec.fsw.ros_parameters()},
    }


def bench_nodes(spec: RunSpec) -> tuple[str, ...]:
    """The nodes a run of this spec starts (a scripted run flies without flight software)."""
    scripted = spec.commander == "scripted"
    return ("radar_node", "sim_node") if scripted else ("fsw_node", "radar_node", "sim_node")


def run_parameters(
    spec: RunSpec,
    seed: int,
    edits_file: Path | None,
    stall_timeout: float = 30.0,
    discovery_timeout: float = 60.0,
) -> dict[str, dict]:
    """The parameters of the nodes of a whole run (`edl run`, `edl params`)."""
    params = node_parameters(spec, seed, edits_file, discovery_timeout)
    params["sim_node"]["stall_timeout"] = float(stall_timeout)
    if spec.commander != "scripted":
        params["sim_node"]["files.timeline"] = ""
    return {n: params[n] for n in bench_nodes(spec)}


def h_bin() -> Path:
    """The venv's python (fault_node runs as a module: no console script needed)."""
    from edl_bench.harness import BIN

    return BIN / "python"


def run_bench(
    spec: RunSpec,
    seed: int,
    out: Path,
    timeout: float = 30.0,
    custom: dict | None = None,
    dds: DdsOptIn | None = None,
    domain_id: int | None = None,
    plan: FaultPlan | None = None,
    live: tuple[int, float] | None = None,
    pacing: tuple[str, float, str] = ("lockstep", 1.0, "count"),
    checkpoint: Path | None = None,
) -> dict:
    """Fly the run on the bench, recorded to `out`; returns the sim's result. `live`:
    (port, seconds to wait for a Foxglove client) to serve the run live; `checkpoint`: a
    checkpoint directory every node starts from (each reads its own part; `spec` and
    `seed` must be the checkpoint's: edl_bench.checkpoints.load)."""
    out = Path(out)
    try:
        executors.kind()  # every process reads it: refuse a bad value before starting any
        executors.recorder_kind()
    except ValueError as exc:
        raise BenchError(str(exc)) from None
    if plan is not None and spec.commander == "scripted":
        raise BenchError(f"fault plan {plan.name}: a scripted run has no flight software")
    if plan is not None and checkpoint is not None and not plan.process_only:
        raise BenchError(f"fault plan {plan.name}: a plan of bus faults not from a checkpoint")
    with Harness(out, dds, domain_id) as h:
        edits = h.write("edits.yaml", spec.edits_yaml()) if spec.edits else None
        params = run_parameters(spec, seed, edits, stall_timeout=timeout)
        result_file = h.work / "sim_result.json"
        if checkpoint is not None:
            for p in params.values():
                p["checkpoint"] = str(Path(checkpoint).resolve())
        params["sim_node"]["result_file"] = str(result_file)
        if spec.commander == "scripted":  # no flight software reads the radar
            params["radar_node"]["min_subscribers"] = 1  # the recorder is its only reader
        procs = plan is not None and plan.process_only  # process faults: real time only
        fault_topics = FAULT_TOPICS[:1] if procs else FAULT_TOPICS  # [:1]: fault/records
        topics = TOPICS if plan is None else (*TOPICS, *fault_topics)
        if procs and pacing[0] != "realtime":
            raise BenchError(
                f"fault plan {plan.name}: process faults fly in real time (--pacing realtime): "
                "in lock-step the sim waits for the killed node's answer"
            )
        if pacing[0] == "realtime":
            if plan is not None and not procs:
                raise BenchError("a fault plan of bus faults flies in lock-step only (for now)")
            topics = (*topics, *TIMING_TOPICS)
            params["sim_node"].update(
                pacing="realtime", rate=float(pacing[1]), deadline_policy=pacing[2]
            )
            if "fsw_node" in params:  # a flight computer on its own clock
                params["fsw_node"].update(
                    diagnostics=True, own_clock=True, cycle=float(spec.cycle), rate=float(pacing[1])
                )
        if pacing[0] == "realtime":
            h.recorder(out, topics, custom)
        else:  # lock-step: the sim waits while the recorder lags (sim_node.node)
            h.recorder(out, topics, custom, progress_of=bench_nodes(spec))
            params["sim_node"]["recorder_lag"] = RECORDER_LAG
        if live is not None:
            _start_live(h, *live)
            for p in params.values():  # one reader more: the bridge
                p["min_subscribers"] = int(p.get("min_subscribers", 2)) + 1
        nodes = bench_nodes(spec)
        poll = None
        if procs:
            if any(f.params["node"] == "fsw_node" for f in plan.faults):
                params["fsw_node"]["warm_store"] = str(h.work / "fsw_node.warm")
            poll = _process_faults(h, plan, params, spec)
            nodes = (*nodes, "process_faults")
        elif plan is not None:
            params["fsw_node"]["fault_bus"] = True
            params["radar_node"]["fault_bus"] = True
            params["sim_node"]["command_topic"] = "fault/command"
            fparams = {
                **{k: params["fsw_node"][k] for k in ("seed", "clock_epoch", "edits_file")},
                "discovery_timeout": params["fsw_node"]["discovery_timeout"],
                "plan_file": str(plan.path),
                "cycle": float(spec.cycle),
            }
            pf = h.params_file("fault_node", fparams)
            cmd = [str(h_bin()), "-m", "fault_node.node", *ros_args(), "--params-file", str(pf)]
            h.start("fault_node", cmd)
            nodes = (*nodes, "fault_node")
        for n in nodes:
            if n not in ("fault_node", "process_faults"):
                h.node(n, params[n])
        try:
            limit = max(600.0, 20 * timeout) + spec.truth.max_time * 2
            h.watch("sim_node", limit_s=limit, poll=poll)
        except BenchError:
            res = read_json(result_file)
            if res.get("finish_reason") not in ("stalled", "deadline"):
                raise
            tail = h.procs["sim_node"].tail()
            others = h.tails(n for n in h.procs if n != "sim_node")  # where each one stood
            raise BenchError(
                f"{res['detail']}\n  sim_node log tail:\n{tail}{others}" + h.renewals_text()
            ) from None
        res = read_json(result_file)
        h.wait_exit([n for n in nodes if n != "sim_node"])
    # each process's CPU time [s], up to its exit or stop (edl_bench.harness.Proc.cpu_s)
    res["cpu_s"] = {name: p.cpu_s for name, p in h.procs.items()}
    # live processes' shared-memory ports Fast DDS made anew (edl_bench.harness)
    res["dds_port_renewals"] = list(h.port_renewals)
    res["dds_port_renewed"] = [list(r) for r in h.port_renewed]  # (process, port, monotonic)
    if pacing[0] != "realtime":
        check_recording(out, bench_nodes(spec), res.get("published"))
    return res


def check_recording(out: Path, nodes: tuple[str, ...], published: int | None = None) -> None:
    """Every stream the `nodes` publish each cycle is in the bag at `out` as many times as
    truth/state (counted by reading the bag back), and truth/state as many times as the
    sim `published` (its result's count, when given), else a BenchError naming each short
    or long stream with its count."""
    try:
        counts = {name: info.count for name, info in bag_topics(out).items()}
    except BagReadError as exc:
        raise BenchError(f"the recording cannot be read back: {exc}") from None
    truth = by_name("truth/state").full
    want = counts.get(truth, 0)
    if published is not None and want != published:
        raise BenchError(
            f"the recording in {out} is incomplete: sim_node published {published} {truth} "
            f"messages, the bag has {want} (the bag is kept as recorded)"
        )
    off = {t: counts.get(t, 0) for t in per_cycle(nodes) if counts.get(t, 0) != want}
    if off:
        named = ", ".join(f"{t} {n}" for t, n in off.items())
        raise BenchError(
            f"the recording in {out} is incomplete: {truth} has {want} messages, but {named} "
            "(streams published every cycle must match it; the bag is kept as recorded)"
        )


def _process_faults(h: Harness, plan: FaultPlan, params: dict, spec: RunSpec):
    """Start the process-fault watcher (fault_node.process_node); returns the harness's
    poll, which kills and restarts the nodes as its request lines say (fsw_node warm, from
    its warm-restart record: fsw_node.node)."""
    fsw = params["fsw_node"]
    requests = h.work / "process_faults.jsonl"
    requests.touch()
    pf = h.params_file(
        "process_faults",
        {
            **{k: fsw[k] for k in ("seed", "clock_epoch", "edits_file", "discovery_timeout")},
            "plan_file": str(plan.path),
            "cycle": float(spec.cycle),
            "request_file": str(requests),
        },
    )
    cmd = [str(h_bin()), "-m", "fault_node.process_node", *ros_args(), "--params-file", str(pf)]
    h.start("process_faults", cmd)
    done = [0]

    def poll() -> None:
        lines = requests.read_text().splitlines()
        for line in lines[done[0] :]:
            if not line.endswith("}"):
                break  # a line still being written: next round
            r = json.loads(line)
            if r["state"] == "on" and r["node"] in h.procs:
                h.kill(r["node"])
            elif r["state"] == "off" and r["node"] == "fsw_node" and "fsw_node" not in h.procs:
                h.restart("fsw_node", {**params["fsw_node"], "warm_start": True})
            elif r["state"] == "off" and r["node"] not in h.procs:
                h.restart(r["node"])
            done[0] += 1

    return poll


def _start_live(h: Harness, port: int, wait_s: float) -> None:
    """Start the live bridge and wait until it is subscribed (after its client, if asked)."""
    import time

    ready = h.work / "live_ready"
    args = ["--port", str(port), "--wait", str(wait_s), "--ready-file", str(ready)]
    h.module("live_bridge", "edl_ros.live_bridge", args)
    deadline = time.monotonic() + wait_s + 30.0
    while not ready.exists():
        rc = h.procs["live_bridge"].poll()
        if rc is not None:
            raise BenchError(f"live_bridge exited ({rc})\n{h.procs['live_bridge'].tail()}")
        if time.monotonic() > deadline:
            raise BenchError("live_bridge did not come up")
        time.sleep(0.05)
