"""np.linalg.solve and np.linalg.inv of one small float64 system, without the wrapper's
type machinery: the same LAPACK routines numpy calls (its `_umath_linalg` gufuncs, the
float64 signature), under the same floating-point error state, so the same bits, the same
LinAlgError on a singular matrix and the same NaN passing through.

Why: on the 1x1 and 3x3 systems of the navigation filter and the radar solution, numpy's
wrapper (array conversion, the stacked-square and common-type checks, the result cast)
costs about as much again as the solve; four to six of these run every radar cycle.

The callers pass float64 arrays: `a` square (n, n), `b` of shape (n,). Anything else goes
through numpy's own function, which converts or raises as it always did.
`tests/unit/test_linalg.py` holds the results equal to numpy's bit for bit and the errors
the same.
"""

from __future__ import annotations

import numpy as np
from numpy.linalg import LinAlgError
from numpy.linalg import _umath_linalg as _lapack  # what np.linalg.solve and inv call


def _singular(err, flag) -> None:
    raise LinAlgError("Singular matrix")  # numpy's own message


def _lapack_errors() -> np.errstate:
    """The error state numpy.linalg runs its gufuncs under: a singular matrix raises."""
    quiet = {"over": "ignore", "divide": "ignore", "under": "ignore"}
    return np.errstate(call=_singular, invalid="call", **quiet)


def _plain(a) -> bool:
    return (
        type(a) is np.ndarray
        and a.dtype == np.float64
        and a.ndim == 2
        and a.shape[0] == a.shape[1]
        and a.shape[0] > 0
    )


def solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """np.linalg.solve(a, b) for a float64 (n, n) matrix and a float64 (n,) vector."""
    if not (
        _plain(a) and type(b) is np.ndarray and b.dtype == np.float64 and b.shape == a.shape[:1]
    ):
        return np.linalg.solve(a, b)
    with _lapack_errors():
        return _lapack.solve1(a, b, signature="dd->d")


def inv(a: np.ndarray) -> np.ndarray:
    """np.linalg.inv(a) for a float64 (n, n) matrix."""
    if not _plain(a):
        return np.linalg.inv(a)
    with _lapack_errors():
        return _lapack.inv(a, signature="d->d")
