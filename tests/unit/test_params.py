"""The parameter loader: every problem named with file, key and reason."""

from __future__ import annotations

import numpy as np
import pytest

from edl_core.params import (
    ListOf,
    Opt,
    ParameterError,
    Qty,
    Table,
    check_inertia,
    inertia_tensor,
    load,
)

SCHEMA = {
    "k": Qty("N/m", min=0, min_exclusive=True),
    "v": Qty("m", shape=(3,)),
    "name": Opt(str),
    "tab": Table(("mach", "cd"), ("-", "-"), increasing="mach"),
    "items": ListOf({"m": Qty("kg", min=0)}, min_len=1),
}
GOOD = """
k: {value: 60000, unit: N/m, source: "S: paper"}
v: {value: [1, 2.5, 3e2], unit: m, source: "E: guess"}
name: riser
tab: {columns: [mach, cd], units: ["-", "-"], source: "F: x", rows: [[0.5, 1.0], [1.0, 1.2]]}
items: [{m: {value: 2, unit: kg, source: "E: y"}}]
"""


def _write(tmp_path, text):
    p = tmp_path / "p.yaml"
    p.write_text(text)
    return p


def test_a_good_file_loads_to_plain_floats_arrays_and_tables(tmp_path):
    d = load(_write(tmp_path, GOOD), SCHEMA)
    assert d["k"] == 60000.0 and isinstance(d["k"], float)
    assert np.array_equal(d["v"], [1.0, 2.5, 300.0])
    assert np.array_equal(d["tab"].col("cd"), [1.0, 1.2])
    assert d["items"][0]["m"] == 2.0


@pytest.mark.parametrize(
    "old,new,key,reason",
    [
        ("value: 60000,", "value: -5,", "k", "must be > 0 N/m"),
        ("unit: N/m", "unit: kN/m", "k", "unit must be 'N/m'"),
        ('source: "S: paper"', 'source: "the paper"', "k", "source tag must"),
        ("value: [1, 2.5, 3e2]", "value: [1, 2.5]", "v", "value must be (3,) numbers"),
        ("name: riser", "name: 3", "name", "expected str"),
        ("[1.0, 1.2]]", "[0.5, 1.2]]", "tab", "must be strictly increasing"),
        ("name: riser", "name: riser\nextra: 1", "extra", "unknown key"),
        ("value: 2,", "value: .nan,", "items[0].m", "must be finite"),
    ],
)
def test_each_problem_names_the_file_the_key_and_the_reason(tmp_path, old, new, key, reason):
    assert old in GOOD
    p = _write(tmp_path, GOOD.replace(old, new))
    with pytest.raises(ParameterError) as ei:
        load(p, SCHEMA)
    msg = str(ei.value)
    assert str(p) in msg and f"{key}:" in msg and reason in msg, msg


def test_a_missing_key_is_reported(tmp_path):
    p = _write(tmp_path, GOOD.replace("name: riser\n", ""))
    with pytest.raises(ParameterError, match="name: missing"):
        load(p, SCHEMA)


def test_every_problem_is_reported_at_once(tmp_path):
    p = _write(
        tmp_path, GOOD.replace("value: 60000,", "value: -5,").replace("name: riser", "name: 3")
    )
    with pytest.raises(ParameterError) as ei:
        load(p, SCHEMA)
    assert len(ei.value.problems) == 2


def test_inertia_must_be_physical():
    problems: list[str] = []
    check_inertia(inertia_tensor([1.0, 1.0, 5.0], [0, 0, 0]), "J", problems)
    assert "triangle inequality" in problems[0]
    problems = []
    check_inertia(inertia_tensor([1.0, 1.0, 1.0], [2.0, 0, 0]), "J", problems)
    assert "not positive definite" in problems[0]
    problems = []
    check_inertia(inertia_tensor([293.15, 184.0, 208.02], [0.451, -4.424, 0.372]), "J", problems)
    assert problems == []


def test_every_shipped_parameter_file_is_valid():
    """All scenarios load with every file they name (what `edl validate` checks)."""
    from edl_bench.cli import _validate
    from edl_bench.scenario import SCENARIO_DIR

    names = sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml"))
    assert "drop" in names
    for n in names:
        _validate(n, 0)


def test_a_file_rewritten_in_place_is_read_again_and_each_reader_gets_its_own_copy(tmp_path):
    """The parsed-file cache (edl_core.params._read_raw) is keyed on the file's bytes: a
    rewrite of the same length within the file system's timestamp tick is still seen, and
    a caller that mutates what it read cannot change the next caller's document."""
    from edl_core.params import edited, read_yaml

    p = _write(tmp_path, "a: {value: 1.0, unit: m, source: 'E: x'}\nb: [1, 2]\n")
    first = read_yaml(p)
    first["b"].append(3)
    first["a"]["value"] = -1.0
    again = read_yaml(p)
    assert again == {"a": {"value": 1.0, "unit": "m", "source": "E: x"}, "b": [1, 2]}
    p.write_text("a: {value: 2.0, unit: m, source: 'E: x'}\nb: [1, 2]\n")  # same size
    assert read_yaml(p)["a"]["value"] == 2.0
    with edited({p: {"a": {"value": 5.0, "source": "E: edit"}}}):
        assert read_yaml(p)["a"] == {"value": 5.0, "unit": "m", "source": "E: edit"}
    assert read_yaml(p)["a"]["value"] == 2.0  # the edit changed no cached document
    p.write_text("a: [1,\n")
    with pytest.raises(ParameterError, match="not valid YAML"):
        read_yaml(p)
