"""Landing radar core: beam geometry, Doppler, derived solution, false targets, bad input.

Every expected value here is computed independently of radar_node (hand-written
trigonometry or a closed form), never with the model's own functions. The helpers at the
top are shared by the other test_radar_* files.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from edl_core.contract import BodyTruth, Truth
from edl_core.frames import Planet, Site
from edl_core.rotation import norm
from radar_node.core import Radar, RadarParams
from radar_node.scene import QUAT_NORM_TOL, _body_figures

REPO = Path(__file__).resolve().parents[2]
RADAR_FILE = REPO / "config/radar/phoenix_radar.yaml"
DT = 0.05  # [s] lock-step cycle of the scenarios
PLANET = replace(Planet.from_file(REPO / "config/mars.yaml"), rotation_rate=0.0)
SITE = Site.from_file(REPO / "config/site.yaml")
# [m] the ellipsoid radius at the site, written out, not the model's
_A, _B, _L = PLANET.equatorial_radius, PLANET.polar_radius, SITE.latitude
R_GROUND = _A * _B / np.hypot(_B * np.cos(_L), _A * np.sin(_L)) + SITE.ground_elevation
_PHOENIX = RadarParams.from_file(RADAR_FILE)
CANT = math.radians(20.0)  # [rad] the Phoenix file's velocity-beam cant

# Round-off of a range or altitude over a 3.39e6 m sphere: a few 1e-10 m; 1e-6 m is
# generous and still a million times below any modelling effect tested here.
GEOM_TOL = 1e-6


def quat(axis, angle: float) -> np.ndarray:
    """Unit quaternion (x, y, z, w) of a rotation by `angle` [rad] about `axis`."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    return np.concatenate([a * math.sin(angle / 2), [math.cos(angle / 2)]])


def qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a * b of (x, y, z, w) quaternions (rotate by b, then by a)."""
    x1, y1, z1, w1 = a
    x2, y2, z2, w2 = b
    return np.array(
        [
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        ]
    )


def rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """v rotated by the unit quaternion q (x, y, z, w): v + 2w(u x v) + 2u x (u x v)."""
    u, w = np.asarray(q[:3], float), float(q[3])
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def hanging(tilt: float = 0.0) -> np.ndarray:
    """Body -> ENU attitude with the body (antenna) x axis down, tilted by `tilt` [rad]
    toward east: a rotation of 90 deg - tilt about north, so body x = (sin t, 0, -cos t)
    and body y = north."""
    return quat([0.0, 1.0, 0.0], math.pi / 2 - tilt)


def quiet(**changes) -> RadarParams:
    """The Phoenix parameters with every error source off and immediate lock."""
    p = _PHOENIX
    e = replace(
        p.errors,
        range_floor=0.0,
        range_fraction=0.0,
        range_bias=0.0,
        range_quantum=0.0,
        doppler_floor=0.0,
        doppler_fraction=0.0,
        doppler_bias=0.0,
        doppler_quantum=0.0,
    )
    p = replace(p, errors=e, acquisition_time=0.0, reacquisition_time=0.0, acquisition_returns=1)
    return replace(p, **changes)


def body(
    name="lander",
    parts=("lander",),
    pos=(0.0, 0.0, 1000.0),
    vel=(0.0, 0.0, 0.0),
    q=None,
    w=(0.0, 0.0, 0.0),
    cg=None,
    p: RadarParams | None = None,
) -> BodyTruth:
    """A body; by default its CG station is the antenna mount, so the antenna is at the CG."""
    if cg is None:
        cg = (p or _PHOENIX).mount_position
    z3 = np.zeros(3)
    return BodyTruth(
        name=name,
        dof=6,
        parts=tuple(parts),
        cg_station=np.asarray(cg, float),
        position=z3,
        velocity=z3,
        orientation=np.array([0.0, 0.0, 0.0, 1.0]),
        angular_velocity=np.asarray(w, float),
        position_enu=np.asarray(pos, float),
        velocity_enu=np.asarray(vel, float),
        orientation_enu=hanging() if q is None else np.asarray(q, float),
        altitude_agl=float(pos[2]),
        mass=400.0,
        total_aoa=0.0,
        mach=0.0,
        dynamic_pressure=0.0,
        aero_force=z3,
    )


def truth(bodies, cycle: int = 1, power: bool = True) -> Truth:
    return Truth(cycle, cycle * DT, "parachute", list(bodies), [], radar_power=power)


def radar(p: RadarParams | None = None, planet: Planet = PLANET, seed: int = 0) -> Radar:
    return Radar(p or quiet(), planet, SITE, seed=seed)


def sphere_range(h: float, nadir: float) -> float:
    """Closed form: slant range from height h above a sphere of radius R_GROUND along a
    ray `nadir` [rad] off the downward vertical (law of cosines, near intersection)."""
    rc = R_GROUND + h
    return rc * math.cos(nadir) - math.sqrt(R_GROUND**2 - (rc * math.sin(nadir)) ** 2)


def beam_enu(tilt: float, cant: float, clock: float) -> np.ndarray:
    """Beam direction in ENU for `hanging(tilt)`, written out by hand: antenna x =
    (sin t, 0, -cos t), y = north (0, 1, 0), z = x cross y = (cos t, 0, sin t)."""
    x = np.array([math.sin(tilt), 0.0, -math.cos(tilt)])
    y = np.array([0.0, 1.0, 0.0])
    z = np.array([math.cos(tilt), 0.0, math.sin(tilt)])
    return math.cos(cant) * x + math.sin(cant) * (math.cos(clock) * y + math.sin(clock) * z)


CLOCKS = [0.0, 0.0, math.radians(120.0), math.radians(240.0)]
CANTS = [0.0, CANT, CANT, CANT]


# ---------------------------------------------------------------- geometry
@pytest.mark.parametrize("tilt_deg", [0.0, 15.0])
def test_slant_ranges_and_altitude_over_flat_ground(tilt_deg):
    h = 1000.0
    tilt = math.radians(tilt_deg)
    out = radar().measure(truth([body(pos=(0.0, 0.0, h), q=hanging(tilt))]))
    assert out.mode == "tracking" and out.altitude_valid and out.detail == ""
    for i, b in enumerate(out.beams):
        d = beam_enu(tilt, CANTS[i], CLOCKS[i])
        nadir = math.acos(-d[2])
        assert b.valid and b.locked and b.target == "ground"
        assert b.range == pytest.approx(sphere_range(h, nadir), abs=GEOM_TOL)
        # against a flat plane h / cos(nadir): the sphere's curvature lowers the ground by
        # about x^2 / (2 R) at horizontal distance x, which lengthens the range by that
        # over cos(nadir)
        x = h * math.tan(nadir)
        curvature = x**2 / (2 * R_GROUND) / math.cos(nadir)
        assert b.range == pytest.approx(h / math.cos(nadir) + curvature, abs=1e-3)
    assert out.altitude == pytest.approx(h, abs=GEOM_TOL)
    assert out.altitude_sigma == 0.0  # noise off


def test_altitude_counts_the_antenna_offset_from_the_cg():
    """The antenna sits 0.5 m ahead of the CG along body x (down when hanging)."""
    p = quiet()
    cg = p.mount_position - np.array([0.5, 0.0, 0.0])
    out = radar(p).measure(truth([body(pos=(0.0, 0.0, 800.0), cg=cg)]))
    assert out.altitude == pytest.approx(799.5, abs=GEOM_TOL)


def test_grazing_beams_and_beams_above_the_horizon_give_no_return():
    """Tilted 50 deg: beam 1 (cant 20 toward +y) stays near 50 deg of nadir, but the beams
    at clock 120/240 lean partly toward +z (east, the tilt direction)."""
    tilt = math.radians(50.0)
    p = quiet()
    out = radar(p).measure(truth([body(pos=(0.0, 0.0, 500.0), q=hanging(tilt))]))
    for i, b in enumerate(out.beams):
        d = beam_enu(tilt, CANTS[i], CLOCKS[i])
        incidence = math.acos(-d[2])  # flat-ground incidence (curvature < 0.01 deg here)
        if incidence > p.max_incidence + math.radians(0.01):
            assert b.range == math.inf and not b.valid and b.target == "none"
        else:
            assert b.valid
    # one antenna pointing up sees nothing at all
    up = radar().measure(truth([body(q=quat([0.0, 1.0, 0.0], -math.pi / 2))]))
    assert all(b.range == math.inf for b in up.beams) and not up.altitude_valid


def test_range_limits_follow_rep117():
    p = quiet()
    far = radar(p).measure(truth([body(pos=(0.0, 0.0, p.max_range + 10.0))]))
    assert all(b.range == math.inf and not b.valid for b in far.beams)
    near = radar(p).measure(truth([body(pos=(0.0, 0.0, 0.5 * p.min_range))]))
    assert all(b.range == -math.inf and not b.valid for b in near.beams)
    assert not far.altitude_valid and not near.altitude_valid and far.detail and near.detail


# ---------------------------------------------------------------- Doppler and velocity
def test_doppler_is_the_velocity_projected_on_each_beam_hand_computed():
    tilt = math.radians(15.0)
    ve, vn, vu = 3.0, -4.0, -50.0  # [m/s] ENU
    out = radar().measure(truth([body(vel=(ve, vn, vu), q=hanging(tilt))]))
    st, ct, s20, c20 = math.sin(tilt), math.cos(tilt), math.sin(CANT), math.cos(CANT)
    along_x = ve * st - vu * ct  # closing speed along antenna x = (sin t, 0, -cos t)
    along_z = ve * ct + vu * st  # along antenna z = (cos t, 0, sin t)
    c120, s120 = math.cos(math.radians(120.0)), math.sin(math.radians(120.0))
    expected = [
        along_x,
        c20 * along_x + s20 * vn,
        c20 * along_x + s20 * (c120 * vn + s120 * along_z),
        c20 * along_x + s20 * (c120 * vn - s120 * along_z),
    ]
    got = [b.doppler_velocity for b in out.beams]
    assert got == pytest.approx(expected, abs=1e-9)  # round-off of a few products
    assert expected[0] > 0  # descending: closing is positive


def test_doppler_includes_the_lever_arm_of_the_body_rate():
    """Antenna L = 0.6 m ahead of the CG on body x, body rate wz about body z: the antenna
    moves at wz * L along body y = north, seen by beam 1 as sin(cant) * wz * L."""
    p = quiet()
    L, wz = 0.6, 0.5
    cg = p.mount_position - np.array([L, 0.0, 0.0])
    out = radar(p).measure(truth([body(cg=cg, w=(0.0, 0.0, wz))]))
    assert out.beams[0].doppler_velocity == pytest.approx(0.0, abs=1e-12)
    assert out.beams[1].doppler_velocity == pytest.approx(math.sin(CANT) * wz * L, abs=1e-12)


def test_a_body_turning_with_mars_has_no_lever_arm_velocity():
    """Ground-relative: a body whose inertial rate equals the Mars spin does not rotate
    relative to the ground, so its offset antenna does not move."""
    planet = replace(PLANET, rotation_rate=7.088218e-5)
    p = quiet()
    q = hanging(0.3)
    R = np.array(
        [
            [math.sin(0.3), 0.0, math.cos(0.3)],  # columns: body x, y, z in ENU (hand-written)
            [0.0, 1.0, 0.0],
            [-math.cos(0.3), 0.0, math.sin(0.3)],
        ]
    )
    spin_enu = planet.rotation_rate * np.array(
        [0.0, math.cos(SITE.latitude), math.sin(SITE.latitude)]
    )
    cg = p.mount_position - np.array([2.0, 1.0, -0.5])  # a long lever arm
    out = radar(p, planet).measure(truth([body(q=q, w=R.T @ spin_enu, cg=cg)]))
    assert [b.doppler_velocity for b in out.beams] == pytest.approx([0.0] * 4, abs=1e-12)


def test_velocity_solution_recovers_the_truth_with_noise_off():
    rng = np.random.default_rng(7)
    r = radar()
    for k in range(20):
        wobble = quat(rng.normal(size=3), 0.3 * rng.uniform())  # up to 17 deg off nadir
        q = qmul(wobble, hanging())
        v = rng.normal(scale=(5.0, 5.0, 30.0)) - np.array([0.0, 0.0, 40.0])  # [m/s] ENU
        out = r.measure(truth([body(vel=v, q=q)], cycle=k + 1))
        assert out.velocity_valid, out.detail
        # the truth in antenna axes: the projections of v on the ENU images of the antenna
        # axes (antenna = body axes here; the antenna sits at the CG, no body rate)
        expected = np.array([np.dot(rotate(q, e), v) for e in np.eye(3)])
        assert out.velocity == pytest.approx(expected, abs=1e-9)  # round-off only
        assert out.velocity_sigma == 0.0


def test_velocity_needs_three_beams():
    p = quiet()
    p2 = replace(p, beams=p.beams[:2], beam_half_width=p.beam_half_width[:2])
    out = Radar(p2, PLANET, SITE).measure(truth([body(p=p2)]))
    assert out.altitude_valid and not out.velocity_valid
    assert np.all(np.isnan(out.velocity)) and "3 valid beams" in out.detail
    assert out.mode == "degraded"


# ---------------------------------------------------------------- other bodies in the beams
def _heatshield(pos, vel=(0.0, 0.0, 0.0), name="heatshield"):
    """A jettisoned heatshield hanging like the lander (its x axis, the disk normal, down)."""
    return body(name=name, parts=(name,), pos=pos, vel=vel, cg=(0.0, 0.0, 0.0))


def test_a_heatshield_in_the_beam_returns_its_range_not_the_grounds():
    """The false-target case: the disk 300 m below the antenna on the nadir beam."""
    h, below = 1000.0, 300.0
    lander = body(pos=(0.0, 0.0, h), vel=(0.0, 0.0, -50.0))
    hs = _heatshield((0.0, 0.0, h - below), vel=(0.0, 0.0, -80.0))
    out = radar().measure(truth([lander, hs]))
    b0 = out.beams[0]
    assert b0.target == "heatshield" and b0.valid
    assert b0.range == pytest.approx(below, abs=GEOM_TOL)
    # Doppler relative to the heatshield, which falls 30 m/s faster: opening, negative
    assert b0.doppler_velocity == pytest.approx(-30.0, abs=1e-9)
    # the canted beams pass it (20 deg off nadir: 109 m aside at its depth) and see ground
    for b in out.beams[1:]:
        assert b.target == "ground"
        assert b.range == pytest.approx(sphere_range(h, CANT), abs=GEOM_TOL)
    # the derived altitude is pulled below the truth, as the flight anomaly would have done
    assert out.altitude < h - 10.0


@pytest.mark.parametrize(
    "aside,seen",
    [
        (5.0, True),  # boresight misses the 1.325 m disk, but its rim is 0.7 deg off axis
        (30.0, False),  # 5.4 deg off axis: outside the 3 deg half-beamwidth
    ],
)
def test_a_heatshield_partly_in_the_beam_cone(aside, seen):
    h, below = 1000.0, 300.0
    p = quiet()
    radius = p.targets["heatshield"]
    hs = _heatshield((aside, 0.0, h - below))
    b0 = radar(p).measure(truth([body(pos=(0.0, 0.0, h)), hs])).beams[0]
    if seen:
        assert b0.target == "heatshield"
        # to the disk's rim point nearest the beam axis
        assert b0.range == pytest.approx(math.hypot(below, aside - radius), abs=GEOM_TOL)
    else:
        assert b0.target == "ground" and b0.range == pytest.approx(h, abs=GEOM_TOL)


def test_a_separate_backshell_is_a_target_and_the_carrier_is_not():
    """After separation the backshell is its own body (a target); before, the carrier
    'capsule' holds backshell + lander and never shadows its own antenna."""
    h = 1000.0
    cap = body(name="capsule", parts=("backshell", "lander"), pos=(0.0, 0.0, h))
    out = radar().measure(truth([cap]))
    assert [b.target for b in out.beams] == ["ground"] * 4
    bs_below = body(name="backshell", parts=("backshell",), pos=(0.0, 0.0, h - 50.0), cg=(0, 0, 0))
    out = radar().measure(truth([body(pos=(0.0, 0.0, h)), bs_below]))
    assert out.beams[0].target == "backshell"
    assert out.beams[0].range == pytest.approx(50.0, abs=GEOM_TOL)
    bs_above = body(name="backshell", parts=("backshell",), pos=(0.0, 0.0, h + 50.0), cg=(0, 0, 0))
    out = radar().measure(truth([body(pos=(0.0, 0.0, h)), bs_above]))
    assert out.beams[0].target == "ground"


# ---------------------------------------------------------------- bad input
def _nan_position():
    return [body(pos=(0.0, math.nan, 1000.0))]


def _unnormalised():
    return [body(q=2.0 * hanging())]


def _no_lander():
    return [body(name="parachute", parts=("parachute",))]


def _nan_heatshield():
    return [body(), _heatshield((0.0, 0.0, math.nan))]


@pytest.mark.parametrize(
    "make,reason",
    [
        (_nan_position, "non-finite"),
        (_unnormalised, "not normalised"),
        (_no_lander, "no body carries the lander antenna"),
        (_nan_heatshield, "'heatshield'"),
    ],
)
def test_bad_truth_gives_an_invalid_measurement_with_a_reason(make, reason):
    r = radar()
    good = r.measure(truth([body()], cycle=1))
    assert good.altitude_valid
    out = r.measure(truth(make(), cycle=2))  # must not raise
    assert reason in out.detail
    assert out.powered and out.mode == "lost"
    assert not out.altitude_valid and not out.velocity_valid
    assert all(math.isnan(b.range) and not b.valid for b in out.beams)
    # a good state afterwards is measured again (immediate re-lock with these parameters)
    assert r.measure(truth([body()], cycle=3)).altitude_valid


def test_power_off_reads_no_return_and_mode_off():
    out = radar().measure(truth([body()], power=False))
    assert out.mode == "off" and not out.powered
    assert all(b.range == math.inf and not b.valid and not b.locked for b in out.beams)
    assert not out.altitude_valid and not out.velocity_valid


# ---------------------------------------------------------------- injected faults
def test_an_unpowered_output_is_the_constructors_and_shares_no_writable_array():
    """off() builds its output without the dataclass constructor: the same fields, in the
    same order, of the same types; fresh objects each call; boresights read-only (a
    consumer writing into one raises instead of changing the next cycle's)."""
    from edl_core.contract import RadarBeamOut, RadarOut
    from edl_core.names import RadarMode

    r = radar()
    a, b = r.off(7, 0.35), r.off(8, 0.40)
    want = RadarOut(
        7,
        0.35,
        False,
        RadarMode.OFF,
        [RadarBeamOut(i, d.copy()) for i, d in enumerate(r.p.beams)],
        detail="radar not powered",
    )
    assert list(vars(a)) == list(vars(want))
    for k, v in vars(want).items():
        got = vars(a)[k]
        if k == "beams":
            for gb, wb in zip(got, v, strict=True):
                assert list(vars(gb)) == list(vars(wb))
                assert {x: y for x, y in vars(gb).items() if x != "direction"} == {
                    x: y for x, y in vars(wb).items() if x != "direction"
                }
                assert gb.direction.tolist() == wb.direction.tolist()
        elif isinstance(v, np.ndarray):
            assert np.array_equal(got, v, equal_nan=True)
        else:
            assert type(got) is type(v), k
            assert got == v or (math.isnan(got) and math.isnan(v)), k
    assert a.beams[0] is not b.beams[0] and a.velocity is not b.velocity
    with pytest.raises(ValueError, match="read-only"):
        a.beams[0].direction[0] = 1.0
    a.velocity[0] = 1.0  # its own array
    assert math.isnan(b.velocity[0])


def test_injected_beam_lost_gives_no_return_on_that_beam_only():
    r = radar()
    tr = truth([body(pos=(0.0, 0.0, 1000.0))])
    r.set_injected([["b2", "radar_beam_lost", {"beam": 2}]])
    out = r.measure(tr)
    assert math.isinf(out.beams[2].range) and not out.beams[2].valid
    assert all(out.beams[i].valid for i in (0, 1, 3))
    assert out.altitude == pytest.approx(1000.0, abs=GEOM_TOL)  # three beams still solve
    r.set_injected([])  # cleared: the beam sees the ground again
    assert r.measure(truth([body(pos=(0.0, 0.0, 990.0))], cycle=2)).beams[2].valid


def test_injected_beam_stuck_holds_its_output_as_the_truth_moves():
    r = radar()
    first = r.measure(truth([body(pos=(0.0, 0.0, 1000.0))], cycle=1))
    r.set_injected([["s", "radar_beam_stuck", {"beam": 1}]])
    a = r.measure(truth([body(pos=(0.0, 0.0, 1000.0))], cycle=2)).beams[1].range
    b = r.measure(truth([body(pos=(0.0, 0.0, 900.0))], cycle=3))
    assert b.beams[1].range == a == pytest.approx(first.beams[1].range)
    assert b.beams[0].range == pytest.approx(900.0, abs=GEOM_TOL)


def test_injected_lock_on_the_heatshield_uses_the_faults_radius():
    h, below, aside = 1000.0, 300.0, 30.0  # 30 m aside: outside the beam for the real disk
    hs = _heatshield((aside, 0.0, h - below))
    r = radar()
    assert r.measure(truth([body(pos=(0.0, 0.0, h)), hs])).beams[0].target == "ground"
    r.set_injected([["big", "radar_lock_heatshield", {"radius": 40.0}]])
    b0 = r.measure(truth([body(pos=(0.0, 0.0, h)), hs], cycle=2)).beams[0]
    assert b0.target == "heatshield" and b0.range == pytest.approx(below, abs=1e-6)


def test_injected_power_loss_turns_the_radar_off_and_unknown_kinds_are_refused():
    r = radar()
    r.set_injected([["p", "radar_power_loss", {}]])
    out = r.measure(truth([body(pos=(0.0, 0.0, 1000.0))]))
    assert not out.powered and not out.altitude_valid
    with pytest.raises(ValueError, match="no injectable fault"):
        r.inject("x", "radar_explodes", True)
    with pytest.raises(ValueError, match="beam 7"):
        r.inject("x", "radar_beam_lost", True, {"beam": 7})


def test_the_bodies_checks_compiled_path_is_the_general_one():
    """scene.bad_body's compiled figures (contiguous float64 vectors) give the general
    path's verdicts and |q| to the last bit: random states, each with a NaN or an
    infinity put anywhere, and quaternions off unit length by around the tolerance."""
    rng = np.random.default_rng(11)
    for i in range(3000):
        arrs = [rng.normal(0, 10 ** rng.uniform(-3, 6), n) for n in (3, 3, 4, 3, 3)]
        q = arrs[2]
        q /= math.sqrt(float(q @ q))
        q *= 1.0 + rng.choice([0.0, 0.5, 1.0, 2.0]) * QUAT_NORM_TOL * rng.choice([-1, 1])
        if i % 3 == 0:
            j = rng.integers(5)
            arrs[j][rng.integers(arrs[j].shape[0])] = rng.choice([math.nan, math.inf, -math.inf])
        finite, qn = _body_figures(*arrs)
        xs = [x for a in arrs for x in a.tolist()]
        assert finite == all(map(math.isfinite, xs))
        want = norm(arrs[2])
        assert qn == want or (math.isnan(qn) and math.isnan(want))
