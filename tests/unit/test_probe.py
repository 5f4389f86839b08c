"""The truth's cheap probe (sim_node.dynamics.probe: the carrier's Mach number and height,
which the scripted commander reads every cycle) against the full snapshot: over the whole
scripted EDL, E-10 min to touchdown (coast, entry, the parachute with its lines, the
powered descent on the lander alone), calm and in the 2 km shear profile, the Mach
number equals truth()'s to the last bit and the height equals the norm the snapshot's
position gives to round-off. Reading it moves nothing: the run flown with a probe every
cycle and the run flown reading it only when asked give the same state."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from _fma_premise import BLAS_FMA, bitwise

from edl_bench import cores
from edl_bench.scenario import load_scenario
from edl_core.contract import Command
from edl_core.rotation import norm

# agl: the snapshot sums |r|^2 in its own order (np.einsum), the probe with fused
# multiply-adds (numpy's dot product where its BLAS fuses: _fma_premise): they may differ
# by a rounding of |r| ~ 3.4e6 m, 4.7e-10 m per ulp.
AGL_TOL = 2e-9  # [m]


def _scripted(winds: str):
    spec = load_scenario("scripted")
    files = dict(spec.truth.files)
    files["winds"] = files["winds"].parent / f"{winds}.yaml"
    return dataclasses.replace(spec, truth=dataclasses.replace(spec.truth, files=files))


@pytest.mark.parametrize("winds", ["calm", "shear_2km"])
def test_probe_equals_the_snapshot_over_the_whole_edl(winds):
    spec = _scripted(winds)
    sim = cores.make_sim(spec, 0)
    script = cores.make_commander(spec, sim)
    seen, wind_seen = set(), 0.0
    while not sim.finished:
        mach, agl = sim.probe()
        if sim.cycle % 7 == 0:
            tr = sim.truth()
            i = sim.train.carrier_of("lander")
            b = tr.bodies[i]
            assert mach == b.mach, (sim.cycle, mach, b.mach)
            o = int(sim.model.b_off[i])
            h = norm(sim.y[o : o + 3]) - sim.env.ground_radius
            if BLAS_FMA:  # the probe's |r| is the fused dot product numpy's BLAS forms here
                assert agl == h
            assert math.isclose(agl, h, abs_tol=AGL_TOL), sim.cycle
            assert math.isclose(agl, b.altitude_agl, abs_tol=AGL_TOL), sim.cycle
            seen.add(len(sim.train.bodies))
            wind_seen = max(wind_seen, float(np.linalg.norm(tr.wind_enu)))
            assert mach == sim.probe()[0]  # the snapshot moved nothing the probe reads
        sim.apply(script.command_at(sim.cycle, sim.t, mach, agl))
        sim.advance()
    assert {1, 4}.issubset(seen)  # the capsule alone and the train on its lines
    assert (wind_seen > 1.0) == (winds != "calm")  # [m/s] the shear was flown through


def test_probing_moves_nothing():
    spec = load_scenario("scripted")
    a, b = cores.make_sim(spec, 0), cores.make_sim(spec, 0)
    sa, sb = cores.make_commander(spec, a), cores.make_commander(spec, b)
    for _ in range(400):
        m, h = a.probe()
        for _ in range(3):
            a.probe()
        a.apply(sa.command_at(a.cycle, a.t, m, h))
        a.advance()
        m, h = b.probe()
        b.apply(sb.command_at(b.cycle, b.t, m, h))
        b.advance()
    assert np.array_equal(a.y, b.y) and np.array_equal(a.diag_b, b.diag_b)


def test_snapshot_objects_are_their_constructors():
    """The snapshot fills its BodyTruth and LineTruth objects without the constructors:
    each equals the object the constructor builds from the same values, fields in order
    and of the same types."""
    from edl_core.contract import BodyTruth, LineTruth

    spec = load_scenario("drop")
    sim = cores.make_sim(spec, 0)
    for _ in range(30):
        sim.advance()
    tr = sim.truth()
    assert tr.lines and len(tr.bodies) > 1
    for obj, cls in [(b, BodyTruth) for b in tr.bodies] + [(ln, LineTruth) for ln in tr.lines]:
        fields = [f.name for f in dataclasses.fields(cls)]
        assert list(vars(obj)) == fields
        twin = cls(**{k: getattr(obj, k) for k in fields})
        for k in fields:
            a, b = getattr(obj, k), getattr(twin, k)
            assert type(a) is type(b), (cls.__name__, k)
            if isinstance(a, np.ndarray):
                assert a.tolist() == b.tolist()
            else:
                assert a == b or (a != a and b != b), (cls.__name__, k)


def _numpy_enu(sim):
    """The snapshot's ENU arrays as the numpy form computed them (before the kernel)."""
    from edl_core.frames import mci_to_fixed
    from edl_core.rotation import quat_from_dcm
    from sim_node import dynamics as dyn

    env, y, diag_b = sim.env, sim.y, sim.diag_b
    M = env.enu_axes @ mci_to_fixed(env.planet, sim.t)
    a = quat_from_dcm(M)
    rows = np.empty((len(sim.train.bodies), 13))
    for i, b in enumerate(sim.train.bodies):
        o = int(sim.model.b_off[i])
        rows[i, 0:6] = y[o : o + 6]
        rows[i, 6:13] = y[o + 6 : o + 13] if b.rigid else [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
        if diag_b[i, dyn.DB_SOLVED] == 1.0:
            rows[i, 0:6] = diag_b[i, dyn.DB_PX : dyn.DB_PX + 6]
    R, V, Q = rows[:, 0:3], rows[:, 3:6], rows[:, 6:10]
    om = env.planet.rotation_rate
    Vrel = V.copy()
    Vrel[:, 0] += om * R[:, 1]
    Vrel[:, 1] -= om * R[:, 0]
    ax, ay, az, aw = a
    bx, by, bz, bw = Q[:, 0], Q[:, 1], Q[:, 2], Q[:, 3]
    Qe = np.empty((len(Q), 4))
    Qe[:, 0] = aw * bx + bw * ax + ay * bz - az * by
    Qe[:, 1] = aw * by + bw * ay + az * bx - ax * bz
    Qe[:, 2] = aw * bz + bw * az + ax * by - ay * bx
    Qe[:, 3] = aw * bw - ax * bx - ay * by - az * bz
    Qe /= np.linalg.norm(Qe, axis=1)[:, None]
    agl = np.sqrt(np.einsum("ij,ij->i", R, R)) - env.ground_radius
    return R @ M.T - env.origin_enu, Vrel @ M.T, Qe, agl


@bitwise
def test_snapshot_enu_state_equals_the_numpy_form():
    """The compiled ENU state of every body (position, ground-relative velocity, attitude,
    height) equals the numpy form to the last bit, through the capsule alone (one body:
    numpy's matrix-vector path) and the train (2-5 bodies: its matrix-matrix path),
    including the massless junction's solved point."""
    spec = load_scenario("scripted")
    sim = cores.make_sim(spec, 0)
    script = cores.make_commander(spec, sim)
    sizes = set()
    while not sim.finished:
        if sim.cycle % 11 == 0:
            tr = sim.truth()  # leaves diag_b at this state
            P, V, Q, agl = _numpy_enu(sim)
            for i, b in enumerate(tr.bodies):
                assert b.position_enu.tolist() == P[i].tolist(), (sim.cycle, i)
                assert b.velocity_enu.tolist() == V[i].tolist(), (sim.cycle, i)
                assert b.orientation_enu.tolist() == Q[i].tolist(), (sim.cycle, i)
                assert b.altitude_agl == agl[i], (sim.cycle, i)
            sizes.add(len(tr.bodies))
        mach, agl_ = sim.probe()
        sim.apply(script.command_at(sim.cycle, sim.t, mach, agl_))
        sim.advance()
    assert {1, 4, 5}.issubset(sizes)


def test_the_scripted_command_is_its_constructor_s():
    """ScriptedCommander.command_at fills a Command without the constructor's call: every
    field, in its order, as Command(cycle, t) then the timeline's settings give it."""
    spec = load_scenario("scripted")
    sim = cores.make_sim(spec, 0)
    script = cores.make_commander(spec, sim)
    got = script.command_at(3, 0.15, 30.0, 1.0e5)
    want = Command(3, 0.15)
    want.radar_power = script.radar
    assert [f.name for f in dataclasses.fields(got)] == list(vars(got))
    assert vars(got) == vars(want)
    again = script.command_at(4, 0.2, 30.0, 1.0e5)
    assert again.pyro is not got.pyro and again.engine_duty is not got.engine_duty


def test_the_measured_imu_sample_is_its_constructor_s():
    """The IMU model fills its output without the constructor: the same fields in order,
    of the same types and values as ImuSample(...) of them."""
    from edl_core.contract import ImuSample

    sim = cores.make_sim(load_scenario("nominal"), 3)
    for _ in range(3):
        sim.advance()
    m = sim.imu()
    assert m is not sim.ideal_imu and m.delta_v.tolist() != sim.ideal_imu.delta_v.tolist()
    fields = [f.name for f in dataclasses.fields(ImuSample)]
    assert list(vars(m)) == fields
    twin = ImuSample(**{k: getattr(m, k) for k in fields})
    for k in fields:
        a, b = getattr(m, k), getattr(twin, k)
        assert type(a) is type(b) and (
            a.tolist() == b.tolist() if isinstance(a, np.ndarray) else a == b
        ), k


def test_the_separation_switches_follow_every_new_train(monkeypatch):
    """The discrete sample's separation switches are kept per train: through the drop's
    configurations (heatshield off, lander off) each equals a fresh reading of the train."""
    from edl_bench.inprocess import run_inprocess
    from sim_node.sensing import Sensing

    seen = set()
    real = Sensing.discrete

    def checked(sim):
        d = real(sim)
        tr = sim.train
        i = tr.carrier_of("lander")
        hs = tr.has("heatshield") or (i >= 0 and "heatshield" not in tr.bodies[i].parts)
        alone = i >= 0 and tr.bodies[i].parts == ("lander",)
        assert (d.heatshield_separated, d.lander_separated) == (hs, alone), sim.cycle
        seen.add((hs, alone))
        return d

    monkeypatch.setattr(Sensing, "discrete", checked)
    run_inprocess(load_scenario("drop"), 0, None)
    assert len(seen) >= 2, seen
