"""edl_core.linalg: numpy's solve and inv of one small float64 system, without the wrapper,
give numpy's bits and numpy's errors."""

from __future__ import annotations

import numpy as np
import pytest

from edl_core import linalg


def _spd(rng, n):
    a = rng.standard_normal((n, n))
    return a @ a.T + n * np.eye(n) * rng.uniform(1e-6, 10.0)


@pytest.mark.parametrize("n", [1, 3, 9])
def test_the_same_bits_as_numpy(n):
    rng = np.random.default_rng(n)
    for _ in range(300):
        a = _spd(rng, n) * 10.0 ** rng.uniform(-8, 8)
        if rng.uniform() < 0.3:
            a = rng.standard_normal((n, n))  # not symmetric: the general solver either way
        b = rng.standard_normal(n) * 10.0 ** rng.uniform(-8, 8)
        assert linalg.solve(a, b).tobytes() == np.linalg.solve(a, b).tobytes()
        assert linalg.inv(a).tobytes() == np.linalg.inv(a).tobytes()


def test_a_singular_matrix_raises_numpys_error():
    z = np.array([[1.0, 2.0], [2.0, 4.0]])
    for f in (lambda: linalg.solve(z, np.ones(2)), lambda: linalg.inv(z)):
        with pytest.raises(np.linalg.LinAlgError, match="Singular matrix"):
            f()
    # and numpy's own, for the record: the same
    with pytest.raises(np.linalg.LinAlgError, match="Singular matrix"):
        np.linalg.solve(z, np.ones(2))


def test_nan_passes_through_as_in_numpy():
    a = np.array([[2.0, 0.0], [0.0, np.nan]])
    b = np.array([1.0, 1.0])
    assert np.array_equal(linalg.solve(a, b), np.linalg.solve(a, b), equal_nan=True)
    assert np.array_equal(linalg.inv(a), np.linalg.inv(a), equal_nan=True)


def test_other_inputs_go_through_numpy_itself():
    # a list, ints, a stack of matrices, a 2-D right-hand side: numpy converts or raises
    assert np.array_equal(linalg.solve([[2, 0], [0, 4]], [2, 4]), [1.0, 1.0])
    assert np.array_equal(linalg.inv(np.array([[2, 0], [0, 4]])), [[0.5, 0.0], [0.0, 0.25]])
    m = np.stack([np.eye(2), 2 * np.eye(2)])
    assert linalg.inv(m).shape == (2, 2, 2)
    assert linalg.solve(np.eye(2), np.ones((2, 3))).shape == (2, 3)
    with pytest.raises(np.linalg.LinAlgError, match="square"):
        linalg.inv(np.ones((2, 3)))
    with pytest.raises(ValueError):
        linalg.solve(np.eye(3), np.ones(2))
