"""The flight-software process loads nothing of the truth side.

fsw_node's real process entry (the console script a bench run starts) is run with its
inputs, builds its core and waits for peers that never come; Python's import-time report
(PYTHONPROFILEIMPORTTIME, which survives the ROS wheels' re-exec) lists every module the
process imported. None may belong to sim_node or radar_node, and the list must be complete
enough to mean something (the core and the ROS side are in it). The same holds when it
starts from a checkpoint (its part of the checkpoint alone is read)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from _bench import run_edl

from edl_bench.harness import DomainLease, bench_env
from edl_bench.scenario import load_scenario

BIN = Path(sys.executable).parent


def _imported(stderr: str) -> set[str]:
    mods = set()
    for line in stderr.splitlines():
        if line.startswith("import time:") and "|" in line:
            name = line.rsplit("|", 1)[1].strip()
            if name and name != "imported package":
                mods.add(name)
    return mods


@pytest.mark.parametrize("start", ["built", "checkpoint"])
def test_fsw_node_process_loads_no_truth_module(start, tmp_path):
    spec = load_scenario("nominal" if start == "built" else "drop")
    params = [f"files.fsw:={spec.fsw.files['fsw']}", "discovery_timeout:=2.0"]
    if start == "checkpoint":
        out = tmp_path / "run"
        res = run_edl(["run", "--scenario", "drop", "--mode", "inprocess", "--out", str(out),
                       "--no-report", "--checkpoint-at", "cycle:20"])  # fmt: skip
        assert res.returncode == 0, res.stderr
        params.append(f"checkpoint:={out / 'checkpoints/cycle_20'}")
    lease = DomainLease()
    try:
        env = bench_env(lease.domain_id)
        env["PYTHONPROFILEIMPORTTIME"] = "1"
        cmd = [str(BIN / "fsw_node"), "--ros-args", "-r", "__ns:=/edl"]
        for p in params:
            cmd += ["-p", p]
        res = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
    finally:
        lease.release()
    mods = _imported(res.stderr)
    assert res.returncode == 4, res.stderr[-2000:]  # it waited for peers, as it should
    if start == "checkpoint":
        assert "fsw at cycle 20" in res.stderr + res.stdout
    assert {"fsw_node.core", "fsw_node.navigation", "edl_ros.node", "rclpy"} <= mods
    truth = sorted(m for m in mods if m.split(".")[0] in ("sim_node", "radar_node"))
    assert truth == [], f"fsw_node's process imported the truth side: {truth}"
