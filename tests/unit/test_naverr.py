"""The navigation error of the report (edl_bench.naverr): the batched form, which the
report uses, against the per-cycle form it replaced, on random states; the batched
rotation matrices it is built on (edl_core.rotation.dcms_from_quats) against the
per-quaternion ones to the last bit, and against scipy's."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from edl_bench.naverr import nav_error, nav_errors
from edl_core.rotation import dcm_from_quat, dcms_from_quats

# Both forms evaluate the same formulas; the sums run in another order (einsum against
# the matrix products), so they agree to rounding, about 1e-16 relative. The attitude's
# angle is acos of (trace - 1) / 2: near a zero angle a rounding of 1e-16 in the trace
# moves it by up to sqrt(2e-16) rad, 8e-7 deg. Hence 1e-12 relative for the others and
# 2e-6 deg for the angle.
REL, ATT_DEG = 1e-12, 2e-6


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
        want = nav_error(navs[i], r_cg[i], v_cg[i], q[i], w[i], lever[i], omega, radius[i])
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
