"""The compiled entry-control cycle (fsw_node/entry_kernel.py) against the numpy form it
replaced, written out here as the reference: the same attitude errors and on-times to the
last bit over random states, cycle after cycle (carried pulse trains, the latched drag
mode), and at the edges (a zero error, a 180 deg error, a NaN). Bit for bit only where
numpy's BLAS sums as the kernel does (tests/unit/_fma_premise.py); within round-off
everywhere.

The one arithmetic the kernel does not take from numpy is libm's acos and atan2 for
numpy's own vectorised ones (they differ in the last bit in about 1 case in 10 on a CPU
with AVX-512); the reference uses libm too, so this test checks everything else.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from _fma_premise import bitwise
from scipy.spatial.transform import Rotation

from edl_core.rotation import cross, dcm_from_quat, norm
from fsw_node.control import EntryAttitudeControl, load_control
from fsw_node.control_entry import axis_rate_change
from fsw_node.control_model import rcs_on_times
from fsw_node.nav_state import NavState

REPO = Path(__file__).resolve().parents[2]
PARAMS = load_control(REPO / "config" / "fsw" / "phoenix_control.yaml")
DT = 0.05  # [s] the 20 Hz flight-software cycle


def ref_body_dcm(q):
    q = np.asarray(q, float)
    return dcm_from_quat(q / norm(q))


def ref_rotation_vector(R):
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = np.asarray(R, float).tolist()
    c = min(max(0.5 * ((r00 + r11) + r22 - 1.0), -1.0), 1.0)
    ang = math.acos(c)
    v = np.array([r21 - r12, r02 - r20, r10 - r01])
    s = norm(v)
    if s < 1e-12:
        if ang < 1e-6:
            return 0.5 * v
        A = 0.5 * (R + np.eye(3))
        k = int(np.argmax(np.diag(A)))
        axis = A[:, k] / np.sqrt(max(A[k, k], 1e-30))
        return axis / np.linalg.norm(axis) * ang
    return v / s * ang


def ref_pointing_error(x):
    d = x / norm(x)
    axis = np.array([0.0, -d[2], d[1]])
    s = norm(axis)
    ang = math.atan2(s, float(d[0]))
    if s < 1e-12:
        return np.zeros(3) if d[0] > 0 else np.array([0.0, np.pi, 0.0])
    return axis / s * ang


class RefControl:
    """EntryAttitudeControl as it was before it was compiled (numpy per operation)."""

    def __init__(self, ctl: EntryAttitudeControl):
        self.c = ctl
        self.R_hold = None
        self.in_atm = False
        self.target = np.full(3, np.nan)
        self.was_on = np.zeros(ctl.n, dtype=bool)
        self.pulses = self.firings = 0
        self.on_total = 0.0
        self.res = (
            np.array([min(g[0].torque, g[1].torque) for g in ctl.groups])
            * ctl.min_on
            / np.diag(ctl.J)
        )

    def error(self, nav):
        R = ref_body_dcm(nav.q_body_mci)
        if not self.in_atm:
            return ref_rotation_vector(R.T @ self.R_hold)
        v_air = np.asarray(nav.v_mci) - cross(self.c.omega_mars, nav.r_mci)
        return ref_pointing_error(R.T @ v_air)

    def update(self, nav, dt):
        c = self.c
        if self.R_hold is None:
            self.R_hold = ref_body_dcm(nav.q_body_mci)
        if not self.in_atm and norm(nav.f_body) > c.drag_threshold:
            self.in_atm = True
        theta = self.error(nav)
        w = np.asarray(nav.w_body, float)
        db, rdb = (c.db_atm, c.rate_db_atm) if self.in_atm else (c.db_vac, c.rate_db_vac)
        ths, ws, res, target = theta.tolist(), w.tolist(), self.res.tolist(), self.target.tolist()
        dw = [0.0, 0.0, 0.0]
        for i in range(3):
            if not math.isnan(target[i]):
                dw[i] = target[i] - ws[i]
                if abs(dw[i]) <= res[i]:
                    dw[i], target[i] = 0.0, math.nan
            if math.isnan(target[i]):
                dw[i] = axis_rate_change(ths[i], ws[i], db, rdb, c.drift)
                if abs(dw[i]) > res[i]:
                    target[i] = ws[i] + dw[i]
        self.target = np.array(target)
        on = rcs_on_times(np.diag(c.J) * np.array(dw), c.groups, c.n, dt, c.min_on)
        now = on > 0.0
        self.pulses += int(np.count_nonzero(now))
        self.firings += int(np.count_nonzero(now & ~self.was_on))
        self.was_on = now
        self.on_total += float(on.sum())
        return theta, [float(x) for x in on]


def _nav(rng, q, atm: bool) -> NavState:
    v = rng.normal(0.0, 3000.0, 3)
    return NavState(
        t=0.0,
        r_mci=rng.normal(0.0, 2.0e6, 3),
        v_mci=v,
        q_body_mci=q,
        w_body=rng.normal(0.0, 0.02, 3),
        f_body=(rng.normal(0.0, 5.0, 3) if atm else rng.normal(0.0, 0.005, 3)),
        valid=True,
    )


def _error_tol(theta: float) -> float:
    """[rad] round-off bound on a rotation vector of angle theta taken from a rotation
    matrix whose elements carry a few ulp: its axis comes from the antisymmetric part,
    sin(theta) times the axis, so a matrix error eps moves the vector by about
    eps (1 + theta / sin(theta)), large near a half turn. 16 of those: measured where
    numpy's BLAS does not fuse (an AMD EPYC: numpy plain, the kernel fused), the
    differences reach 4.7 of them (3.4e-13 rad at 3.139 rad), 2.0 for a pointing error."""
    s = math.sin(theta)
    ratio = 1.0 if theta < 1e-6 else (theta / s if s > 0.0 else math.inf)
    return 16.0 * np.finfo(float).eps * (1.0 + ratio)


def test_errors_agree_with_the_numpy_form_within_round_off():
    """On any machine: the kernel's attitude errors within round-off (_error_tol) of the
    numpy form's, over random states."""
    rng = np.random.default_rng(4)
    ctl = EntryAttitudeControl(PARAMS)
    ref = RefControl(ctl)
    for k in range(2000):
        nav = _nav(rng, Rotation.from_rotvec(rng.normal(0.0, 1.0, 3)).as_quat(), atm=k % 2 == 1)
        hold = Rotation.from_rotvec(rng.normal(0.0, 1.0, 3)).as_matrix()
        ctl.R_hold, ref.R_hold = hold, hold
        ctl.in_atmosphere = ref.in_atm = k % 2 == 1
        got, want = ctl.attitude_error(nav), ref.error(nav)
        tol = _error_tol(float(np.linalg.norm(want)))
        assert np.max(np.abs(np.asarray(got) - want)) <= tol, (k, got, want)


@bitwise
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_cycles_equal_the_numpy_form_to_the_last_bit(seed):
    """Sequences of 400 cycles from random states: a slowly turning attitude (so errors
    sit around the deadbands and pulse trains start, run and stop), drag sensed part of
    the way through (the latched mode switch). Every error and on-time equal exactly."""
    rng = np.random.default_rng(seed)
    ctl = EntryAttitudeControl(PARAMS)
    ref = RefControl(ctl)
    rot = Rotation.from_rotvec(rng.normal(0.0, 1.0, 3))
    step = Rotation.from_rotvec(rng.normal(0.0, 0.004, 3))
    n_fired = 0
    for k in range(400):
        rot = step * rot
        nav = _nav(rng, rot.as_quat(), atm=k > 150)
        theta_ref, on_ref = ref.update(nav, DT)
        on = ctl.update(nav, DT)
        assert on == on_ref, k
        assert ctl.last["attitude_error"].tolist() == theta_ref.tolist(), k
        n_fired += any(on)
    assert (ctl.pulses, ctl.firings, ctl.on_time_total) == (
        ref.pulses,
        ref.firings,
        ref.on_total,
    )
    assert ctl.in_atmosphere and n_fired > 0  # both modes flown, thrusters fired


@bitwise
def test_attitude_error_edges_equal_the_numpy_form():
    """Hold errors at zero, tiny, 90, near-180 and 180 deg about each axis and random
    axes; pointing errors along +x, -x and near them; a NaN attitude."""
    ctl = EntryAttitudeControl(PARAMS)
    ref = RefControl(ctl)
    rng = np.random.default_rng(7)
    axes = [np.eye(3)[i] for i in range(3)] + [rng.normal(size=3) for _ in range(5)]
    angles = [0.0, 1e-9, 1e-7, 1e-3, math.pi / 2, math.pi - 1e-7, math.pi - 1e-13, math.pi]
    for ax in axes:
        for a in angles:
            hold = Rotation.from_rotvec(ax / np.linalg.norm(ax) * a).as_matrix()
            ctl.R_hold = hold
            ref.R_hold = hold
            ctl.in_atmosphere, ref.in_atm = False, False
            nav = NavState(t=0.0, q_body_mci=np.array([0.0, 0.0, 0.0, 1.0]))
            got, want = ctl.attitude_error(nav), ref.error(nav)
            assert got.tolist() == want.tolist(), (ax, a)
    ctl.in_atmosphere = ref.in_atm = True
    for v in ([1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [-1.0, 1e-14, 0.0], [1.0, 1e-13, 1e-13]):
        nav = NavState(t=0.0, r_mci=np.zeros(3), v_mci=np.array(v))
        assert ctl.attitude_error(nav).tolist() == ref.error(nav).tolist(), v
    nav = NavState(t=0.0, q_body_mci=np.array([math.nan, 0.0, 0.0, 1.0]))
    ctl.in_atmosphere = ref.in_atm = False
    assert np.isnan(ctl.attitude_error(nav)).all() and np.isnan(ref.error(nav)).all()


def test_the_kernels_sum_is_numpys_up_to_128_elements():
    """entry_kernel.numpy_sum (the summed on-time) against np.sum itself, every length 1..128,
    magnitudes mixed so that the order of the additions shows in the result."""
    from fsw_node.entry_kernel import numpy_sum

    rng = np.random.default_rng(9)
    for n in range(1, 129):
        for _ in range(50):
            x = rng.standard_normal(n) * rng.choice([1.0, 1e8, 1e-8], n)
            assert numpy_sum(x) == float(np.sum(x)), n
