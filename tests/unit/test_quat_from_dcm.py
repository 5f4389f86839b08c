"""edl_core.rotation.quat_from_dcm (Shepperd's method on Python floats) against the
all-numpy form it replaced, to the last bit: random rotations through each of the four
branches (the trace positive, and each diagonal element the largest), matrices off a
rotation by round-off, the identity and half turns, and matrices that are no rotation
(NaN, infinities, zero). Against
scipy's conversion within round-off, as an independent check that it is a rotation's
quaternion at all."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from edl_core.rotation import dcm_from_quat, quat_from_dcm


def numpy_form(R: np.ndarray) -> np.ndarray:
    """The function as it was written on numpy scalars."""
    R = np.asarray(R, dtype=float)
    tr = np.trace(R)
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = np.array(
            [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s]
        )
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = np.array(
            [0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s, (R[2, 1] - R[1, 2]) / s]
        )
    elif R[1, 1] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q = np.array(
            [(R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s, (R[0, 2] - R[2, 0]) / s]
        )
    else:
        s = 2.0 * np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q = np.array(
            [(R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s, (R[1, 0] - R[0, 1]) / s]
        )
    if q[3] < 0:
        q = -q
    return q / np.linalg.norm(q)


def _branch(R: np.ndarray) -> int:
    if np.trace(R) > 0:
        return 0
    d = np.diag(R)
    return 1 + int(np.argmax(d))


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def test_equals_the_numpy_form_to_the_last_bit_in_every_branch():
    rng = np.random.default_rng(21)
    seen = set()
    for _ in range(6000):
        R = Rotation.random(random_state=rng).as_matrix()
        if rng.random() < 0.3:  # off a rotation by round-off, as an integrated state is
            R = R + rng.normal(0.0, 1e-12, (3, 3))
        if rng.random() < 0.2:  # a transposed view (not C-contiguous), as views.py passes
            R = np.ascontiguousarray(R.T).T
        seen.add(_branch(R))
        assert _same(quat_from_dcm(R), numpy_form(R))
    assert seen == {0, 1, 2, 3}


@pytest.mark.parametrize(
    "R",
    [
        np.eye(3),
        np.diag([1.0, -1.0, -1.0]),  # half turns about x, y, z
        np.diag([-1.0, 1.0, -1.0]),
        np.diag([-1.0, -1.0, 1.0]),
        [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],  # a list, not an array
    ],
)
def test_special_matrices_equal_the_numpy_form(R):
    assert _same(quat_from_dcm(R), numpy_form(R))


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # numpy's form on NaN and inf
def test_no_rotation_gives_what_numpy_gives_not_an_error():
    for R in (
        np.full((3, 3), np.nan),
        np.diag([np.nan, 1.0, 1.0]),
        np.diag([np.inf, 0.5, 0.5]),
        np.diag([-np.inf, -np.inf, -np.inf]),
        np.zeros((3, 3)),
        np.diag([-3.0, -3.0, -3.0]),
    ):
        got, want = quat_from_dcm(R), numpy_form(R)
        assert np.array_equal(got, want, equal_nan=True), (R, got, want)


def test_is_the_rotation_s_quaternion():
    """Against scipy (an independent implementation): the same rotation, w >= 0."""
    rng = np.random.default_rng(5)
    for _ in range(500):
        q0 = Rotation.random(random_state=rng).as_quat()
        q = quat_from_dcm(dcm_from_quat(q0))
        assert q[3] >= 0.0
        assert math.isclose(float(np.linalg.norm(q)), 1.0, rel_tol=0, abs_tol=4e-16)
        assert min(np.abs(q - q0).max(), np.abs(q + q0).max()) < 1e-14


def test_a_matrix_of_another_shape_is_refused_by_name():
    for bad in (np.eye(4), np.ones(3), [[1.0, 0.0], [0.0, 1.0]]):
        with pytest.raises(ValueError, match="3x3"):
            quat_from_dcm(bad)
