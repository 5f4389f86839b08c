"""`edl params`: the hand-start recipe's files and printed commands (issue 17), in process.
(tests/bench/test_hand_start.py runs what it prints.)"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
import yaml

from edl_bench import dds
from edl_bench.cli import main
from edl_bench.launcher import RECORDER_LAG, run_parameters
from edl_bench.scenario import load_scenario

BIN = Path(sys.executable).parent


def _params(path: Path) -> dict:
    doc = yaml.safe_load(path.read_text())
    assert list(doc) == ["/**"] and list(doc["/**"]) == ["ros__parameters"]
    return doc["/**"]["ros__parameters"]


def test_params_files_are_the_runs_with_waits_forever(tmp_path, capsys):
    assert main(["params", "--scenario", "drop", "--out", str(tmp_path), "--domain-id", "7"]) == 0
    printed = capsys.readouterr().out
    want = run_parameters(load_scenario("drop"), 0, None)
    for node in ("sim_node", "radar_node", "fsw_node"):
        got = _params(tmp_path / f"{node}.yaml")
        assert got.pop("use_sim_time") is True
        assert got.pop("discovery_timeout") == 0.0  # start in any order, at any pace
        if node == "sim_node":  # it waits while the recorder lags, as on edl run's bench
            assert got.pop("recorder_lag") == RECORDER_LAG
        exp = dict(want[node])
        exp.pop("discovery_timeout")
        assert got == exp, node
        files = {k: v for k, v in got.items() if k.startswith("files.") and v}
        assert files and all(Path(v).is_absolute() and Path(v).is_file() for v in files.values())
        line = (
            f"source {tmp_path}/env.sh && {BIN}/{node} --ros-args -r __ns:=/edl "
            f"--params-file {tmp_path}/{node}.yaml"
        )
        assert line in printed.splitlines(), printed
    env = (tmp_path / "env.sh").read_text()
    assert "export ROS_DOMAIN_ID=7" in env
    assert f"export FASTRTPS_DEFAULT_PROFILES_FILE={dds.LOOPBACK_PROFILE}" in env
    progress = "--progress-of fsw_node,radar_node,sim_node"
    assert f"edl_recorder --bag-dir {tmp_path}/bag {progress} --ros-args" in printed
    assert printed.count(f"source {tmp_path}/env.sh && ") == 4


def test_a_scripted_scenario_has_no_flight_software(tmp_path, capsys):
    assert main(["params", "--scenario", "scripted", "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    assert not (tmp_path / "fsw_node.yaml").exists() and "fsw_node" not in printed
    assert _params(tmp_path / "sim_node.yaml")["files.timeline"]


def test_the_opt_in_writes_its_profile_and_warns(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(dds, "interfaces", lambda: ["lo", "hil0"])
    monkeypatch.setattr(dds, "ipv4_address", lambda i: "10.0.0.1")
    args = ["params", "--scenario", "drop", "--out", str(tmp_path)]
    assert main([*args, "--dds-interface", "hil0", "--dds-peer", "10.0.0.2"]) == 0
    cap = capsys.readouterr()
    profile = tmp_path / "dds_hil0.xml"
    assert '<interface name="hil0" />' in profile.read_text()
    env = (tmp_path / "env.sh").read_text()
    assert f"export FASTRTPS_DEFAULT_PROFILES_FILE={profile}" in env
    assert "neither authenticated nor encrypted" in cap.err and "neither authenticated" in env


@pytest.mark.parametrize(
    "extra,message",
    [
        (["--scenario", "no_such"], "no such scenario"),
        (["--dds-peer", "10.0.0.2"], "--dds-peer needs --dds-interface"),
        (["--dds-interface", "no-such-if0"], "no such network interface"),
    ],
)
def test_bad_input_is_refused_naming_it(tmp_path, capsys, extra, message):
    assert main(["params", "--out", str(tmp_path / "p"), *extra]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "p").exists()


def test_a_domain_outside_the_dds_range_is_refused(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        main(["params", "--out", str(tmp_path), "--domain-id", "300"])
    assert e.value.code == 2 and "outside 0..232" in capsys.readouterr().err


@pytest.mark.parametrize(
    "extra,message",
    [
        (["--dds-interface", "hil0"], "give --domain-id N too"),
        (["--dds-interface", "hil0", "--domain-id", "5", "--mode", "inprocess"], "only for --mode"),
        (["--dds-peer", "10.0.0.2"], "--dds-peer needs --dds-interface"),
    ],
)
def test_edl_run_refuses_an_incomplete_opt_in(tmp_path, capsys, monkeypatch, extra, message):
    monkeypatch.setattr(dds, "interfaces", lambda: ["lo", "hil0"])
    monkeypatch.setattr(dds, "ipv4_address", lambda i: "10.0.0.1")
    out = tmp_path / "never"
    assert main(["run", "--scenario", "drop", "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert message in err and "nothing was run or recorded" in err
    assert not out.exists()


def test_an_explicit_domain_is_leased_exclusively():
    from edl_bench.harness import BenchError, DomainLease

    a = DomainLease(domain_id=201)
    try:
        assert a.domain_id == 201
        with pytest.raises(BenchError, match="201 is leased by another bench run"):
            DomainLease(domain_id=201)
    finally:
        a.release()
    DomainLease(domain_id=201).release()


def test_a_folder_named_like_the_scenario_is_not_taken_for_it(tmp_path, capsys, monkeypatch):
    """`--out /tmp/drop`, then `edl params --scenario drop` run from /tmp."""
    (tmp_path / "drop").mkdir()
    monkeypatch.chdir(tmp_path)
    assert main(["params", "--scenario", "drop", "--out", str(tmp_path / "drop")]) == 0
    assert (tmp_path / "drop" / "sim_node.yaml").is_file()
