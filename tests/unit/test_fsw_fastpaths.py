"""The flight software's per-cycle shortcuts give what the general code gives: the
a-priori speed of sound as np.interp, the navigation state as its dataclass constructor,
the IMU check's float64 path as its general path (for good samples and for each kind of
bad one)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from edl_bench import cores
from edl_bench.scenario import load_scenario
from edl_core.contract import ImuSample
from fsw_node.faults import check_imu
from fsw_node.nav_state import NavState


@pytest.fixture(scope="module")
def fsw():
    return cores.make_fsw(load_scenario("nominal"), 0)


def test_speed_of_sound_equals_np_interp(fsw):
    s = fsw.sound
    rng = np.random.default_rng(2)
    lo, hi = float(s.h[0]), float(s.h[-1])
    hs = list(rng.uniform(lo - 1e4, hi + 1e4, 20000)) + list(s.h) + [lo, hi, -math.inf, math.inf]
    hs += [float(np.nextafter(x, d)) for x in s.h for d in (-math.inf, math.inf)]
    for h in hs:
        assert s(h) == float(np.interp(h, s.h, s.a)), h
    assert math.isnan(s(math.nan))


def _same_fields(got, want, owned=()) -> None:
    """`got` (filled without its constructor) has `want`'s fields, in their order, with
    equal values of the same types (NaN for NaN); no array of it shares memory with
    `owned`."""
    assert [f.name for f in dataclasses.fields(got)] == list(vars(got))
    for f in dataclasses.fields(want):
        a, b = getattr(got, f.name), getattr(want, f.name)
        assert type(a) is type(b), f.name
        if isinstance(b, np.ndarray):
            assert a.tolist() == b.tolist()
            assert not any(np.shares_memory(a, x) for x in owned), f.name
        elif isinstance(b, float) and math.isnan(b):
            assert math.isnan(a)
        else:
            assert a == b, f.name


def test_navigation_state_equals_the_constructors(fsw):
    nav = fsw.nav
    got = nav.state(7)
    o = np.zeros(9)
    from fsw_node.kernels import state_outputs

    state_outputs(nav.q, nav.r, nav.v, nav.P, nav.p.omega, o)
    want = NavState(
        t=nav.t,
        r_mci=nav.r.copy(),
        v_mci=nav.v.copy(),
        q_body_mci=nav.q.copy(),
        w_body=nav.w_body.copy(),
        f_body=nav.f_body.copy(),
        altitude=float(o[8]) - nav.p.ground_radius,
        v_enu=o[0:3].copy(),
        up_body=o[3:6].copy(),
        mass=nav.mass,
        valid=True,
        cycle=7,
        altitude_sigma=math.sqrt(max(float(o[6]), 0.0)),
        velocity_sigma=math.sqrt(max(float(o[7]), 0.0)),
        radar_age=math.inf if nav.t_radar is None else nav.t - nav.t_radar,
    )
    owned = (nav.r, nav.v, nav.q, nav.w_body, nav.f_body, nav._out)
    _same_fields(got, want, owned)  # the arrays copies, not the navigator's own


def test_navigation_solution_equals_the_constructors(fsw):
    from edl_core.contract import NavSolution
    from edl_core.names import Frame
    from fsw_node.nav_solution import solution

    nav = fsw.nav
    state = nav.state(7)
    upd = fsw.radar_update
    got = solution(nav, state, upd)
    want = NavSolution(
        cycle=int(state.cycle),
        t=float(state.t),
        valid=bool(state.valid),
        child_frame_id=Frame.NAV_BODY,
        position=state.r_mci,
        velocity=state.v_mci,
        orientation=state.q_body_mci,
        angular_velocity=state.w_body,
        specific_force=state.f_body,
        covariance=nav.P.reshape(81).copy(),
        velocity_enu=state.v_enu,
        altitude=float(state.altitude),
        altitude_sigma=float(state.altitude_sigma),
        velocity_sigma=float(state.velocity_sigma),
        radar_age=float(state.radar_age),
        radar_altitude_accepted=upd.altitude_accepted,
        radar_altitude_rejected=upd.altitude_rejected,
        radar_velocity_accepted=upd.velocity_accepted,
        radar_velocity_rejected=upd.velocity_rejected,
        radar_reopened=upd.reopened,
        mass=float(state.mass),
    )
    _same_fields(got, want)
    assert not np.shares_memory(got.covariance, nav.P)  # a copy of this cycle's


@pytest.mark.parametrize(
    "dv,dth",
    [
        ([0.1, -0.2, 0.3], [1e-4, 2e-4, -3e-4]),  # good
        ([0.1, math.nan, 0.3], [1e-4, 2e-4, -3e-4]),  # a NaN
        ([0.1, -0.2, 0.3], [1e-4, math.inf, -3e-4]),  # an infinity
        ([0.1, -0.2], [1e-4, 2e-4, -3e-4]),  # not a 3-vector
        ([500.0, 0.0, 0.0], [0.0, 0.0, 0.0]),  # implausible specific force
    ],
)
def test_imu_check_float64_path_equals_the_general_one(dv, dth):
    args = (3, 2, 0.05, 300.0, 5.0, 2)
    as_arrays = ImuSample(3, 0.15, 0.05, np.array(dv), np.array(dth))
    as_lists = ImuSample(3, 0.15, 0.05, list(dv), list(dth))  # the general path
    a, fa = check_imu(as_arrays, *args)
    b, fb = check_imu(as_lists, *args)
    assert fa == fb
    assert (a is None) == (b is None)


def test_cycle_inputs_and_radar_update_are_their_constructors(fsw):
    """The sequencer's inputs and the no-radar update the core builds without the
    constructors carry exactly their dataclasses' fields, in order; each update is a
    fresh object."""
    from fsw_node.navigation import RadarUpdate
    from fsw_node.navigation import no_update as _no_update
    from fsw_node.sequencer import SeqInputs

    a, b = _no_update(), _no_update()
    assert vars(a) == vars(RadarUpdate()) and a is not b
    a.detail += "x"
    assert b.detail == ""
    sim = cores.make_sim(load_scenario("nominal"), 0)
    radar = cores.make_radar(load_scenario("nominal"), 0)
    fsw.step(sim.imu(), radar.off(sim.cycle, sim.t), sim.discrete())
    inp = fsw.seq.inp
    assert list(vars(inp)) == [f.name for f in dataclasses.fields(SeqInputs)]


@pytest.mark.parametrize(
    "dv,dth,dt,cycle",
    [
        ([0.1, -0.2, 0.3], [1e-4, 2e-4, -3e-4], 0.05, 3),  # accepted
        (np.array([0.1, -0.2, 0.3]), np.array([1e-4, 2e-4, -3e-4]), 0.05, 3),  # the fast path
        ([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], 0.0, 0),  # the sample before the first interval
        ([0.1, math.nan, 0.3], [1e-4, 2e-4, -3e-4], 0.05, 3),  # rejected: NaN
        ([500.0, 0.0, 0.0], [0.0, 0.0, 0.0], 0.05, 3),  # rejected: out of range
        ([0.1, -0.2, 0.3], [1e-4, 2e-4, -3e-4], 1.0, 3),  # rejected: interval too long
    ],
)
def test_the_checks_specific_force_is_the_sensed_acceleration(dv, dth, dt, cycle):
    """check_imu_force gives check_imu's verdict and, for an accepted sample with an
    interval, |dv| / dt as the flight software formed it before (norm(dv) / dt), else NaN."""
    from edl_core.rotation import norm
    from fsw_node.faults import check_imu_force

    args = (cycle, None if cycle == 0 else cycle - 1, 0.05, 300.0, 5.0, cycle - 1)
    imu = ImuSample(cycle, 0.05 * cycle, dt, dv, dth)
    got, faults, f = check_imu_force(imu, *args)
    want, want_faults = check_imu(imu, *args)
    assert (got is want) and faults == want_faults
    if got is not None and got.dt > 0.0:
        assert f == norm(np.asarray(got.delta_v, float)) / got.dt
    else:
        assert math.isnan(f)


def test_a_step_takes_its_cycle_from_the_first_input_with_a_finite_time():
    from edl_core.contract import DiscreteSample

    f = cores.make_fsw(load_scenario("nominal"), 0)
    bad = ImuSample(0, math.nan, 0.0, np.zeros(3), np.zeros(3))
    disc = DiscreteSample(0, 0.0, [False, False, False], False, True, False)
    f.step(bad, None, disc)
    assert (f.cycle, f.t) == (0, 0.0)  # from the discretes: the IMU's time is NaN
    f2 = cores.make_fsw(load_scenario("nominal"), 0)
    f2.step(ImuSample(0, math.nan, 0.0, np.zeros(3), np.zeros(3)), None, None)
    assert f2.cycle == 0 and math.isnan(f2.t)  # none finite: the first input's
    with pytest.raises(ValueError, match="at least one input"):
        f2.step(None, None, None)
