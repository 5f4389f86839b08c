"""The path from the parameter files to the compiled model (issue 16).

The truth core is built exactly as the rig builds it (edl_bench.cores.make_sim of
edl_bench.scenario.load_scenario), and its packed model (sim.model, the arrays the
compiled right-hand side reads; sim.train, the bodies and lines) is held against numbers
read here from the same YAML files with plain `yaml`, not the project's loader, and
converted to SI here (tests/unit/_config_files.py). The short flight of the entry capsule
against an independent integration is in test_capsule_flight.py."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _config_files import (
    REPO,
    SCENARIOS,
    close,
    composite,
    ground_radius,
    raw,
    scenario_copy,
    scenario_files,
    si,
    table,
)

from edl_bench.cores import make_sim
from edl_bench.scenario import load_scenario
from sim_node import model as mdl
from sim_node.atmosphere import atmos_lookup
from sim_node.train import INFLATED_BEFORE_START


@pytest.fixture(scope="module")
def nominal():
    spec = load_scenario("nominal")
    return make_sim(spec, 0), scenario_files(SCENARIOS / "nominal.yaml")


@pytest.fixture(scope="module")
def drop():
    spec = load_scenario("drop")
    return make_sim(spec, 0), scenario_files(SCENARIOS / "drop.yaml")


def capsule_aero_par(aero: dict, cg: np.ndarray, scale: float) -> np.ndarray:
    c = aero["capsule"]
    D = si(c["reference_diameter"])
    ref = np.array([si(c["moment_reference_station"]), 0.0, 0.0])
    par = np.zeros(7)
    par[[mdl.AP_SREF, mdl.AP_LREF]] = math.pi * D * D / 4.0, D
    par[[mdl.AP_RX, mdl.AP_RY, mdl.AP_RZ]] = ref - cg  # reference point relative to the CG
    par[mdl.AP_SCALE] = scale
    return par


def test_the_entry_capsule_is_the_sum_of_its_parts(nominal):
    sim, files = nominal
    veh, aero = raw(files["vehicle"]), raw(files["aero"])
    M, bodies = sim.model, sim.train.bodies
    parts = ("heatshield", "backshell", "lander", "parachute_pack")
    assert [b.name for b in bodies] == ["capsule"] and set(bodies[0].parts) == set(parts)
    m, cg, J = composite(veh, parts)
    assert close(M.b_mass[0], m) and close(bodies[0].cg, cg, abs_=1e-15)
    assert close(M.b_J[0], J, abs_=1e-12 * np.abs(J).max())
    assert close(M.b_Jinv[0] @ J, np.eye(3), abs_=1e-12)
    assert M.b_rigid[0] == 1 and M.b_aero[0] == mdl.AERO_CAPSULE
    scale = si(aero["capsule"]["coefficient_scale"])
    assert close(M.b_aero_par[0], capsule_aero_par(aero, cg, scale), abs_=1e-15)
    assert M.b_air_vol[0] == 0.0 and M.b_air_lat[0] == 0.0
    assert np.all(M.b_air_pt[0] == 0.0) and np.all(M.b_aero_pt[0] == 0.0)  # air data at the CG
    # The public entry mass properties the estimated part breakdown was made to sum to
    # (phoenix.yaml header: kwan3217/idl phoenix_mass_prop.pro): the mass and Ixx exactly,
    # Iyy and Izz within 0.15 kg m^2 (0.1 %), the CG within 1 mm of 0.670 m aft of the nose.
    assert m == pytest.approx(572.743, abs=1e-9)
    assert J[0, 0] == pytest.approx(293.15, abs=1e-9)
    assert J[1, 1] == pytest.approx(184.00, abs=0.15) and J[2, 2] == pytest.approx(208.02, abs=0.15)
    assert cg[0] == pytest.approx(-0.670, abs=1e-3)


def test_the_drop_train_bodies(drop):
    sim, files = drop
    veh, aero = raw(files["vehicle"]), raw(files["aero"])
    M, train = sim.model, sim.train
    assert train.names == ["capsule", "junction", "parachute"]
    # capsule: backshell + lander, the capsule tables scaled for the open base
    m, cg, J = composite(veh, ("backshell", "lander"))
    assert close(M.b_mass[0], m) and close(train.bodies[0].cg, cg, abs_=1e-15)
    assert close(M.b_J[0], J, abs_=1e-12 * np.abs(J).max())
    scale = si(aero["backshell_lander"]["coefficient_scale"])
    assert close(M.b_aero_par[0], capsule_aero_par(aero, cg, scale), abs_=1e-15)
    # junction: massless (the paper's lines; a placeholder body solved at every
    # evaluation), or a 3-DOF point mass of junction.mass; no aerodynamics
    if veh["junction"]["model"] == "massless":
        assert M.b_rigid[1] == 0 and M.b_mass[1] == 0.0
        assert list(M.jn) == [mdl.JN_MASSLESS, 1]
    else:
        assert M.b_rigid[1] == 0 and M.b_mass[1] == si(veh["junction"]["mass"])
        assert list(M.jn) == [mdl.JN_MASS, 1]
    assert M.b_aero[1] == mdl.AERO_NONE
    # parachute: CG aft of the confluence, aero reference at the confluence
    pc = veh["parachute"]
    D0, aft = si(pc["nominal_diameter"]), si(pc["cg_aft_of_confluence"])
    assert M.b_rigid[2] == 1 and M.b_mass[2] == si(pc["mass"])
    ixx, iyy, izz = si(pc["moments"])
    ixy, ixz, iyz = si(pc["products"])
    Jp = np.array([[ixx, -ixy, -ixz], [-ixy, iyy, -iyz], [-ixz, -iyz, izz]])
    assert close(M.b_J[2], Jp)
    assert close(train.bodies[2].cg, [-aft, 0.0, 0.0])
    par = np.zeros(7)
    par[[mdl.AP_SREF, mdl.AP_LREF, mdl.AP_RX, mdl.AP_SCALE]] = math.pi * D0**2 / 4, D0, aft, 1.0
    assert M.b_aero[2] == mdl.AERO_PARACHUTE and close(M.b_aero_par[2], par)
    # apparent air: along the axis (the paper's entrained volume) and across it, acting
    # at its station; the angle of attack at the air-data station (both aft of the
    # confluence, i.e. at -x in the parachute frame, here relative to the CG)
    assert M.b_air_vol[2] == si(pc["entrained_air_volume"])
    assert M.b_air_lat[2] == si(pc["lateral_apparent_volume"])
    am, ap = si(pc["apparent_mass_aft_of_confluence"]), si(pc["aero_point_aft_of_confluence"])
    assert close(M.b_air_pt[2], [aft - am, 0.0, 0.0], abs_=1e-15)
    assert close(M.b_aero_pt[2], [aft - ap, 0.0, 0.0], abs_=1e-15)
    for i in (0, 1):  # capsule and junction: no air, air data at the CG
        assert M.b_air_vol[i] == M.b_air_lat[i] == 0.0 and not np.any(M.b_aero_pt[i])


def test_every_body_the_pyros_make():
    """Mortar, heatshield and lander separation fired at once in the entry configuration:
    the backshell, the lander, the heatshield (6-DOF, drag areas) and the bagged parachute
    (3-DOF), each from its parts; the IMU then rides on the lander."""
    from edl_core.contract import Command

    sim = make_sim(load_scenario("nominal"), 0)
    files = scenario_files(SCENARIOS / "nominal.yaml")
    veh, aero = raw(files["vehicle"]), raw(files["aero"])
    pyros = ["mortar_fire", "heatshield_jettison", "lander_separation"]
    assert not [e.name for e in sim.apply(Command(0, 0.0, pyro=pyros)) if "fault" in e.name]
    M, train = sim.model, sim.train
    assert sorted(train.names) == ["backshell", "heatshield", "lander", "parachute_bag"]
    for name in ("backshell", "heatshield", "lander"):
        i = train.index(name)
        m, cg, J = composite(veh, (name,))
        assert train.bodies[i].parts == (name,)
        assert close(M.b_mass[i], m) and close(train.bodies[i].cg, cg) and close(M.b_J[i], J)
        assert M.b_rigid[i] == 1 and M.b_aero[i] == mdl.AERO_DRAG_AREA
        assert M.b_aero_par[i, mdl.AP_CDA] == si(aero[name]["drag_area"])
    i = train.index("parachute_bag")
    assert M.b_rigid[i] == 0 and M.b_mass[i] == si(veh["parts"]["parachute_pack"]["mass"])
    assert M.b_aero[i] == mdl.AERO_DRAG_AREA
    assert M.b_aero_par[i, mdl.AP_CDA] == si(aero["parachute_pack"]["drag_area"])
    lander_cg = composite(veh, ("lander",))[1]
    assert M.imu_body == train.index("lander")
    assert close(M.imu_pos, si(veh["imu"]["position"]) - lander_cg, abs_=1e-15)


def test_the_drop_train_lines(drop):
    """Riser (parachute confluence to junction) and three bridle legs (junction to the
    capsule's plate): stiffness, damping, unstretched length, attachment points relative
    to each body's CG; released with every line just straight."""
    sim, files = drop
    veh = raw(files["vehicle"])
    M, train = sim.model, sim.train
    names = train.names
    ln = veh["lines"]
    riser, bridle = ln["riser"], ln["bridle"]
    kcl = [si(riser[k]) for k in ("stiffness", "damping", "unstretched_length")]
    aft = si(veh["parachute"]["cg_aft_of_confluence"])
    expect = [("parachute", "junction", np.array([aft, 0.0, 0.0]), np.zeros(3), kcl)]
    cg = composite(veh, ("backshell", "lander"))[1]
    st, rr = si(bridle["plate_station"]), si(bridle["plate_radius"])
    kcl_b = [si(bridle[k]) for k in ("stiffness", "damping", "unstretched_length")]
    for ang in si(bridle["clock_angles"]):
        plate = np.array([st, rr * math.cos(ang), rr * math.sin(ang)])
        expect.append(("junction", "capsule", np.zeros(3), plate - cg, kcl_b))
    assert len(M.l_kcl) == len(expect) == len(train.lines) == 4
    for i, (a, b, pa, pb, k) in enumerate(expect):
        assert (names[M.l_ab[i, 0]], names[M.l_ab[i, 1]]) == (a, b), i
        assert close(M.l_pa[i], pa, abs_=1e-15) and close(M.l_pb[i], pb, abs_=1e-15), i
        assert close(M.l_kcl[i], k), i
        assert M.l_on[i] == 1
    tr = sim.truth()
    for i, line in enumerate(tr.lines):
        assert line.length == pytest.approx(M.l_kcl[i, 2], abs=1e-9), line.name  # [m] straight


def test_the_capsule_aero_table(nominal):
    """CA, CN, Cm at every table point from the file's CD, CL, Cm (CA = CD cos a - CL sin a,
    CN = CD sin a + CL cos a; CL and Cm zero at a = 0), the high-alpha rows beside them, and
    the pitch-damping sum at the table's Mach numbers."""
    sim, files = nominal
    M = sim.model
    c = raw(files["aero"])["capsule"]
    t = table(c["table"])
    a_lo = si(c["alphas"])
    hi = table(c["high_alpha"])
    names = ("0", "2", "4", "6", "11", "16")
    assert close(M.cap_mach, t["mach"])
    assert close(M.cap_alpha, np.concatenate([a_lo, hi["alpha"]]))
    for i in range(len(t["mach"])):
        for j, n in enumerate(names):
            cd = t[f"cd{n}"][i]
            cl = t[f"cl{n}"][i] if n != "0" else 0.0
            cm = t[f"cm{n}"][i] if n != "0" else 0.0
            a = a_lo[j]
            ca, cn = cd * math.cos(a) - cl * math.sin(a), cd * math.sin(a) + cl * math.cos(a)
            assert close(M.cap_coef[i, j], [ca, cn, cm], abs_=1e-15), (i, j)
        for j in range(len(hi["alpha"])):
            assert close(M.cap_coef[i, len(names) + j], [hi[k][j] for k in ("ca", "cn", "cm")])
    # a spot value by hand: Mach 2.0, 11 deg: CD 1.5183, CL -0.2692
    a = math.radians(11.0)
    i2 = list(t["mach"]).index(2.0)
    assert M.cap_coef[i2, 4, 0] == pytest.approx(1.5183 * math.cos(a) + 0.2692 * math.sin(a))
    pd = table(c["pitch_damping"])
    assert close(M.cap_cmq, np.interp(t["mach"], pd["mach"], pd["cmq"]))


@pytest.mark.parametrize("which", ["nominal", "drop"])
def test_the_parachute_aero_tables(which, nominal, drop):
    sim, files = {"nominal": nominal, "drop": drop}[which]
    M = sim.model
    p = raw(files["parachute_aero"])
    assert close(M.pc_alpha, si(p["alphas"]))
    assert close(M.pc_coef, np.column_stack([si(p["cn"]), si(p["ca"]), si(p["cm"])]))
    mm = table(p["mach_multiplier"])
    assert close(M.pc_mach, mm["mach"]) and close(M.pc_mmult, mm["multiplier"])
    infl = table(p["inflation"])
    assert close(M.pc_infl, np.column_stack([infl["time_ratio"], infl["ratio"]]))
    assert M.pc_par[mdl.PC_T_FULL] == si(p["inflation_time"])
    assert M.pc_par[mdl.PC_DISP] == si(p["dispersion"])
    assert close(M.pc_par[mdl.PC_S_CN : mdl.PC_S_CM + 1], si(p["dispersion_sensitivity"]))
    assert M.pc_par[mdl.PC_BR_AMP] == si(p["breathing"]["amplitude"])
    # the drop's canopy is open from the start; the nominal's mortar has not fired
    if which == "drop":
        assert M.pc_par[mdl.PC_T_MORTAR] == INFLATED_BEFORE_START
    else:
        assert M.pc_par[mdl.PC_T_MORTAR] > 1e8


@pytest.mark.parametrize("which", ["nominal", "drop"])
def test_the_planet(which, nominal, drop):
    sim, files = {"nominal": nominal, "drop": drop}[which]
    mars, site = raw(files["mars"]), raw(files["site"])
    keys = ("gm", "equatorial_radius", "j2", "rotation_rate", "polar_radius")
    keys += ("gas_constant", "gamma")
    expect = [si(mars[k]) for k in keys] + [ground_radius(mars, site)]
    assert close(sim.model.planet, expect)
    # the published J2 and GM (phoenix-data.md), not only whatever the file says
    assert sim.model.planet[2] == 1.96045e-3 and sim.model.planet[0] == 4.2828372e13
    assert sim.model.ground_elev == si(site["ground_elevation"])


def test_the_atmosphere_at_its_knots(nominal):
    """At a knot of the tabulated profile: its density, and a = sqrt(gamma R T)."""
    sim, files = nominal
    M = sim.model
    mars, atm = raw(files["mars"]), raw(files["atmosphere"])
    prof = table(atm["profile"])
    gR = si(mars["gamma"]) * si(mars["gas_constant"])
    scale = si(atm["density_scale"])
    for i in (0, 5, 15, 40, 80):
        h = prof["altitude"][i]
        rho, a = atmos_lookup(h, M.atm_sc, M.atm_tab)
        assert rho == pytest.approx(scale * prof["density"][i], rel=1e-12), h
        assert a == pytest.approx(math.sqrt(gR * prof["temperature"][i]), rel=1e-12), h


def test_the_wind_table_of_a_shear_profile(tmp_path):
    """The nominal with config/winds/shear_2km.yaml: the packed table holds the file's
    profile on its grid (knots every grid step from the first), east and north."""
    sim = make_sim(
        load_scenario(scenario_copy(tmp_path, "nominal", winds="winds/shear_2km.yaml")), 0
    )
    w = raw(REPO / "config" / "winds" / "shear_2km.yaml")
    prof, step = table(w["profile"]), si(w["grid_step"])
    h0 = prof["altitude_agl"][0]
    n = round((prof["altitude_agl"][-1] - h0) / step) + 1
    grid = h0 + step * np.arange(n)
    M = sim.model
    k = si(w["speed_scale"])
    assert k == 1.0
    assert close(M.wind_sc, [h0, step]) and M.wind_tab.shape == (n, 2)
    assert close(M.wind_tab[:, 0], k * np.interp(grid, prof["altitude_agl"], prof["east"]))
    assert close(M.wind_tab[:, 1], k * np.interp(grid, prof["altitude_agl"], prof["north"]))
    # the ramp as the file's comment describes it: 20 m/s east below 1900 m, calm above 2 km
    i1900, i1950, i2000 = (round((h - h0) / step) for h in (1900.0, 1950.0, 2000.0))
    assert M.wind_tab[i1900, 0] == 20.0 and M.wind_tab[i2000, 0] == 0.0
    assert M.wind_tab[i1950, 0] == pytest.approx(10.0, abs=1e-12)


@pytest.mark.parametrize("which", ["nominal", "drop"])
def test_the_imu_lever_arm(which, nominal, drop):
    """The IMU point relative to the CG of the body that carries the lander: the mount in
    phoenix.yaml minus that body's CG."""
    sim, files = {"nominal": nominal, "drop": drop}[which]
    veh = raw(files["vehicle"])
    parts = {
        "nominal": ("heatshield", "backshell", "lander", "parachute_pack"),
        "drop": ("backshell", "lander"),
    }[which]
    cg = composite(veh, parts)[1]
    M = sim.model
    assert M.imu_body == 0 and "lander" in sim.train.bodies[0].parts
    assert close(M.imu_pos, si(veh["imu"]["position"]) - cg, abs_=1e-15)
    assert np.linalg.norm(M.imu_pos) > 0.01  # [m] a real lever arm (the hand-built model's is 0)
    assert np.all(si(veh["imu"]["orientation_rpy"]) == 0.0)  # premise of the next line
    assert np.array_equal(M.imu_dcm, np.eye(3))


def test_the_drop_release_state(drop):
    """Released with the capsule CG at release_agl above the ground, pitching at
    initial_rate (body frame), every body moving with the ground (initial_speed 0)."""
    sim, files = drop
    ini = raw(files["initial"])["drop"]
    mars, site = raw(files["mars"]), raw(files["site"])
    y = sim.y
    r, v, w = y[0:3], y[3:6], y[10:13]
    assert np.linalg.norm(r) - ground_radius(mars, site) == pytest.approx(
        si(ini["release_agl"]), abs=1e-6
    )
    assert close(w, si(ini["initial_rate"]), abs_=1e-15)
    omega = np.array([0.0, 0.0, si(mars["rotation_rate"])])
    assert si(ini["initial_speed"]) == 0.0
    assert np.linalg.norm(v - np.cross(omega, r)) < 1e-9
