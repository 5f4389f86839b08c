"""Fault plans: every shipped plan loads; a wrong plan is refused with a message naming the
file, the key and the reason."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from edl_core.params import ParameterError
from fault_node.plan import PLAN_DIR, known_plans, load_plan, plan_path

S = 'source: "E: test"'
GOOD = f"""
name: t
faults:
  - name: nan_alt
    kind: corrupt
    topic: radar/measurement
    trigger: {{time: {{value: 10.0, unit: s, {S}}}}}
    duration: {{value: 0.5, unit: s, {S}}}
    params: {{field: altitude, value: nan}}
  - name: bias
    kind: imu_bias
    trigger: {{event: radar_on, source: fsw, delay: {{value: 2.0, unit: s, {S}}}}}
    params: {{gyro: {{value: [0.0, 0.0, 1.0], unit: deg/s, {S}}}}}
expect:
  - {{event: fault_radar_altitude, after: nan_alt, within: {{value: 0.1, unit: s, {S}}}}}
  - {{figure: touchdown_vertical_speed_mps, max: {{value: 3.6, unit: m/s, {S}}}}}
"""


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "plan.yaml"
    p.write_text(text)
    return p


def _problems(tmp_path: Path, text: str) -> str:
    with pytest.raises(ParameterError) as exc:
        load_plan(_write(tmp_path, text))
    return str(exc.value)


def test_a_good_plan_is_loaded_in_si(tmp_path):
    plan = load_plan(_write(tmp_path, GOOD))
    alt, bias = plan.faults
    assert alt.duration == pytest.approx(0.5)
    assert math.isnan(alt.params["value"]) and alt.stream == "radar"
    assert bias.topic == "imu/increment" and bias.trigger.event == "radar_on"
    assert bias.trigger.delay == 2.0
    assert bias.params["gyro"][2] == pytest.approx(math.radians(1.0))
    assert bias.params["accel"] == [0.0, 0.0, 0.0]
    fig = plan.expect[1]
    assert fig.max == pytest.approx(3.6)  # in the figure's own unit, m/s
    assert plan.classes == ["message", "sensor"]


def test_every_shipped_plan_loads():
    names = known_plans()
    assert len(names) >= 4
    for n in names:
        plan = load_plan(plan_path(n))
        assert plan.path == (PLAN_DIR / f"{n}.yaml").resolve()
        assert plan.expect, f"{n} states no expected outcome"


@pytest.mark.parametrize(
    "old, new, needle",
    [
        ("kind: corrupt", "kind: explode", "faults[0].kind"),
        ("    topic: radar/measurement\n", "", "faults[0].topic: a message fault needs"),
        ("field: altitude", "field: altitud", "faults[0].params.field: field 'altitud'"),
        ("value: nan}", "value: 12}", "faults[0].params.value"),
        ("{time: {value: 10.0", "{cycle: 3, time: {value: 10.0", "exactly one of time, cycle"),
        ("value: 0.5, unit: s", "value: 0.5, unit: kg", "faults[0].duration"),
        ("name: bias", "name: nan_alt", "names used more than once: ['nan_alt']"),
        ("after: nan_alt", "after: nan_alt2", "expect[0].after: no fault named 'nan_alt2'"),
        ("unit: m/s", "unit: deg", "expect[1].max"),
        ("touchdown_vertical_speed_mps", "touchdown_speed", "carries no unit in its name"),
        ("source: fsw, delay", "source: radar, delay", "faults[1].trigger.source"),
        ("name: t\n", "name: t\ncheckpoint: radar_lock\n", "checkpoint: a plan of process"),
    ],
)
def test_a_wrong_plan_names_the_problem(tmp_path, old, new, needle):
    assert old in GOOD
    msg = _problems(tmp_path, GOOD.replace(old, new, 1))
    assert str(tmp_path / "plan.yaml") in msg
    assert needle in msg, msg


def test_a_missing_plan_lists_the_known_ones(tmp_path):
    with pytest.raises(ParameterError) as exc:
        load_plan(plan_path("no_such_plan"))
    assert "no such fault plan" in str(exc.value)
    assert known_plans()[0] in str(exc.value)


def test_a_figure_expectation_needs_a_bound(tmp_path):
    text = GOOD.replace(", max: {value: 3.6, unit: m/s, " + S + "}", "")
    assert text != GOOD
    assert "a figure needs min or max" in _problems(tmp_path, text)


def test_a_scenario_may_name_its_fault_plan(tmp_path):
    from edl_bench.scenario import SCENARIO_DIR, load_scenario

    sc = tmp_path / "drop_faulted.yaml"
    plan = PLAN_DIR / "drop_separation_pyro_fail.yaml"
    sc.write_text(f"base: {SCENARIO_DIR / 'drop.yaml'}\nname: d\nfaults: {plan}\n")
    assert load_scenario(sc).faults == plan
    assert load_scenario("drop").faults is None
    sc.write_text(f"base: {SCENARIO_DIR / 'drop.yaml'}\nname: d\nfaults: missing.yaml\n")
    with pytest.raises(ParameterError, match="faults: file not found: .*missing.yaml"):
        load_scenario(sc)
