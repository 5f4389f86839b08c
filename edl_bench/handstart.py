"""`edl params`: everything needed to start the bench by hand, as a ROS 2 user does.

    edl params --scenario drop --out DIR [--seed N] [--domain-id N] [--bag DIR]
               [--dds-interface IFACE --dds-peer ADDR]

writes, for one run of the scenario:

- DIR/sim_node.yaml, radar_node.yaml, fsw_node.yaml: ROS 2 params files (`/**:
  ros__parameters:`), absolute paths, use_sim_time, the parameters `edl run` gives (from
  the same launcher.run_parameters) except that discovery waits forever
  (discovery_timeout 0): start the processes in any order, at any pace;
- DIR/edits.yaml when the scenario edits parameters by name;
- DIR/env.sh: ROS_DOMAIN_ID and the DDS settings of edl_bench.dds (loopback and shared
  memory only, or the opt-in profile written beside it), to `source` in every terminal;

and prints one command line per process (recorder, then the nodes), each self-contained
(`source DIR/env.sh && <the process>`), exactly as the harness starts them
(harness.node_command / recorder_command). A scripted scenario has no fsw_node.
"""

from __future__ import annotations

import argparse
import shlex
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path

from edl_bench.cores import validate
from edl_bench.dds import (
    PROFILE_VARS,
    DdsError,
    DdsOptIn,
    add_dds_options,
    domain_id_arg,
    env_script,
    opt_in,
    recorder_profile,
    write_profile,
)
from edl_bench.harness import node_command, params_yaml, recorder_command
from edl_bench.launcher import RECORDER_LAG, run_parameters

DEFAULT_DOMAIN = 0  # outside the 1..100 that `edl run` leases, so the two never meet


@dataclass(frozen=True)
class Recipe:
    scenario: str
    seed: int
    out: Path
    domain_id: int
    env_file: Path
    profile: Path
    bag: Path
    commands: dict[str, list[str]]  # process -> argv (recorder first, then the nodes)
    dds: DdsOptIn | None = None

    def lines(self) -> dict[str, str]:
        """Per process, the line to paste into a fresh terminal."""
        src = f"source {shlex.quote(str(self.env_file))}"
        return {name: f"{src} && {shlex.join(cmd)}" for name, cmd in self.commands.items()}


def write_recipe(
    scenario: str,
    out: Path,
    seed: int = 0,
    domain_id: int = DEFAULT_DOMAIN,
    dds: DdsOptIn | None = None,
    bag: Path | None = None,
    stall_timeout: float = 30.0,
) -> Recipe:
    """Write the params files and env.sh of one hand-started run into `out`."""
    spec = validate(scenario, seed)
    out = Path(out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    edits = None
    if spec.edits:
        edits = out / "edits.yaml"
        edits.write_text(spec.edits_yaml())
    params = run_parameters(spec, seed, edits, stall_timeout, discovery_timeout=0.0)
    profile = write_profile(dds, out)
    env_file = out / "env.sh"
    text = env_script(domain_id, profile)
    if dds is not None:
        text = "".join(f"# {ln}\n" for ln in _wrap(dds.warning())) + text
    env_file.write_text(text)
    bag = Path(bag).resolve() if bag else out / "bag"
    # lock-step: the sim waits while the recorder lags (sim_node.node; as edl run's bench)
    params["sim_node"]["recorder_lag"] = RECORDER_LAG
    # the nodes whose every-cycle streams it keeps up with (the slowest: edl_ros.recorder)
    # the recorder on its own profile: its ports' health check (edl_bench.dds)
    rec_profile = recorder_profile(profile, out)
    rec_env = [f"{k}={rec_profile}" for k in PROFILE_VARS]
    commands = {"recorder": ["env", *rec_env, *recorder_command(bag, progress_of=sorted(params))]}
    for node, p in params.items():
        f = out / f"{node}.yaml"
        f.write_text(params_yaml(p))
        commands[node] = node_command(node, f)
    return Recipe(spec.name, seed, out, domain_id, env_file, profile, bag, commands, dds)


def _wrap(text: str, width: int = 88) -> list[str]:
    return textwrap.wrap(text, width)


def format_recipe(r: Recipe) -> str:
    net = (
        f"DDS also on {r.dds.interface} (opt-in profile {r.profile.name})"
        if r.dds
        else "DDS on loopback and shared memory only"
    )
    names = [n for n in r.commands if n != "recorder"]
    out = [
        f"edl params: {r.scenario} (seed {r.seed}) written to {r.out}",
        f"  {', '.join(f'{n}.yaml' for n in names)}, env.sh (ROS_DOMAIN_ID={r.domain_id}; {net})",
        "",
        f"Start these {len(r.commands)} in separate terminals, in any order (each line is",
        "complete; or run them all from one shell with & after `source env.sh`):",
        "",
    ]
    for name, line in r.lines().items():
        out += [f"# {name}", line]
    out += [
        "",
        "The nodes wait for each other and for the recorder, then fly the lock-step.",
        f"At touchdown {', '.join(names)} exit by themselves; then stop the recorder with",
        f"Ctrl-C (it closes the bag {r.bag}).",
        "Ctrl-C any process to stop it early: stop the recorder last; the bag stays readable.",
    ]
    if (r.bag / "metadata.yaml").exists() or any(r.bag.glob("*.mcap")):
        out.append(f"Note: {r.bag} already holds a bag; remove it first (or pass --bag).")
    if r.dds is not None:
        out.append(
            f"The flight computer joins ROS_DOMAIN_ID {r.domain_id} with "
            f"{r.dds.address} as its discovery peer."
        )
    return "\n".join(out)


def cmd_params(args: argparse.Namespace) -> int:
    from edl_core.params import ParameterError

    try:
        dds = opt_in(args.dds_interface, args.dds_peer)
        r = write_recipe(args.scenario, Path(args.out), args.seed, args.domain_id, dds, args.bag)
    except (ParameterError, DdsError, OSError) as exc:
        print(f"edl params: {exc}", file=sys.stderr)
        return 2
    if dds is not None:
        print(f"edl params: {dds.warning()}", file=sys.stderr)
    print(format_recipe(r))
    return 0


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "params", help="params files, environment and commands to start the bench by hand"
    )
    p.add_argument("--scenario", default="nominal", help="name in config/scenarios or path")
    p.add_argument("--out", required=True, help="directory for the params files and env.sh")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--domain-id",
        type=domain_id_arg,
        default=DEFAULT_DOMAIN,
        help=f"ROS_DOMAIN_ID of the run (default {DEFAULT_DOMAIN}; `edl run` leases 1..100)",
    )
    p.add_argument("--bag", default=None, help="bag directory for the recorder (default OUT/bag)")
    add_dds_options(p)
    p.set_defaults(func=cmd_params)
    return p
