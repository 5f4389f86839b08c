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
