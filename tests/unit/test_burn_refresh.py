"""The engines' propellant use updates the lander's rows of the truth model in place
(sim_node.assembly.refresh_body) instead of packing the whole train again at every
powered-descent cycle. The in-place model must equal the one pack() builds, buffer for
buffer and to the last bit, also when the solver state it resets has moved."""

from __future__ import annotations

import dataclasses

import numpy as np

from edl_bench.cores import make_sim
from edl_bench.scenario import load_scenario
from sim_node.assembly import pack, refresh_body


def _lighter(sim, dm: float):
    part = sim.vehicle.parts["lander"]
    scale = (part.mass - dm) / part.mass  # as TruthSim._burn
    part.mass -= dm
    part.J = part.J * scale
    i = sim.train.carrier_of("lander")
    old = sim.train.bodies[i]
    bodies = list(sim.train.bodies)
    aero = "lander" if old.parts == ("lander",) else "backshell_lander"
    bodies[i] = sim.vehicle.capsule_body(old.name, old.parts, aero)
    return dataclasses.replace(sim.train, bodies=bodies), i


def test_refresh_equals_pack_after_a_burn():
    sim = make_sim(load_scenario("drop"), 0)
    for _ in range(3):
        sim.advance()
    M = sim.model
    # dirty what a new model starts from
    M.jn_p[:] = 1.5
    M.jn_stat[:] = 7
    M.l_on[:] = 0
    M.b_fext[:] = 3.0
    train, i = _lighter(sim, 2.5)
    states, aux = sim._unpacked()[0].states, sim._unpacked()[1]
    y_ref, M_ref = pack(train.with_states(states), aux, sim.env, sim.vehicle, sim.pc_aero)
    assert M.b_mass[i] != M_ref.b_mass[i]  # the test sees a change
    refresh_body(M, train, i, sim.vehicle)
    assert np.array_equal(M.lay, M_ref.lay)
    assert M.fb.tobytes() == M_ref.fb.tobytes()
    assert M.ib.tobytes() == M_ref.ib.tobytes()
    assert y_ref.tobytes() == sim.y.tobytes()


def test_powered_cycles_match_a_repacked_twin():
    """Two drops, one burning through refresh_body and one through a full repack, stay
    equal to the last bit over powered cycles."""
    a = make_sim(load_scenario("drop"), 0)
    b = make_sim(load_scenario("drop"), 0)

    def burn_repack(sim=b):
        if sim.propellant <= 0 or not sim.engine_duty.any():
            return
        dm = min(sim.vehicle.engines.mass_flow(sim.engine_duty) * sim.dt, sim.propellant)
        sim.propellant -= dm
        train, _ = _lighter(sim, dm)
        tr, aux = sim._unpacked()
        sim._repack(dataclasses.replace(train, states=tr.states), aux)

    b._burn = burn_repack
    duty = np.full(a.vehicle.engines.n, 0.6)
    for sim in (a, b):
        sim.engine_duty = duty.copy()
        sim._wrench_key = None
        sim._set_wrenches()
    for _ in range(40):
        a.advance()
        b.advance()
    assert a.propellant < a.vehicle.propellant
    assert a.y.tobytes() == b.y.tobytes()
    assert a.model.fb.tobytes() == b.model.fb.tobytes()


def test_an_all_zero_command_is_the_common_case_and_a_bad_one_still_a_fault():
    """TruthSim.apply takes all-zero on-times and duties of the right length as no
    command (the entry control sends eight zeros most cycles); the same zeros in a list
    of the wrong length, or a NaN, still go through the checks and raise fault_command."""
    from edl_core.contract import Command

    sim = make_sim(load_scenario("drop"), 0)
    n_rcs, n_eng = sim.vehicle.rcs.n, sim.vehicle.engines.n
    assert sim.apply(Command(0, 0.0, rcs_on_time=[0.0] * n_rcs, engine_duty=[0.0] * n_eng)) == []
    assert not sim.rcs_frac.any() and not sim.engine_duty.any()
    for bad in ([0.0] * (n_rcs - 1), [0.0] * (n_rcs - 1) + [float("nan")]):
        evs = sim.apply(Command(0, 0.0, rcs_on_time=bad))
        assert [e.name for e in evs] == ["fault_command"], bad
    sim.apply(Command(0, 0.0, engine_duty=[0.5] * n_eng))
    assert sim.engine_duty.tolist() == [0.5] * n_eng  # a non-zero command acts


def test_off_on_off_sets_the_wrenches_each_time():
    """An all-off command after an all-off one changes nothing (the fast path returns at
    once); after thrusters were on it clears their wrench; a new model (a repack) after
    off gets its wrenches set; the engines burn only while commanded."""
    from edl_core.contract import Command

    sim = make_sim(load_scenario("drop"), 0)
    i = sim.train.carrier_of("lander")
    n_rcs, n_eng = sim.vehicle.rcs.n, sim.vehicle.engines.n
    M = sim.model
    off = Command(0, 0.0)
    sim.apply(off)
    sim.apply(off)
    assert not M.b_fext.any() and not M.b_mext.any()
    sim.apply(Command(0, 0.0, rcs_on_time=[0.05] + [0.0] * (n_rcs - 1)))
    assert M.b_fext[i].any() and M.b_mext[i].any()
    sim.apply(off)
    assert not M.b_fext.any() and not M.b_mext.any()
    sim.apply(Command(0, 0.0, engine_duty=[1.0] * n_eng))
    f_on = M.b_fext[i].copy()
    p0 = sim.propellant
    sim.advance()
    assert sim.propellant < p0 and np.any(f_on != 0.0)
    sim.apply(off)
    p1 = sim.propellant
    sim.advance()
    assert sim.propellant == p1 and not sim.model.b_fext.any()


def _wrench_numpy(th, fraction, cg):
    """Thrusters.wrench as numpy forms it (the reference its kernel reproduces)."""
    f = np.clip(np.asarray(fraction, dtype=float), 0.0, 1.0)
    arms = np.cross(th.positions - cg, th.directions)
    F = (f[:, None] * th.directions * th.thrust).sum(axis=0)
    M = (arms * (f * th.thrust)[:, None]).sum(axis=0)
    return F, M


def test_thruster_wrench_is_numpys_to_the_bit():
    """Thrusters.wrench (a compiled sum) equals its numpy form bit for bit, for the engines
    and the RCS, over random fractions (out of range ones, -0.0 and NaN among them: the
    clip passes the last two) and CGs as a burn moves them; callers get their own arrays."""
    sim = make_sim(load_scenario("drop"), 0)
    rng = np.random.default_rng(5)
    for th in (sim.vehicle.engines, sim.vehicle.rcs):
        for trial in range(300):
            f = rng.uniform(-0.2, 1.2, th.n) * (rng.random(th.n) < 0.8)
            if trial % 7 == 0:
                f[rng.integers(th.n)] = -0.0
            if trial % 11 == 0:
                f[rng.integers(th.n)] = np.nan
            cg = np.array([1.0, 0.0, 0.0]) + rng.normal(0, 10.0 ** rng.integers(-9, -1), 3)
            got, want = th.wrench(f, cg), _wrench_numpy(th, f, cg)
            assert got[0].tobytes() == want[0].tobytes(), (trial, got[0], want[0])
            assert got[1].tobytes() == want[1].tobytes(), (trial, got[1], want[1])
        got = th.wrench(f, cg)
        got[0][:] = np.nan  # the caller's own arrays
        assert th.wrench(f, cg)[0].tobytes() == _wrench_numpy(th, f, cg)[0].tobytes()


def _combine_numpy(parts):
    m = sum(p.mass for p in parts)
    cg = sum(p.mass * p.cg for p in parts) / m
    J = np.zeros((3, 3))
    for p in parts:
        d = p.cg - cg
        J += p.J + p.mass * (np.dot(d, d) * np.eye(3) - np.outer(d, d))
    return m, cg, J


def test_combine_and_the_inertias_inverse_are_numpys_to_the_bit():
    """sim_node.vehicle.combine (compiled) equals its Python and numpy form bit for bit,
    over the vehicle's own part sets and random ones of one to five parts; the model's
    inverse inertia (edl_core.blas.inv) equals numpy.linalg.inv's."""
    from edl_core import blas
    from sim_node.vehicle import Part, combine

    sim = make_sim(load_scenario("nominal"), 0)
    rng = np.random.default_rng(11)
    sets = [[sim.vehicle.parts[n] for n in names] for names in (
        ("lander",), ("backshell", "lander"), tuple(sim.vehicle.parts)
    )]  # fmt: skip
    for _ in range(300):
        k = int(rng.integers(1, 6))
        parts = []
        for j in range(k):
            A = rng.normal(0, 1, (3, 3))
            J = A @ A.T + np.eye(3) * rng.uniform(0.1, 100)
            cg = rng.normal(0, 10.0 ** rng.integers(-3, 2), 3)
            parts.append(Part(f"p{j}", float(rng.uniform(0.5, 600)), cg, J))
        sets.append(parts)
    for parts in sets:
        (m, cg, J), (m0, cg0, J0) = combine(parts), _combine_numpy(parts)
        assert m == m0 and cg.tobytes() == cg0.tobytes() and J.tobytes() == J0.tobytes()
        out = np.empty((3, 3))
        assert blas.inv(J, out) == 0
        assert out.tobytes() == np.linalg.inv(J).tobytes()
    assert blas.inv(np.zeros((3, 3)), np.empty((3, 3))) != 0  # singular: numpy raises
