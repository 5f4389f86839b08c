"""The terminal-descent control's compiled cycle (fsw_node.descent_kernel) against its
numpy form (DescentControl.update_numpy), bit for bit: duties, every diagnostic and the
state both carry, over random descents that pass through every law and branch (the
tip-up's drift and no-drift pushes, the gravity turn's tilt limit and its slow-speed
vertical, the constant-velocity horizontal limit and no vertical thrust, the slew limit,
the allocation's saturation, a NaN specific force), and the numpy sum and max the
kernel writes out, with signed zeros and NaNs."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from edl_core.names import FswPhase
from fsw_node.control import DescentControl, load_control
from fsw_node.descent_kernel import _np_max_min
from fsw_node.entry_kernel import numpy_sum
from fsw_node.nav_state import NavState

REPO = Path(__file__).resolve().parents[2]
PARAMS = load_control(REPO / "config" / "fsw" / "phoenix_control.yaml")


def _atan2_premise() -> bool:
    """numpy's scalar arctan2 is the C library's atan2 here (the kernel calls the latter)."""
    rng = np.random.default_rng(0)
    y, x = rng.normal(0, 1, 20000) * 10.0 ** rng.integers(-8, 3, 20000), rng.normal(0, 1, 20000)
    return all(float(np.arctan2(a, b)) == math.atan2(a, b) for a, b in zip(y, x, strict=True))


premise = pytest.mark.skipif(
    not _atan2_premise(), reason="numpy's arctan2 here is not the C library's atan2"
)


def _nav(rng, t: float, altitude: float, drift: float, speed: float) -> NavState:
    r = rng.normal(0, 1, 3)
    r *= (3.39e6 + altitude) / np.linalg.norm(r)
    q = Rotation.from_rotvec(rng.normal(0, 0.4, 3)).as_quat()
    up = np.array([-1.0, 0.0, 0.0]) + rng.normal(0, 0.15, 3)
    v = np.array([drift * rng.normal(), drift * rng.normal(), -speed])
    f = np.array([-rng.uniform(0.0, 9.0), rng.normal(0, 0.1), rng.normal(0, 0.1)])
    if rng.random() < 0.05:
        f[rng.integers(3)] = np.nan
    return NavState(
        t=t,
        r_mci=r,
        q_body_mci=q,
        w_body=rng.normal(0, 0.05, 3) * (10.0 if rng.random() < 0.1 else 1.0),
        f_body=f,
        altitude=altitude,
        v_enu=v,
        up_body=up,
        mass=float(rng.uniform(330, 410)) if rng.random() < 0.9 else math.nan,
        valid=True,
    )


def _same(a, b, where) -> None:
    """Equal values: arrays and floats to the bit (a float and a numpy float alike), the
    rest (a phase, a mode, a bool and a numpy bool alike) by ==."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        assert isinstance(a, np.ndarray) and isinstance(b, np.ndarray), (where, a, b)
        assert a.tobytes() == b.tobytes(), (where, a, b)
    elif isinstance(a, float):
        assert np.float64(a).tobytes() == np.float64(b).tobytes(), (where, a, b)
    else:
        assert a == b, (where, a, b)


@premise
@pytest.mark.parametrize("seed", range(6))
def test_the_compiled_cycle_is_the_numpy_form_to_the_bit(seed):
    rng = np.random.default_rng(seed)
    ker, ref = DescentControl(PARAMS), DescentControl(PARAMS)
    dt = 0.05
    phases = (
        [FswPhase.SEPARATED] * 5
        + [FswPhase.POWERED_DESCENT] * 260
        + [FswPhase.CONSTANT_VELOCITY] * 120
        + [FswPhase.LANDED] * 3
    )
    drift = 0.0 if seed == 1 else float(rng.uniform(0.5, 30.0))  # seed 1: no-drift tip-up
    laws = set()
    for k, phase in enumerate(phases):
        h = max(1100.0 - 4.0 * k, 1.0)
        speed = float(rng.choice([rng.uniform(0.0, 1.0), rng.uniform(2, 90)]))
        if seed == 2 and k % 3 == 0:
            h = 5.0  # at or below the gate: the planned deceleration is the hardest
        nav = _nav(rng, k * dt, h, drift, speed)
        if seed == 3 and phase == FswPhase.CONSTANT_VELOCITY and k % 4 == 0:
            nav.v_enu = np.array([30.0, -20.0, 40.0])  # climbing: no vertical thrust wanted
        duty_k, diag_k = ker.update(nav, phase, dt)
        duty_r, diag_r = ref.update_numpy(nav, phase, dt)
        laws.add(diag_r["mode"])
        assert list(diag_k) == list(diag_r), (k, list(diag_k), list(diag_r))
        for key in diag_r:
            _same(diag_k[key], diag_r[key], (k, key))
        assert np.array(duty_k).tobytes() == np.array(duty_r).tobytes(), k
        assert ker._st.tobytes() == ref._st.tobytes(), k
        assert ker.burned == ref.burned, k
    assert {"tip_up", "gravity_turn", "constant_velocity"} <= laws, laws


def test_numpys_sum_and_max_as_the_kernel_writes_them():
    """numpy_sum is numpy's sum of the duties (8 to 15 elements here); _np_max_min numpy's
    max and min,
    also of signed zeros (the later of equal values) and with NaNs anywhere."""
    rng = np.random.default_rng(9)
    for trial in range(3000):
        n = int(rng.integers(8, 16))
        a = rng.uniform(-1, 1, n) * 10.0 ** rng.integers(-6, 6, n)
        if trial % 5 == 0:
            a = np.where(rng.random(n) < 0.5, 0.0, -0.0)
        if trial % 7 == 0:
            a[rng.integers(n)] = np.nan
        s = numpy_sum(a)
        assert np.float64(s).tobytes() == np.float64(a.sum()).tobytes(), a
        hi, lo = _np_max_min(a)
        assert np.float64(hi).tobytes() == a.max().tobytes(), a
        assert np.float64(lo).tobytes() == a.min().tobytes(), a


@premise
def test_a_degenerate_state_gives_the_numpy_forms_nans_not_an_error():
    """A navigated position on the spin axis and a zero up vector divide by zero in the
    ENU frame: the numpy form gets NaNs (and warnings), and so must the kernel, which
    divides as numpy does, not as Python (ZeroDivisionError)."""
    ker, ref = DescentControl(PARAMS), DescentControl(PARAMS)
    for r, up in (([0.0, 0.0, 3.39e6], [-1.0, 0.0, 0.0]), ([3.39e6, 0.0, 0.0], [0.0, 0.0, 0.0])):
        nav = NavState(
            t=0.0, r_mci=np.array(r), w_body=np.zeros(3), f_body=np.zeros(3), altitude=500.0,
            v_enu=np.array([3.0, -2.0, -60.0]), up_body=np.array(up), mass=380.0, valid=True,
        )  # fmt: skip
        duty_k, diag_k = ker.update(nav, FswPhase.POWERED_DESCENT, 0.05)
        with np.errstate(all="ignore"):
            duty_r, diag_r = ref.update_numpy(nav, FswPhase.POWERED_DESCENT, 0.05)
        assert np.isnan(diag_r["pointing_error"]) and np.isnan(diag_k["pointing_error"])
        assert np.array(duty_k).tobytes() == np.array(duty_r).tobytes()
