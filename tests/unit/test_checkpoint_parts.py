"""Checkpoint parts (edl_core.checkpoint): the truth's model keeps its shared buffers
through pickling, each part may name only its own node's modules and the floor's, and
the type and hash of every part are checked."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from edl_core import checkpoint as ck
from sim_node.model import LAYOUT, build


def _model():
    fields = {}
    for name, kind, nd in LAYOUT:
        shape = (2,) * nd
        if nd == 0:
            fields[name] = 1.0 if kind == "f" else 0
        elif kind == "f":
            fields[name] = np.arange(2**nd, dtype=float).reshape(shape)
        else:
            fields[name] = np.zeros(shape, dtype=np.int64)
    return build(**fields)


def test_a_pickled_model_writes_into_its_own_buffers():
    """The compiled code reads the flat buffers; a field written after a round trip (the
    wrenches set every cycle) must reach them, or a checkpoint flies another vehicle."""
    m = pickle.loads(pickle.dumps(_model()))
    m.b_fext[:] = -5.0
    m.jn_stat[:] = -3
    assert np.shares_memory(m.b_fext, m.fb) and np.shares_memory(m.jn_stat, m.ib)
    assert (m.fb == -5.0).sum() == m.b_fext.size and (m.ib == -3).sum() == m.jn_stat.size


class FlightSoftware:  # a stand-in with the real one's qualified name is not enough
    pass


def test_a_flight_software_part_naming_truth_code_is_refused(tmp_path):
    from fsw_node.core import FlightSoftware as Real
    from sim_node.atmosphere import Atmosphere

    fsw = Real.__new__(Real)
    fsw.__dict__["smuggled"] = Atmosphere.__new__(Atmosphere)
    d = ck.write(tmp_path / "c", {"fsw": fsw}, {"scenario": "x", "seed": 0, "cycle": 0, "t": 0.0})
    with pytest.raises(ck.CheckpointError, match=r"the fsw part names sim_node\.atmosphere"):
        ck.read_part(d, "fsw")


def test_a_part_of_the_wrong_type_is_not_written(tmp_path):
    with pytest.raises(ck.CheckpointError, match="not a fsw_node.core.FlightSoftware"):
        ck.write(tmp_path / "c", {"fsw": FlightSoftware()}, {})


def test_manifest_format_and_missing_parts_are_named(tmp_path):
    from radar_node.core import Radar

    d = ck.write(tmp_path / "c", {"radar": Radar.__new__(Radar)},
                 {"scenario": "x", "seed": 0, "cycle": 0, "t": 0.0})  # fmt: skip
    with pytest.raises(ck.CheckpointError, match="holds no sim part"):
        ck.read_part(d, "sim")
    (d / ck.MANIFEST).write_text('{"format": 99}')
    with pytest.raises(ck.CheckpointError, match="format 99, this rig reads 1"):
        ck.read_part(d, "radar")


def test_a_part_written_by_other_code_is_refused_naming_its_revision(tmp_path):
    """Each part records its code's fingerprint (edl_core.checkpoint.code_fingerprint);
    a part of other code, or of a checkpoint from before fingerprints, is refused with
    the revision that wrote it, before its pickle is loaded."""
    import json

    from radar_node.core import Radar

    meta = {"scenario": "x", "seed": 0, "cycle": 0, "t": 0.0, "git": "abc1234"}
    d = ck.write(tmp_path / "c", {"radar": Radar.__new__(Radar)}, meta)
    man = json.loads((d / ck.MANIFEST).read_text())
    assert man["code"] == {"radar": ck.code_fingerprint("radar")}
    ck.read_part(d, "radar")  # this code's: loads
    man["code"]["radar"] = "0123456789abcdef"
    (d / ck.MANIFEST).write_text(json.dumps(man))
    with pytest.raises(ck.CheckpointError, match=r"by other code .*0123456789abcdef.*abc1234"):
        ck.read_part(d, "radar")
    del man["code"]
    (d / ck.MANIFEST).write_text(json.dumps(man))
    with pytest.raises(ck.CheckpointError, match=r"before checkpoints recorded .*abc1234"):
        ck.read_part(d, "radar")
    # the fingerprint follows the part's own packages: radar's is not the fsw's
    assert ck.code_fingerprint("radar") != ck.code_fingerprint("fsw")


def _fsw():
    from fsw_node.core import FlightSoftware as Real

    return Real.from_file(ck_repo() / "config/fsw/phoenix_fsw.yaml")


def ck_repo():
    from pathlib import Path

    return Path(__file__).resolve().parents[2]


def test_a_warm_record_round_trips_and_each_rewrite_replaces_it_whole(tmp_path):
    """fsw_node's warm-restart record: the core back as it was, the header with it; a
    rewrite leaves no temporary file and a reader never sees half of one."""
    fsw = _fsw()
    rec = tmp_path / "fsw_node.warm"
    ck.write_warm(rec, "fsw", fsw, {"cycle": 7, "t": 0.35, "seed": 3})
    fsw.cycle = 8
    ck.write_warm(rec, "fsw", fsw, {"cycle": 8, "t": 0.4, "seed": 3})
    back, head = ck.read_warm(rec, "fsw")
    assert head["cycle"] == 8 and head["seed"] == 3 and head["role"] == "fsw"
    assert back.cycle == 8
    a, b = fsw.frame(9, 0.45), back.frame(9, 0.45)  # the same state flies the same frame
    assert a.command == b.command and [(e.name, e.reason) for e in a.events] == [
        (e.name, e.reason) for e in b.events
    ]
    assert [p.name for p in tmp_path.iterdir()] == ["fsw_node.warm"]


def test_a_warm_restart_reports_the_gap_in_its_first_frame():
    fsw = _fsw()
    fsw.cycle, fsw.t = 120, 6.0
    fsw.warm_restarted()
    events = fsw.frame(200, 10.0).events
    warm = [e for e in events if e.name == "fault_warm_restart"]
    assert len(warm) == 1 and "record of cycle 120" in warm[0].reason
    assert "cycles 121-199 not flown" in warm[0].reason
    assert not [e for e in fsw.frame(201, 10.05).events if e.name == "fault_warm_restart"]


@pytest.mark.parametrize(
    "damage, message",
    [
        (lambda b: b"not a record" + b, "not a warm-restart record"),
        (lambda b: b[:-3] + b"xyz", r"its SHA-256 is not its header's \(damaged\)"),
        (lambda b: b.replace(b'"role": "fsw"', b'"role": "sim"'), "a 'sim' record, not 'fsw'"),
    ],
)
def test_a_damaged_or_foreign_warm_record_is_refused_by_name(tmp_path, damage, message):
    rec = tmp_path / "fsw_node.warm"
    ck.write_warm(rec, "fsw", _fsw(), {"cycle": 1, "t": 0.05, "seed": 0})
    rec.write_bytes(damage(rec.read_bytes()))
    with pytest.raises(ck.CheckpointError, match=message):
        ck.read_warm(rec, "fsw")
    with pytest.raises(ck.CheckpointError, match="unreadable"):
        ck.read_warm(tmp_path / "none.warm", "fsw")


def test_a_warm_record_naming_truth_code_is_refused(tmp_path):
    from sim_node.atmosphere import Atmosphere

    fsw = _fsw()
    fsw.__dict__["smuggled"] = Atmosphere.__new__(Atmosphere)
    rec = tmp_path / "fsw_node.warm"
    ck.write_warm(rec, "fsw", fsw, {"cycle": 1, "t": 0.05, "seed": 0})
    with pytest.raises(ck.CheckpointError, match=r"the fsw part names sim_node\.atmosphere"):
        ck.read_warm(rec, "fsw")
