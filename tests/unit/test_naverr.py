"""The navigation error of the report (edl_bench.naverr): its batched form against the
per-cycle form it replaced (kept here as the reference), on random states; the batched
rotation matrices it is built on (edl_core.rotation.dcms_from_quats) against the
per-quaternion ones to the last bit, and against scipy's."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from edl_bench.naverr import nav_errors
from edl_core.rotation import dcm_from_quat, dcms_from_quats

# Both forms evaluate the same formulas; the sums run in another order (einsum against
# the matrix products), so they agree to rounding, about 1e-16 relative. The attitude's
# angle is acos of (trace - 1) / 2: near a zero angle a rounding of 1e-16 in the trace
# moves it by up to sqrt(2e-16) rad, 8e-7 deg. Hence 1e-12 relative for the others and
# 2e-6 deg for the angle.
REL, ATT_DEG = 1e-12, 2e-6


def nav_error_per_cycle(
    nav,
    r_cg: np.ndarray,
    v_cg: np.ndarray,
    q: np.ndarray,
    w: np.ndarray,
    lever: np.ndarray,
    omega: float,
    ground_radius: float,
) -> dict:
    """The errors of one NavSolution, as edl_bench.naverr formed them cycle by cycle
    before its batched form (the reference here)."""
    R = dcm_from_quat(q)
    r = r_cg + R @ lever
    v = v_cg + R @ np.cross(w, lever)
    spin = np.array([0.0, 0.0, omega])
    up = r / np.linalg.norm(r)
    r_nav, v_nav = np.asarray(nav.position, float), np.asarray(nav.velocity, float)
    dv = (v_nav - np.cross(spin, r_nav)) - (v - np.cross(spin, r))
    dvv = float(dv @ up)
    dR = dcm_from_quat(np.asarray(nav.orientation, float)) @ R.T
    att = math.degrees(math.acos(np.clip(0.5 * (np.trace(dR) - 1.0), -1.0, 1.0)))
    return {
        "t": float(nav.t),
        "altitude_true_m": float(np.linalg.norm(r) - ground_radius),
        "position_m": float(np.linalg.norm(r_nav - r)),
        "altitude_m": float(nav.altitude - (np.linalg.norm(r) - ground_radius)),
        "vertical_velocity_mps": dvv,
        "horizontal_velocity_mps": float(np.linalg.norm(dv - dvv * up)),
        "attitude_deg": att,
        "altitude_sigma_m": float(nav.altitude_sigma),
    }


def _unit(rng, n, d):
    x = rng.normal(size=(n, d))
    return x / np.linalg.norm(x, axis=1)[:, None]


def test_the_batched_errors_are_the_per_cycle_ones():
    rng = np.random.default_rng(7)
    n = 200
    radius = 3.39e6 + rng.uniform(-5e3, 5e3, n)  # [m] a ground sphere about Mars'
    r_cg = _unit(rng, n, 3) * (radius + rng.uniform(0.0, 1.3e5, n))[:, None]
    v_cg = rng.normal(0.0, 3e3, (n, 3))
    q = _unit(rng, n, 4)
    w = rng.normal(0.0, 0.3, (n, 3))
    lever = rng.normal(0.0, 1.0, (n, 3))
    # the navigation near the truth (small errors: the angle's hard case), and some far
    q_nav = q + rng.normal(0.0, 1e-5, (n, 4)) * (1 + 1e4 * (rng.uniform(size=n) < 0.2))[:, None]
    q_nav /= np.linalg.norm(q_nav, axis=1)[:, None]
    navs = [
        SimpleNamespace(
            t=float(i),
            position=r_cg[i] + rng.normal(0.0, 50.0, 3),
            velocity=v_cg[i] + rng.normal(0.0, 2.0, 3),
            orientation=q_nav[i],
            altitude=float(np.linalg.norm(r_cg[i]) - radius[i] + rng.normal(0.0, 30.0)),
            altitude_sigma=float(rng.uniform(1.0, 100.0)),
        )
        for i in range(n)
    ]
    omega = 7.088e-5  # [rad/s] Mars' rotation, about
    got = nav_errors(navs, r_cg, v_cg, q, w, lever, omega, radius)
    assert len(got) == n
    for i in range(n):
        want = nav_error_per_cycle(
            navs[i], r_cg[i], v_cg[i], q[i], w[i], lever[i], omega, radius[i]
        )
        assert got[i].keys() == want.keys()
        for k, x in want.items():
            tol = ATT_DEG if k == "attitude_deg" else REL * max(1.0, abs(x))
            assert got[i][k] == pytest.approx(x, abs=tol), (i, k)
    assert nav_errors([], *(np.empty((0, 3)),) * 2, np.empty((0, 4)), *(np.empty((0, 3)),) * 2,
                      omega, np.empty(0)) == []  # fmt: skip


def test_the_batched_rotation_matrices_are_each_quaternion_s_to_the_last_bit():
    q = _unit(np.random.default_rng(3), 500, 4)
    R = dcms_from_quats(q)
    assert R.shape == (500, 3, 3)
    for i in range(len(q)):
        assert np.array_equal(R[i], dcm_from_quat(q[i])), i
    # scipy (scalar-last too) as an independent check that they are the rotations
    assert np.allclose(R, Rotation.from_quat(q).as_matrix(), rtol=0.0, atol=1e-14)


def test_known_errors_are_reported_as_they_were_made():
    """An independent check of the formulas: a navigation made from the truth with known
    errors (10 m up, 2 m/s up and 3 m/s across, the attitude turned by 1 deg, the
    altitude 10 m high), the IMU point formed with scipy's rotation, on a still planet
    (omega 0: no W x r terms). Each error comes back to rounding: 1e-9 of its size, 1e-6
    for the altitude (a difference of two heights of up to 1e5 m) and the angle (an acos
    near 1)."""
    rng = np.random.default_rng(11)
    n = 20
    radius = np.full(n, 3.39e6)
    r_cg = _unit(rng, n, 3) * (radius + rng.uniform(1e3, 1e5, n))[:, None]
    v_cg = rng.normal(0.0, 1e3, (n, 3))
    q = _unit(rng, n, 4)
    w = rng.normal(0.0, 0.2, (n, 3))
    lever = rng.normal(0.0, 1.0, (n, 3))
    rot = Rotation.from_quat(q)
    r_imu = r_cg + rot.apply(lever)
    v_imu = v_cg + rot.apply(np.cross(w, lever))
    up = r_imu / np.linalg.norm(r_imu, axis=1)[:, None]
    across = np.cross(up, _unit(rng, n, 3))
    across /= np.linalg.norm(across, axis=1)[:, None]
    turn = Rotation.from_rotvec(_unit(rng, n, 3) * math.radians(1.0))
    q_nav = (turn * rot).as_quat()  # body -> MCI, then turned by 1 deg in MCI
    alt_true = np.linalg.norm(r_imu, axis=1) - radius
    navs = [
        SimpleNamespace(
            t=float(i),
            position=r_imu[i] + 10.0 * up[i],
            velocity=v_imu[i] + 2.0 * up[i] + 3.0 * across[i],
            orientation=q_nav[i],
            altitude=float(alt_true[i] + 10.0),
            altitude_sigma=1.0,
        )
        for i in range(n)
    ]
    got = nav_errors(navs, r_cg, v_cg, q, w, lever, 0.0, radius)
    for i, e in enumerate(got):
        assert e["altitude_true_m"] == pytest.approx(alt_true[i], rel=1e-9)
        assert e["position_m"] == pytest.approx(10.0, rel=1e-9)
        assert e["altitude_m"] == pytest.approx(10.0, rel=1e-6)  # 10 m of a 1e5 m altitude
        assert e["vertical_velocity_mps"] == pytest.approx(2.0, rel=1e-9)
        assert e["horizontal_velocity_mps"] == pytest.approx(3.0, rel=1e-9)
        assert e["attitude_deg"] == pytest.approx(1.0, rel=1e-6)
