"""np.interp for one abscissa, on plain floats: the same arithmetic as numpy's (the slope
of the bracketing segment times the offset from its lower node, plus that node's value;
from the upper node if that gave NaN; the end values held outside), without the cost of
numpy's call on a scalar. tests/unit/test_fsw_fastpaths.py holds it equal to np.interp."""

from __future__ import annotations

import math
from bisect import bisect_right


def interp(x: float, xs: list[float], ys: list[float]) -> float:
    """np.interp(x, xs, ys) for increasing xs (two or more nodes), x a float."""
    if not x <= xs[-1]:  # above the table, or NaN
        return ys[-1] if x > xs[-1] else math.nan
    if x < xs[0]:
        return ys[0]
    if x == xs[-1]:
        return ys[-1]
    j = bisect_right(xs, x) - 1
    slope = (ys[j + 1] - ys[j]) / (xs[j + 1] - xs[j])
    f = slope * (x - xs[j]) + ys[j]
    if f != f:
        f = slope * (x - xs[j + 1]) + ys[j + 1]
        if f != f and ys[j] == ys[j + 1]:
            f = ys[j]
    return f
