"""Parameter files: YAML with a unit and a source tag on every physical number.

A physical quantity is written as a mapping::

    stiffness: {value: 60000.0, unit: N/m, source: "S: Queen et al. 2008, sec. IV"}

and a table as::

    drag_vs_mach:
      columns: [mach, multiplier]
      units: ["-", "-"]
      source: "F: ..."
      rows: [[0.25, 1.0], [0.7, 0.98]]

The source tag starts with ``S:`` (seed paper), ``F:`` (found in a named public source)
or ``E:`` (engineering estimate, to be replaced when better data exists). The unit is
checked against the schema's and the value converted to SI at load (`SI_FACTORS`): a
file says ``{value: 2.5, unit: deg}`` and the model gets 0.0436 rad.

Each core declares a schema (nested dicts of :class:`Qty`, :class:`Table`, :class:`Opt`)
and calls :func:`load`; every problem is reported at once, each naming the file, the
dotted key and the reason, and nothing runs on a file that fails. A run may edit parameters
by name without copying files (`edited`). This module is a leaf: it imports nothing of the
project, so every core may use it.
"""

from __future__ import annotations

import copy
import hashlib
import math
import pickle
import re
from collections.abc import Mapping
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

SOURCE_TAGS = ("S:", "F:", "E:")

# Unit definitions (exact by definition, not physical parameters).
STANDARD_GRAVITY = 9.80665  # [m/s^2] one g (CGPM 1901)
_DEG = math.pi / 180.0
_HOUR = 3600.0
# Units a file may give and the factor to the SI unit the models use. Values are converted
# once, at load: every number a model sees is SI (angles in rad). Units not listed are SI
# already. Temperatures in degC (and degC/m lapse rates) are kept as written: the NASA Glenn
# Mars model is published in that form, with its own Celsius offset as a parameter.
SI_FACTORS = {
    "deg": _DEG,
    "deg/s": _DEG,
    "deg/h": _DEG / _HOUR,
    "deg/sqrt(h)": _DEG / math.sqrt(_HOUR),
    "arcsec": _DEG / _HOUR,
    "ppm": 1e-6,
    "g": STANDARD_GRAVITY,
    "ug": 1e-6 * STANDARD_GRAVITY,
    "ug/sqrt(Hz)": 1e-6 * STANDARD_GRAVITY,
    "kPa": 1e3,
    "kJ/(kg*K)": 1e3,
    "km": 1e3,
}


def to_si(unit: str) -> float:
    """Factor from a file's unit to SI (1 for SI units and dimensionless numbers)."""
    return SI_FACTORS.get(unit, 1.0)


class ParameterError(ValueError):
    """A parameter file is wrong; the message names the file, the key and the reason."""

    def __init__(self, path: str | Path, problems: list[str]):
        self.path = str(path)
        self.problems = list(problems)
        lines = "\n".join(f"  - {p}" for p in self.problems)
        super().__init__(f"invalid parameter file {self.path}:\n{lines}")


@dataclass(frozen=True)
class Qty:
    """A physical scalar (or fixed-length vector) with a unit and bounds."""

    unit: str
    min: float | None = None
    max: float | None = None
    min_exclusive: bool = False
    shape: tuple[int, ...] = ()
    optional: bool = False
    default: Any = None


@dataclass(frozen=True)
class Table:
    """A table of rows; `increasing` names the column that must be strictly increasing."""

    columns: tuple[str, ...]
    units: tuple[str, ...]
    increasing: str | None = None
    min_rows: int = 2
    optional: bool = False
    positive: tuple[str, ...] = ()


@dataclass(frozen=True)
class Opt:
    """A non-physical option (a name, a flag, a count, a path)."""

    type: type | tuple[type, ...]
    choices: tuple[Any, ...] | None = None
    min: float | None = None
    optional: bool = False
    default: Any = None


@dataclass(frozen=True)
class ListOf:
    """A list whose items all follow one sub-schema (a dict schema)."""

    item: Mapping[str, Any]
    min_len: int = 0
    optional: bool = False


@dataclass
class TableData:
    columns: tuple[str, ...]
    rows: np.ndarray
    source: str
    units: tuple[str, ...] = field(default_factory=tuple)

    def col(self, name: str) -> np.ndarray:
        return np.ascontiguousarray(self.rows[:, self.columns.index(name)])


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _check_source(src: Any, key: str, problems: list[str]) -> str:
    if not isinstance(src, str) or not src.strip().startswith(SOURCE_TAGS):
        problems.append(
            f"{key}: source tag must be a string starting with S:, F: or E: (got {src!r})"
        )
        return ""
    return src.strip()


def _qty(spec: Qty, node: Any, key: str, problems: list[str]) -> Any:
    if not isinstance(node, Mapping):
        problems.append(f"{key}: expected a mapping {{value, unit, source}}, got {node!r}")
        return None
    extra = set(node) - {"value", "unit", "source"}
    if extra:
        problems.append(f"{key}: unknown field(s) {sorted(extra)} (allowed: value, unit, source)")
    for req in ("value", "unit", "source"):
        if req not in node:
            problems.append(f"{key}: missing '{req}'")
    if any(r not in node for r in ("value", "unit", "source")):
        return None
    _check_source(node["source"], key, problems)
    if node["unit"] != spec.unit:
        problems.append(f"{key}: unit must be '{spec.unit}', got '{node['unit']}'")
    val = node["value"]
    if spec.shape:
        arr = np.asarray(val, dtype=object)
        if arr.shape != spec.shape or not all(_is_number(v) for v in arr.ravel()):
            problems.append(f"{key}: value must be {spec.shape} numbers, got {val!r}")
            return None
        out = np.asarray(val, dtype=float)
        vals = list(out.ravel())
    else:
        if not _is_number(val):
            problems.append(f"{key}: value must be a number, got {val!r} ({type(val).__name__})")
            return None
        out = float(val)
        vals = [out]
    for v in vals:
        if not math.isfinite(v):
            problems.append(f"{key}: value must be finite, got {v!r}")
            return None
        if spec.min is not None:
            bad = v <= spec.min if spec.min_exclusive else v < spec.min
            if bad:
                op = ">" if spec.min_exclusive else ">="
                problems.append(f"{key}: must be {op} {spec.min} {spec.unit}, got {v}")
                return None
        if spec.max is not None and v > spec.max:
            problems.append(f"{key}: must be <= {spec.max} {spec.unit}, got {v}")
            return None
    return out * to_si(spec.unit)


def _table(spec: Table, node: Any, key: str, problems: list[str]) -> TableData | None:
    if not isinstance(node, Mapping):
        problems.append(f"{key}: expected a table mapping {{columns, units, source, rows}}")
        return None
    extra = set(node) - {"columns", "units", "source", "rows"}
    if extra:
        problems.append(f"{key}: unknown field(s) {sorted(extra)}")
    missing = [r for r in ("columns", "units", "source", "rows") if r not in node]
    if missing:
        problems.append(f"{key}: missing {missing}")
        return None
    src = _check_source(node["source"], key, problems)
    if tuple(node["columns"]) != spec.columns:
        problems.append(f"{key}: columns must be {list(spec.columns)}, got {node['columns']}")
        return None
    if tuple(node["units"]) != spec.units:
        problems.append(f"{key}: units must be {list(spec.units)}, got {node['units']}")
    rows = node["rows"]
    ok = isinstance(rows, list) and all(
        isinstance(r, list) and len(r) == len(spec.columns) and all(_is_number(v) for v in r)
        for r in rows
    )
    if not ok:
        problems.append(f"{key}: rows must be lists of {len(spec.columns)} numbers each")
        return None
    arr = np.asarray(rows, dtype=float).reshape(-1, len(spec.columns))
    if len(arr) < spec.min_rows:
        problems.append(f"{key}: needs at least {spec.min_rows} rows, got {len(arr)}")
        return None
    if not np.all(np.isfinite(arr)):
        problems.append(f"{key}: rows contain a non-finite number")
        return None
    if spec.increasing is not None:
        c = arr[:, spec.columns.index(spec.increasing)]
        bad = np.nonzero(np.diff(c) <= 0)[0]
        if len(bad):
            i = int(bad[0])
            problems.append(
                f"{key}: column '{spec.increasing}' must be strictly increasing; "
                f"row {i + 1} ({c[i + 1]}) does not exceed row {i} ({c[i]})"
            )
            return None
    for name in spec.positive:
        c = arr[:, spec.columns.index(name)]
        if np.any(c <= 0):
            problems.append(f"{key}: column '{name}' must be > 0 everywhere")
            return None
    factors = np.array([to_si(u) for u in spec.units])
    return TableData(spec.columns, arr * factors, src, spec.units)


def _opt(spec: Opt, node: Any, key: str, problems: list[str]) -> Any:
    types = spec.type if isinstance(spec.type, tuple) else (spec.type,)
    if bool not in types and isinstance(node, bool):
        problems.append(f"{key}: expected {'/'.join(t.__name__ for t in types)}, got a boolean")
        return None
    if float in types and isinstance(node, int) and not isinstance(node, bool):
        node = float(node)
    if not isinstance(node, types):
        names = "/".join(t.__name__ for t in types)
        problems.append(f"{key}: expected {names}, got {node!r} ({type(node).__name__})")
        return None
    if spec.choices is not None and node not in spec.choices:
        problems.append(f"{key}: must be one of {list(spec.choices)}, got {node!r}")
        return None
    if spec.min is not None and _is_number(node) and node < spec.min:
        problems.append(f"{key}: must be >= {spec.min}, got {node}")
        return None
    return node


def validate(schema: Mapping[str, Any], node: Any, key: str, problems: list[str]) -> Any:
    """Validate `node` against a dict schema; returns plain data (floats, arrays, TableData)."""
    if not isinstance(node, Mapping):
        problems.append(f"{key or '<top>'}: expected a mapping, got {type(node).__name__}")
        return None
    out: dict[str, Any] = {}
    for name in node:
        if name not in schema:
            where = f"{key}.{name}" if key else str(name)
            problems.append(f"{where}: unknown key (allowed here: {sorted(schema)})")
    for name, spec in schema.items():
        where = f"{key}.{name}" if key else name
        if name not in node:
            if getattr(spec, "optional", False):
                out[name] = getattr(spec, "default", None)
            elif isinstance(spec, Mapping) and spec.get("__optional__", False):
                out[name] = None
            else:
                problems.append(f"{where}: missing")
            continue
        sub = node[name]
        if isinstance(spec, Qty):
            out[name] = _qty(spec, sub, where, problems)
        elif isinstance(spec, Table):
            out[name] = _table(spec, sub, where, problems)
        elif isinstance(spec, Opt):
            out[name] = _opt(spec, sub, where, problems)
        elif isinstance(spec, ListOf):
            if not isinstance(sub, list) or len(sub) < spec.min_len:
                problems.append(f"{where}: expected a list of at least {spec.min_len} items")
                continue
            out[name] = [
                validate(spec.item, it, f"{where}[{i}]", problems) for i, it in enumerate(sub)
            ]
        elif isinstance(spec, Mapping):
            inner = {k: v for k, v in spec.items() if k != "__optional__"}
            out[name] = validate(inner, sub, where, problems)
        else:  # pragma: no cover - schema bug
            raise TypeError(f"bad schema entry at {where}: {spec!r}")
    return out


# libyaml's parser when PyYAML has it (the same documents, about 7x faster on the large wind
# tables that every case of a study or a Monte Carlo reads), else the pure-Python one.
_SafeBase = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _Loader(_SafeBase):
    """SafeLoader that reads 1e3 and 4.28e13 as floats (YAML 1.2), not strings."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                |[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                |[-+]?\.(?:inf|Inf|INF)
                |\.(?:nan|NaN|NAN))$""",
        re.X,
    ),
    list("-+0123456789."),
)


# Edits in force (see `edited`): resolved file path -> {dotted key: replacement node}.
_EDITS: ContextVar[Mapping[Path, Mapping[str, Any]] | None] = ContextVar(
    "edl_param_edits", default=None
)


# Parsed files by the digest of their bytes, pickled: a study's or a Monte Carlo's cases
# read the same files again and again (about 0.3 s of parsing a case), and the bytes, not a
# timestamp, say whether a file is the one parsed before. Each caller gets its own copy.
_PARSED: dict[bytes, bytes] = {}
_PARSED_MAX = 256  # documents kept (the whole config/ tree is about 60)


def _read_raw(p: Path) -> Any:
    if not p.is_file():
        raise ParameterError(p, ["file not found"])
    data = p.read_bytes()
    key = hashlib.blake2b(data, digest_size=20).digest()
    blob = _PARSED.get(key)
    if blob is None:
        try:
            doc = yaml.load(data, Loader=_Loader)  # noqa: S506 - a SafeLoader subclass
        except yaml.YAMLError as exc:
            raise ParameterError(p, [f"not valid YAML: {exc}"]) from exc
        if len(_PARSED) >= _PARSED_MAX:
            _PARSED.clear()
        _PARSED[key] = blob = pickle.dumps(doc, protocol=pickle.HIGHEST_PROTOCOL)
    return pickle.loads(blob)  # noqa: S301 - our own pickle of a document parsed here


def read_yaml(path: str | Path) -> Any:
    """A parameter file's YAML, with the edits in force for it applied (see `edited`)."""
    p = Path(path)
    raw = _read_raw(p)
    edits = (_EDITS.get() or {}).get(p.resolve())
    return _edit_in_place(raw, edits, p) if edits else raw  # raw is this call's own copy


def apply_edits(raw: Any, edits: Mapping[str, Any], path: str | Path) -> Any:
    """`raw` with each dotted key replaced: a physical quantity's mapping is merged (the
    edit gives `value` and `source`, and may give `unit`), anything else is replaced. The
    key must exist in the file: an edit never adds a parameter the model does not read."""
    return _edit_in_place(copy.deepcopy(raw), edits, path)


def _edit_in_place(out: Any, edits: Mapping[str, Any], path: str | Path) -> Any:
    problems = []
    for dotted, node in edits.items():
        keys = str(dotted).split(".")
        parent = out
        for k in keys[:-1]:
            parent = parent.get(k) if isinstance(parent, Mapping) else None
        last = keys[-1]
        if not isinstance(parent, dict) or last not in parent:
            problems.append(f"{dotted}: edit of a key that the file does not have")
            continue
        old = parent[last]
        if isinstance(old, Mapping) and "value" in old and isinstance(node, Mapping):
            missing = [k for k in ("value", "source") if k not in node]
            if missing:
                problems.append(f"{dotted}: an edit of a quantity needs {missing}")
                continue
            parent[last] = {**old, **node}
        else:
            parent[last] = copy.deepcopy(node)
    if problems:
        raise ParameterError(path, problems)
    return out


@contextmanager
def edited(edits: Mapping[str | Path, Mapping[str, Any]] | None):
    """Within the block, files load with these edits (file path -> {dotted key: node}).

    This is how a study case or a Monte Carlo case changes parameters without copies of
    the files: the rig resolves them, every node applies them the same way while it
    builds its core, and the applied edits are recorded with the run."""
    resolved = {Path(k).resolve(): dict(v) for k, v in (edits or {}).items()}
    for path in resolved:
        if not path.is_file():
            raise ParameterError(path, ["edited file not found"])
    token = _EDITS.set(resolved)
    try:
        yield
    finally:
        _EDITS.reset(token)


def load(path: str | Path, schema: Mapping[str, Any], check=None) -> dict[str, Any]:
    """Load and validate a parameter file.

    `check`, if given, is called as ``check(data, problems)`` for cross-field rules
    (for example inertia triangle inequalities) after the per-field checks pass.
    """
    raw = read_yaml(path)
    problems: list[str] = []
    data = validate(schema, raw, "", problems)
    if not problems and check is not None:
        check(data, problems)
    if problems:
        raise ParameterError(path, problems)
    return data


def check_inertia(inertia: np.ndarray, key: str, problems: list[str]) -> None:
    """A physical inertia tensor: symmetric positive definite, principal moments obey
    the triangle inequality (I1 + I2 >= I3)."""
    J = np.asarray(inertia, dtype=float)
    if J.shape != (3, 3):
        problems.append(f"{key}: inertia must be 3x3")
        return
    eig = np.linalg.eigvalsh(J)
    if eig[0] <= 0:
        problems.append(f"{key}: inertia tensor is not positive definite (eigenvalues {eig})")
        return
    if eig[0] + eig[1] < eig[2] * (1 - 1e-9):
        problems.append(
            f"{key}: principal moments {eig} violate the triangle inequality I1 + I2 >= I3"
        )


def inertia_tensor(moments: np.ndarray, products: np.ndarray) -> np.ndarray:
    """Build the tensor from (Ixx, Iyy, Izz) and the products (Ixy, Ixz, Iyz).

    Products follow the positive convention Ixy = integral of x*y dm, so the tensor's
    off-diagonal entries are their negatives.
    """
    ixx, iyy, izz = moments
    ixy, ixz, iyz = products
    return np.array([[ixx, -ixy, -ixz], [-ixy, iyy, -iyz], [-ixz, -iyz, izz]], dtype=float)
