"""Jettisoned bodies at rest on the ground (sim_node/ground.py, dynamics._on_ground).

Checked against independent truths: the contact of a body falling at constant velocity
(exact crossing time and point), a point fixed on a rotating Mars (its Mars-fixed position
and ground-relative velocity stay put for as long as it lies there), and a line from a
grounded body pulling only on its other end."""

from __future__ import annotations

import numpy as np
from _physics import environment

from edl_core.frames import mci_to_fixed
from sim_node import dynamics as dyn
from sim_node import ground
from sim_node.aero_tables import load_parachute_aero
from sim_node.assembly import pack
from sim_node.integrator import STOP_NONE, rk4_steps
from sim_node.train import Environment, Train
from sim_node.vehicle import BodyDef, LineDef, Vehicle

CFG = "config"


_env = environment


def _pack(train: Train, env: Environment):
    v = Vehicle.from_files(f"{CFG}/vehicle/phoenix.yaml", f"{CFG}/vehicle/phoenix_aero.yaml")
    pa = load_parachute_aero(f"{CFG}/vehicle/phoenix_parachute.yaml")
    return pack(train, np.zeros(dyn.N_AUX), env, v, pa)


def _body(name: str, parts=()) -> BodyDef:
    return BodyDef(name, True, 50.0, np.diag([30.0, 20.0, 20.0]), np.zeros(3), tuple(parts))


def _state(r: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.concatenate([r, v, [0.0, 0.0, 0.0, 1.0], [0.3, -0.2, 0.1]])


def _advance(y, M, t, h, n):
    return rk4_steps(
        t, y, h, n, M, np.zeros((M.b_mass.shape[0], dyn.N_DIAG_BODY)),
        np.zeros((M.l_kcl.shape[0], 3)), STOP_NONE, -1, -1, np.zeros((1, 3)), 0.0,
        False, np.zeros_like(y),
    )  # fmt: skip


def _up(env: Environment) -> np.ndarray:
    """Unit vector to the site at t = 0, MCI."""
    o = env.site.origin_fixed(env.planet)
    return o / np.linalg.norm(o)


def test_a_body_crossing_the_ground_rests_where_and_when_it_crossed():
    env = _env()
    up, R = _up(env), env.ground_radius
    w = np.array([0.0, 0.0, env.planet.rotation_rate])
    # 1.2 m above the ground, falling at 40 m/s straight down relative to the ground, over
    # one 50 ms cycle of constant velocity (no forces: the crossing is exact)
    r0 = up * (R + 1.2)
    v = -40.0 * up + np.cross(w, r0)
    r1 = r0 + 0.05 * v
    tr = Train([_body("heatshield")], [_state(r1, v)])
    y, M = _pack(tr, env)
    y0 = y.copy()
    y0[0:3] = r0
    tr2, contacts = ground.settle(tr, y, y0, M, env, 0.0, 0.05)
    (c,) = contacts
    assert c.body == "heatshield" and tr2.grounded == {"heatshield"}
    # |r| is not linear in time (the ground-relative part is), so the crossing is exact
    # only to the path's bending over one cycle: microseconds
    assert abs(c.t - 1.2 / np.dot(-v, up)) < 1e-5
    assert abs(c.speed - 40.0) < 0.05  # Mars' rotation makes |v - w x r| move by ~1e-3
    assert abs(np.linalg.norm(y[0:3]) - R) < 1e-6  # on the ground sphere
    np.testing.assert_allclose(y[3:6], np.cross(w, y[0:3]), atol=1e-9)  # at rest on Mars
    assert M.b_gnd[0] == 1
    # the contact point in site ENU: the start was straight above the site origin and
    # fell straight down relative to the ground
    assert np.linalg.norm(c.position_enu) < 1e-3


def test_a_grounded_body_turns_with_mars_for_as_long_as_it_lies_there():
    env = _env()
    up, R = _up(env), env.ground_radius
    w = np.array([0.0, 0.0, env.planet.rotation_rate])
    r = up * R
    tr = Train(
        [_body("heatshield")], [_state(r, np.cross(w, r))], grounded=frozenset({"heatshield"})
    )
    y, M = _pack(tr, env)
    y[10:13] = w  # Mars' rate in body axes (body axes = MCI at q = identity)
    fixed0 = mci_to_fixed(env.planet, 0.0) @ y[0:3]
    t, _, _ = _advance(y, M, 0.0, 0.025, 40_000)  # 1000 s at the parachute step
    fixed1 = mci_to_fixed(env.planet, t) @ y[0:3]
    # Mars turns by 0.07 rad in 1000 s (the point moves 240 km in MCI); fixed, it stays
    assert np.linalg.norm(fixed1 - fixed0) < 1e-3
    v_ground = y[3:6] - np.cross(w, y[0:3])
    assert np.linalg.norm(v_ground) < 1e-6
    np.testing.assert_allclose(y[10:13], w, atol=1e-15)  # no torque reaches it


def test_a_line_to_a_grounded_body_pulls_only_its_other_end():
    """A 10 kg point 12 m above a grounded body on a 10 m, 50 N/m line, at rest on Mars,
    no gravity: it moves as a mass on a spring anchored at the ground point, so a quarter
    period 0.5 pi sqrt(m/k) = 0.702 s later the line is back at 10 m and the point passes
    it at 2 sqrt(k/m) = 4.472 m/s toward the anchor; the grounded body does not move."""
    env = _env()
    up, R = _up(env), env.ground_radius
    w = np.array([0.0, 0.0, env.planet.rotation_rate])
    r_g = up * R
    r_p = up * (R + 12.0)
    bodies = [_body("backshell"), BodyDef("parachute", False, 10.0, np.eye(3), np.zeros(3))]
    riser = LineDef("riser", "backshell", "parachute", np.zeros(3), np.zeros(3), 50.0, 0.0, 10.0)
    st = [_state(r_g, np.cross(w, r_g)), np.concatenate([r_p, np.cross(w, r_p)])]
    tr = Train(bodies, st, [riser], grounded=frozenset({"backshell"}))
    y, M = _pack(tr, env)
    y[10:13] = w
    M.planet[0] = 0.0  # no gravity: only the line acts on the point
    fixed_g0 = mci_to_fixed(env.planet, 0.0) @ y[0:3]
    h = 1e-4
    t, _, _ = _advance(y, M, 0.0, h, int(round(0.5 * np.pi * np.sqrt(10.0 / 50.0) / h)))
    C = mci_to_fixed(env.planet, t)
    assert np.linalg.norm(C @ y[0:3] - fixed_g0) < 1e-6
    # Mars' rotation moves the anchor by ~1/2 w^2 R t^2 = 4 mm against the inertial point
    # over the quarter period: the tolerances
    d = y[13:16] - y[0:3]
    assert abs(np.linalg.norm(d) - 10.0) < 0.02
    v_rel = (y[16:19] - np.cross(w, y[13:16])) @ (d / np.linalg.norm(d))
    assert abs(v_rel + 2.0 * np.sqrt(50.0 / 10.0)) < 0.02
