"""Foxglove: the shipped layout fits a real bag (every topic, field path and frame it names
is in the bag's own schemas and tf), and the live view of an in-process run delivers every
recorded message, byte for byte, to a WebSocket client."""

from __future__ import annotations

import json
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import _live  # noqa: E402
from _bench import EDL, REPO  # noqa: E402

from edl_bench.layout_check import check_layout, layout_frames, layout_paths  # noqa: E402
from edl_ros.bag import read_messages  # noqa: E402

LAYOUT = REPO / "config" / "foxglove" / "edl.json"


def test_the_shipped_layout_fits_a_bag(drop_inprocess):
    layout = json.loads(LAYOUT.read_text())
    assert len(layout_paths(layout)) > 25 and layout_frames(layout)
    assert check_layout(layout, drop_inprocess) == []


def test_the_layout_file_is_what_its_script_writes(tmp_path):
    import runpy

    mod = runpy.run_path(str(REPO / "scripts" / "make_foxglove_layout.py"))
    assert json.loads(LAYOUT.read_text()) == json.loads(json.dumps(mod["LAYOUT"]))


def payloads(bag: Path) -> dict[str, list[bytes]]:
    out = defaultdict(list)
    for m in read_messages(bag, decode=False):
        out[m.topic].append(m.data)
    return out


def run_live(tmp_path: Path, mode: str) -> tuple[dict, Path]:
    """`edl run --scenario drop --live PORT --live-wait` with a client; (received, bag)."""
    port = _live.free_port()
    out = tmp_path / "run"
    cmd = [str(EDL), "run", "--scenario", "drop", "--mode", mode, "--out", str(out)]
    cmd += ["--no-report", "--live", str(port), "--live-wait", "60"]
    proc = subprocess.Popen(cmd, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    try:
        got = _live.collect(port, limit_s=240.0)
        log = proc.communicate(timeout=240)[0].decode()
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, log
    return got, out


def check_live(got: dict, bag: Path) -> None:
    recorded = payloads(bag)
    received = {t: [d for _, d in v] for t, v in got["messages"].items()}
    if set(received) != set(recorded):  # name what is missing, with the bridge's own account
        log = bag / "logs" / "live_bridge.log"
        tail = log.read_text()[-3000:] if log.is_file() else "(no bridge log: in process)"
        counts = {t: (len(received.get(t, ())), len(v)) for t, v in recorded.items()}
        raise AssertionError(
            f"topics recorded but not received: {sorted(set(recorded) - set(received))}; "
            f"received but not recorded: {sorted(set(received) - set(recorded))}; "
            f"(received, recorded) per topic: {counts}; channels advertised: "
            f"{sorted(got['channels'].values())}\n  live_bridge log tail:\n{tail}"
        )
    for topic, data in recorded.items():
        assert received[topic] == data, topic  # every message, in order, the same bytes
    assert got["schemas"]["/tf"] == ("tf2_msgs/msg/TFMessage", "cdr")
    assert len(got["times"]) == len(recorded["/clock"])  # the sim time, once a cycle


def test_live_view_in_process(tmp_path):
    got, bag = run_live(tmp_path, "inprocess")
    check_live(got, bag)
