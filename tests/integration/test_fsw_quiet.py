"""The flight software's quiet cycles (FlightSoftware._quiet_step: a good IMU sample right
after the last, the radar off, nothing out of order) give what the general path gives:
every output of every cycle to the last bit, and the whole core's state, through the
nominal and through odd inputs: those the quiet path declines (the cycles after them quiet
again) and those it takes as the general path does.

The reference is the same core with `quiet_path = False` (every cycle through the general
path, the code the quiet path shortens), fed the same inputs."""

from __future__ import annotations

import dataclasses
import math
import pickle
import struct
import types

import numpy as np
import pytest

from edl_bench import cores
from edl_bench.scenario import load_scenario
from edl_core.contract import Command, DiscreteSample, ImuSample, RadarOut
from fsw_node.core import FlightSoftware
from fsw_node.nav_solution import current_solution, solution


def _bits(x: float) -> bytes:
    return struct.pack("<d", x)


def same(a, b, path: str = "") -> None:
    """a and b are equal to the last bit: the same types, floats bit for bit (NaN, -0.0),
    arrays of the same dtype, shape and bytes, containers and dataclasses field by field."""
    assert type(a) is type(b), (path, type(a), type(b))
    if isinstance(a, types.MethodType):  # a trigger's condition: the same code
        assert a.__func__ is b.__func__, path
    elif dataclasses.is_dataclass(a):
        for f in dataclasses.fields(a):
            same(getattr(a, f.name), getattr(b, f.name), f"{path}.{f.name}")
    elif isinstance(a, np.ndarray):
        assert (a.dtype, a.shape) == (b.dtype, b.shape), path
        assert a.tobytes() == b.tobytes(), (path, a, b)
    elif isinstance(a, list | tuple):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            same(x, y, f"{path}[{i}]")
    elif isinstance(a, dict):
        assert list(a) == list(b), path
        for k in a:
            same(a[k], b[k], f"{path}[{k!r}]")
    elif isinstance(a, float | np.floating):
        assert _bits(float(a)) == _bits(float(b)), (path, a, b)
    elif hasattr(a, "__dict__") and not isinstance(a, type | types.FunctionType):
        same(vars(a), vars(b), path)  # a plain object: its attributes
    else:
        assert a == b, (path, a, b)


def _state(fsw: FlightSoftware) -> dict:
    """The core's state as a checkpoint holds it (its pickle), without the path switch."""
    d = pickle.loads(pickle.dumps(fsw)).__dict__
    d.pop("quiet_path", None)
    return d


def _same_state(a: FlightSoftware, b: FlightSoftware, where: str) -> None:
    """The two cores' states are equal to the last bit (every attribute, recursively; the
    triggers' conditions, bound methods, are code)."""
    same(_state(a), _state(b), where)


def _pair(spec):
    a, b = cores.make_fsw(spec, 0), cores.make_fsw(spec, 0)
    a.quiet_path, b.quiet_path = True, False
    return a, b


class _Counted:
    """Records, cycle by cycle, whether the quiet path took the cycle (wraps the core's
    _quiet_step as an instance attribute; `off()` takes the wrapper away, for pickling)."""

    def __init__(self, fsw: FlightSoftware):
        self.fsw, self.inner, self.took = fsw, fsw._quiet_step, []
        self.on()

    def _call(self, *args):
        out = self.inner(*args)
        self.took.append(out is not None)
        return out

    def on(self) -> None:
        self.fsw._quiet_step = self._call

    def off(self) -> None:
        del self.fsw._quiet_step


@pytest.fixture(scope="module")
def nominal():
    return load_scenario("nominal")


def test_the_nominal_flies_the_same_with_and_without_quiet_cycles(nominal):
    sim = cores.make_sim(nominal, 0)
    radar = cores.make_radar(nominal, 0)
    quick, ref = _pair(nominal)
    took = _Counted(quick)
    radar_on = None  # the first cycle the flight software commands the radar on
    while True:
        truth = sim.truth() if sim.radar_power else None
        imu, disc = sim.imu(), sim.discrete()
        r = radar.measure(truth) if truth is not None else radar.off(sim.cycle, sim.t)
        got, want = quick.step(imu, r, disc), ref.step(imu, r, disc)
        same(got, want, f"cycle {sim.cycle}")
        if radar_on is None and want.command.radar_power:
            radar_on = sim.cycle
        if sim.cycle % 2000 == 0:
            took.off()
            _same_state(quick, ref, f"cycle {sim.cycle}")
            took.on()
        if sim.finished:
            break
        sim.apply(want.command)
        sim.take_events()
        sim.advance()
    assert sim.finish_reason == "touchdown"
    took.off()
    _same_state(quick, ref, "touchdown")
    # every cycle but the first was quiet until the radar came on (the radar-on cycle
    # itself too: the command turns it on), and none after
    assert radar_on is not None and radar_on > 16000
    assert not took.took[0] and all(took.took[1 : radar_on + 1])
    assert not any(took.took[radar_on + 1 :])


def _imu(m: ImuSample, **kw) -> ImuSample:
    return dataclasses.replace(m, **kw)


def _radar(r: RadarOut, **kw) -> RadarOut:
    return dataclasses.replace(r, **kw)


def _disc(d: DiscreteSample, **kw) -> DiscreteSample:
    return dataclasses.replace(d, **kw)


# cycle -> what is done to the inputs of that cycle: a case the quiet path declines (the
# cycle after it quiet again), or one of _QUIET_TOO; "skip" flies no cycle at all (a gap
# the next sees)
_PERTURB = {
    20: ("imu nan", lambda i, r, d: (_imu(i, delta_v=np.array([math.nan, 0.0, 0.0])), r, d)),
    30: ("imu missing", lambda i, r, d: (None, r, d)),
    40: ("imu invalid", lambda i, r, d: (_imu(i, valid=False), r, d)),
    50: ("skip", None),
    60: ("imu float32", lambda i, r, d: (_imu(i, delta_v=i.delta_v.astype(np.float32)), r, d)),
    70: ("imu interval long", lambda i, r, d: (_imu(i, dt=0.3), r, d)),
    80: ("imu over range", lambda i, r, d: (_imu(i, delta_v=i.delta_v + 1e3), r, d)),
    90: ("imu stale", lambda i, r, d: (_imu(i, cycle=i.cycle - 1), r, d)),
    100: ("radar stale", lambda i, r, d: (i, _radar(r, cycle=r.cycle - 1), d)),
    110: ("radar missing", lambda i, r, d: (i, None, d)),
    120: ("radar flagged valid", lambda i, r, d: (i, _radar(r, altitude_valid=True), d)),
    130: ("radar velocity valid", lambda i, r, d: (i, _radar(r, velocity_valid=True), d)),
    140: ("discrete stale", lambda i, r, d: (i, r, _disc(d, cycle=d.cycle - 1))),
    150: ("discrete not booleans", lambda i, r, d: (i, r, _disc(d, leg_contact=[1, 0, 0]))),
    160: ("discrete missing", lambda i, r, d: (i, r, None)),
    170: ("legs closed", lambda i, r, d: (i, r, _disc(d, leg_contact=[True, False, True]))),
    180: ("imu time nan", lambda i, r, d: (_imu(i, t=math.nan), r, d)),
}
# odd inputs a quiet cycle takes as the general path does: no radar output with the radar
# off, no discrete sample, a leg switch closed before the legs are deployed (no fault)
_QUIET_TOO = (110, 160, 170)


def test_cycles_that_are_not_quiet_run_the_general_path(nominal):
    """Through 200 cruise cycles with one odd input every ten: each odd cycle the quiet
    path declines goes the general path (its faults reported), the others (_QUIET_TOO)
    are quiet, and the two cores stay equal to the last bit."""
    sim = cores.make_sim(nominal, 0)
    radar = cores.make_radar(nominal, 0)
    quick, ref = _pair(nominal)
    took = _Counted(quick)
    done: dict[int, bool] = {}
    events: list[str] = []
    while sim.cycle < 200:
        k = sim.cycle
        imu, r, disc = sim.imu(), radar.off(sim.cycle, sim.t), sim.discrete()
        case = _PERTURB.get(k)
        cmd = Command(k, sim.t)  # a skipped cycle: no command from the flight software
        if case is None or case[1] is not None:
            if case is not None:
                imu, r, disc = case[1](imu, r, disc)
            n = len(took.took)
            got, want = quick.step(imu, r, disc), ref.step(imu, r, disc)
            same(got, want, f"cycle {k} ({case[0] if case else 'plain'})")
            done[k] = len(took.took) > n and took.took[-1]
            events += [e.name for e in want.events]
            cmd = want.command
        sim.apply(cmd)
        sim.take_events()
        sim.advance()
    took.off()
    _same_state(quick, ref, "cycle 200")
    odd = [k for k, c in _PERTURB.items() if c[1] is not None and k not in _QUIET_TOO]
    assert not any(done[k] for k in odd), [k for k in odd if done[k]]
    assert all(done[k] for k in _QUIET_TOO), [k for k in _QUIET_TOO if not done[k]]
    # the cycle after each odd one is quiet again (after a skip too); a stale IMU sample
    # (of cycle 89 at 90) makes its cycle 89's, so 90 is a gap the next cycle reports
    again = [k + (2 if k == 90 else 1) for k in odd]
    assert all(done[k] for k in again), [k for k in again if not done[k]]
    for fault in ("imu_nan", "imu_missing", "imu_invalid", "imu_gap", "imu_dt", "imu_range",
                  "imu_stale", "radar_stale", "discrete_stale", "discrete"):  # fmt: skip
        assert f"fault_{fault}" in events, fault


def test_the_current_solution_is_the_state_and_its_solution(nominal):
    """nav_solution.current_solution (from the outputs the cycle left, with or without
    the quiet path's buffer) equals solution(nav, nav.state(cycle, True), upd)."""
    fsw = cores.make_fsw(nominal, 0)
    sim = cores.make_sim(nominal, 0)
    radar = cores.make_radar(nominal, 0)
    fsw.quiet_path = False
    for _ in range(5):
        fsw.step(sim.imu(), radar.off(sim.cycle, sim.t), sim.discrete())
        sim.advance()
    nav, upd = fsw.nav, fsw.radar_update
    nav.cycle_outputs()
    want = solution(nav, nav.state(7, outputs_current=True), upd)
    got = current_solution(nav, 7, upd)
    same(got, want)
    owned = (nav.r, nav.v, nav.q, nav.w_body, nav.f_body, nav._out, nav.P)
    for f in dataclasses.fields(got):
        x = getattr(got, f.name)
        if isinstance(x, np.ndarray):
            assert not any(np.shares_memory(x, o) for o in owned), f.name
