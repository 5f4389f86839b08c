"""Replay: a recorded bag's sensor streams drive a fresh flight software, alone.

    edl replay BAG --node fsw --out DIR [--scenario NAME] [--seed N] [--window W]
               [--expect-identical]

On the bench (`run_replay`): a fresh ROS_DOMAIN_ID (launcher.DomainLease, bench_env), the
recorder and fsw_node as real processes, and the player (edl_ros.player) publishing the
bag's /clock, imu/increment, radar/measurement and sensors/discrete of each cycle as the
recorded CDR bytes; what the flight software puts out (fsw/command, fsw/events,
fsw/phase, fsw/nav, fsw/odom) is recorded to DIR with the inputs fed. Flow control: cycle
k is published only once the command of cycle k - W has come back (W = 1 is strict
lock-step; the node buffers inputs by cycle, and W stays far below the topics' keep_last
depth of 1000, so nothing is dropped), and only while the recorder has taken all but
RECORDER_LAG of the commands back (it reports that on recorder/progress): a recorder
starved on a busy machine otherwise falls behind by more than the node's writer history,
and the writer drops what the recorder has not taken yet. At the end the player publishes
sim/status FINISHED, on which fsw_node exits.

In process (`replay_inprocess`, edl_ros/cycles.py): the same inputs,
deserialised exactly as fsw_node does, stepped through a FlightSoftware core; the fast path
for trigger tests and navigation-error records. Crafted cases edit the per-cycle inputs
(`CycleInputs`) and replay them either way (`write_inputs_bag`).

Since the flight software is deterministic in its inputs, replaying the bag of a
closed-loop run reproduces its events at the same cycles. A run with a fault plan is
replayed from what the flight software read behind the injector (the faulted inputs and
the frame ticks, recorded on fault/*): fsw_node then runs behind the player as it ran
behind fault_node, and its outputs equal the recording's too.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from edl_ros.cycles import (
    CycleInputs,
    decode,
    load_inputs,
    replay_inprocess,
    write_inputs_bag,
)

__all__ = [
    "CycleInputs",
    "add_parser",
    "cmd_replay",
    "decode",
    "load_inputs",
    "replay_inprocess",
    "run_replay",
    "write_inputs_bag",
]

NODES = {"fsw": "fsw_node"}
# Commands the recorder may be behind the player (plus the window: below the writers'
# keep_last 1000).
RECORDER_LAG = 400
OUTPUT_TOPICS = ("fsw/command", "fsw/events", "fsw/phase", "fsw/nav", "fsw/odom", "sim/status")


def _scenario_of(bag: Path, scenario: str | None, seed: int | None) -> tuple[str, int]:
    """The scenario and seed of a run directory (its summary.json) unless given."""
    s = bag / "summary.json" if bag.is_dir() else bag.parent / "summary.json"
    meta = json.loads(s.read_text()) if s.is_file() else {}
    sc = scenario or meta.get("scenario")
    if sc is None:
        raise ValueError(f"{bag}: no summary.json naming the scenario; pass --scenario")
    return sc, int(seed if seed is not None else meta.get("seed", 0))


def run_replay(
    bag: str | Path,
    node: str,
    out: str | Path,
    scenario: str | None = None,
    seed: int | None = None,
    window: int = 50,
    timeout: float = 30.0,
) -> dict:
    """Replay `bag` into a fresh `node` process on the bench; records to `out`. Returns
    the player's result (cycles fed, commands back, wall time)."""
    from edl_bench.harness import BenchError, Harness, read_json
    from edl_bench.launcher import node_parameters
    from edl_bench.replay_check import check_bag
    from edl_bench.scenario import load_scenario
    from edl_ros.bag import bag_files
    from edl_ros.cycles import has_bus
    from edl_ros.topics import TOPICS

    if node not in NODES:
        raise ValueError(f"unknown node {node!r} (known: {sorted(NODES)})")
    if not 1 <= window < 1000 - RECORDER_LAG:
        raise ValueError(
            f"window {window}: must be 1..{999 - RECORDER_LAG} (with the recorder's allowed lag "
            f"of {RECORDER_LAG}, below the topics' keep_last depth of 1000)"
        )
    bag, out = Path(bag), Path(out)
    bag_files(bag)  # BagReadError now if there is no bag there
    check_bag(bag)  # ... or if it is damaged: read whole before anything starts
    sc_name, seed = _scenario_of(bag, scenario, seed)
    spec = load_scenario(sc_name)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    with Harness(out) as h:
        edits = h.write("edits.yaml", spec.edits_yaml()) if spec.edits else None
        params = node_parameters(spec, seed, edits)[NODES[node]]
        if has_bus(bag):  # a run with a fault plan: the inputs as read behind the injector
            params["fault_bus"] = True
        result_file = h.work / "player.json"
        outputs = [t for t in TOPICS if t.name in OUTPUT_TOPICS]
        h.recorder(out, outputs, progress_of=(NODES[node],))  # its slowest: edl_ros.recorder
        h.node(NODES[node], params)
        player_args = ["--bag", str(bag), "--window", str(window), "--timeout", str(timeout)]
        player_args += ["--recorder-lag", str(RECORDER_LAG)]
        h.module("player", "edl_ros.player", [*player_args, "--result", str(result_file)])
        try:
            h.watch("player", limit_s=3600.0)
        except BenchError as exc:
            # the node under replay's and the recorder's last lines too (the player's, or
            # the process that died, are in exc)
            others = h.tails([NODES[node], "recorder"])
            raise BenchError(f"replay failed: {exc}{others}") from None
        h.wait_exit([NODES[node]])
        res = read_json(result_file)
        res["dds_port_renewals"] = list(h.port_renewals)  # edl_bench.harness
    res.update(
        scenario=spec.name, seed=seed, bag=str(bag), node=node, wall_time_s=time.perf_counter() - t0
    )
    (out / "replay.json").write_text(json.dumps(res, indent=1))
    return res


def cmd_replay(args: argparse.Namespace) -> int:
    from edl_bench.harness import BenchError
    from edl_core.params import ParameterError
    from edl_ros.bag import BagReadError

    out = Path(args.out)
    if out.exists() and any(out.iterdir()):
        print(f"edl replay: output directory {out} is not empty", file=sys.stderr)
        return 2
    try:
        res = run_replay(
            args.bag, args.node, out, args.scenario, args.seed, args.window, args.timeout
        )
    except (ValueError, ParameterError, BagReadError) as exc:
        print(f"edl replay: {exc}", file=sys.stderr)
        return 2
    except BenchError as exc:
        print(f"edl replay: bench failed: {exc}", file=sys.stderr)
        return 1
    print(
        f"edl replay: {res['cycles_fed']} cycles fed, {res['commands']} commands back in "
        f"{res['wall_time_s']:.1f} s; recorded to {out}"
    )
    from edl_bench.replay_check import divergence, has_faults

    diff = divergence(args.bag, out)
    if diff is None:
        print("edl replay: identical: the fresh flight software's commands, events, phases "
              "and navigation equal the recording's")  # fmt: skip
        return 0
    print(f"edl replay: DIVERGED: {diff}")
    from edl_ros.cycles import has_bus

    if has_faults(args.bag) and not has_bus(args.bag):
        print("edl replay: the recording injected faults but holds no faulted inputs (a bag "
              "of an older rig): the fresh node read the sensor topics without them, so a "
              "divergence is expected")  # fmt: skip
    return 1 if args.expect_identical else 0


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register `edl replay` on the `edl` command's subparsers."""
    r = subparsers.add_parser("replay", help="feed a bag's sensor topics into a fresh node")
    r.add_argument("bag", help="bag directory (or .mcap file) of a recorded run")
    r.add_argument("--node", choices=sorted(NODES), default="fsw")
    r.add_argument("--out", required=True, help="output directory for the node's recording")
    r.add_argument("--scenario", default=None, help="default: the run's summary.json")
    r.add_argument("--seed", type=int, default=None, help="default: the run's summary.json")
    r.add_argument(
        "--window",
        type=int,
        default=50,
        help="cycles in flight ahead of the last command back (1 = lock-step)",
    )
    r.add_argument(
        "--timeout",
        type=float,
        default=30.0,
        help="seconds without a command back before the replay is declared stalled",
    )
    r.add_argument(
        "--expect-identical",
        action="store_true",
        help="exit 1 if the fresh node's outputs differ from the recording's (regression check)",
    )
    r.set_defaults(func=cmd_replay)
    return r
