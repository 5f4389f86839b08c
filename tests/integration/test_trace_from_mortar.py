"""A Monte Carlo case's trace from mortar fire on (edl_bench.bagdata.TraceSink) gives the
rows of a trace from entry from that cycle on, and every figure of the case's row."""

from __future__ import annotations

import math

import numpy as np
import pytest

from edl_bench.bagdata import TraceSink
from edl_bench.inprocess import run_inprocess
from edl_bench.mc_case import case_figures
from edl_bench.scenario import load_scenario
from edl_core.contract import Event
from edl_core.names import Ev


@pytest.fixture(scope="module")
def traces():
    spec = load_scenario("nominal")
    out = {}
    for start in ("entry", "mortar_fire"):
        tr = TraceSink(start=start)
        run_inprocess(spec, 0, None, trace=tr)
        out[start] = tr.data()
    return out


def test_the_rows_from_mortar_fire_are_the_entry_traces_rows_from_there(traces):
    full, short = traces["entry"].truth, traces["mortar_fire"].truth
    fire = traces["entry"].event(Ev.MORTAR_FIRE, "sim")
    k = full.index_of_cycle(fire.cycle)
    assert short.cycle[0] == fire.cycle and len(short) == len(full) - k > 3000
    for name in ("t", "r_mci", "v_enu", "q_enu", "w", "aoa", "mach", "qbar", "chute_drag"):
        a, b = getattr(full, name)[k:], getattr(short, name)
        assert np.array_equal(a, b, equal_nan=True), name
    assert full.line_peak.keys() == short.line_peak.keys()
    for line, peaks in full.line_peak.items():
        assert np.array_equal(peaks[k:], short.line_peak[line], equal_nan=True), line


def test_every_figure_of_a_case_is_the_same(traces):
    a, b = case_figures(traces["entry"]), case_figures(traces["mortar_fire"])
    assert a.keys() == b.keys() and len(a) > 25
    for name, x in a.items():
        assert x == b[name] or (math.isnan(x) and math.isnan(b[name])), name
    assert math.isfinite(a["deploy_mach"]) and math.isfinite(a["peak_riser_force_n"])


def test_a_mortar_fired_without_the_flight_softwares_event_is_an_error():
    class Sim:
        cycle, entered, kind = 400, True, "entry"

    tr = TraceSink(start="mortar_fire")
    assert not tr.wants_truth(Sim())
    with pytest.raises(ValueError, match="cycle 400 with no flight-software event"):
        tr.put("sim/events", Event(Ev.MORTAR_FIRE, "sim", 400, 20.0, "mortar fired"))
    with pytest.raises(ValueError, match="one of"):
        TraceSink(start="heatshield")
