"""Derived radar solution: altitude above ground and antenna-frame velocity from the beams.

Altitude: every valid beam pointing below the local horizontal gives a height through
`altitude_from_range` (its range, and its angle from the local vertical from the antenna
attitude); the heights are averaged with weights 1/sigma_h^2, sigma_h = |dh/dr| sigma_r,
and the altitude sigma is that of the weighted mean, (sum 1/sigma_h^2)^-1/2.

Velocity: the Doppler of beam i is d_i . v (d_i its unit boresight in antenna axes, v the
antenna's ground-relative velocity in antenna axes, positive closing); with three or more
valid beams spanning three dimensions v is the weighted least-squares solution, and its
sigma is the largest per-axis 1-sigma of the solution covariance (D^T W D)^-1.

When the sigmas are zero (noise off) the weights are equal and the sigmas reported zero.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from edl_core import linalg
from edl_core.contract import RadarBeamOut

from .geometry import altitude_and_slope

# Numerical conditioning (not physical): the smallest singular value of the stacked unit
# beam directions below which three or more beams do not span three dimensions.
MIN_GEOMETRY_SINGULAR_VALUE = 1e-3


@dataclass
class Solution:
    altitude: float = math.nan
    altitude_sigma: float = math.nan
    altitude_valid: bool = False
    velocity: np.ndarray = field(default_factory=lambda: np.full(3, math.nan))
    velocity_sigma: float = math.nan
    velocity_valid: bool = False
    problems: list[str] = field(default_factory=list)


def _weights(sigmas: list[float]) -> tuple[np.ndarray, bool]:
    """Inverse-variance weights, or equal weights if any sigma is zero (noise off)."""
    if all(x > 0.0 for x in sigmas):  # as np.all(sigmas > 0.0): a NaN is not > 0
        return np.array([1.0 / (x * x) for x in sigmas]), True  # numpy's 1.0 / sigmas**2
    return np.ones(len(sigmas)), False


def _sum(w: np.ndarray) -> float:
    """np.sum(w) of a short vector: numpy adds fewer than 8 elements left to right."""
    if w.shape[0] >= 8:
        return float(np.sum(w))
    total = 0.0
    for x in w.tolist():
        total += x
    return total


def _max(xs: list[float]) -> float:
    """np.max of a short list: a NaN anywhere wins."""
    m = xs[0]
    for x in xs[1:]:
        if x > m or x != x:
            m = x
    return m


_SVD_CACHE: dict[bytes, float] = {}


def _smallest_singular_value(D: np.ndarray) -> float:
    """np.linalg.svd(D)'s smallest singular value, kept per D (the beams' boresights are
    fixed: the valid subsets of one radar are a handful of matrices)."""
    key = D.tobytes() + bytes(D.shape)
    v = _SVD_CACHE.get(key)
    if v is None:
        if len(_SVD_CACHE) > 256:  # a bound for the long-lived process of many radars
            _SVD_CACHE.clear()
        v = _SVD_CACHE[key] = float(np.linalg.svd(D, compute_uv=False)[-1])
    return v


def solve(beams: list[RadarBeamOut], cos_nadir: np.ndarray, ground_radius: float) -> Solution:
    """Altitude and velocity from the valid beams; `cos_nadir[i]` is the cosine of beam i's
    angle from the local downward vertical when it measured."""
    s = Solution()
    good = [i for i, b in enumerate(beams) if b.valid]
    if not good:
        s.problems.append("no beam has a valid return")
        return s
    hs, sh = [], []
    for i in good:
        if cos_nadir[i] <= 0.0:
            continue
        h, slope = altitude_and_slope(beams[i].range, cos_nadir[i], ground_radius)
        if math.isfinite(h) and math.isfinite(slope):
            hs.append(h)
            sh.append(abs(slope) * beams[i].range_sigma)
    if hs:
        w, weighted = _weights(sh)
        sw = _sum(w)
        s.altitude = float(np.dot(w, hs)) / sw
        s.altitude_sigma = 1.0 / math.sqrt(sw) if weighted else 0.0
        s.altitude_valid = True
    else:
        s.problems.append("no valid beam points below the horizon")
    if len(good) < 3:
        s.problems.append(f"velocity needs 3 valid beams, {len(good)} valid")
        return s
    D = np.array([beams[i].direction for i in good])
    if _smallest_singular_value(D) < MIN_GEOMETRY_SINGULAR_VALUE:
        s.problems.append("valid beams do not span three dimensions")
        return s
    y = np.array([beams[i].doppler_velocity for i in good])
    w, weighted = _weights([beams[i].doppler_sigma for i in good])
    N = D.T @ (w[:, None] * D)
    s.velocity = linalg.solve(N, D.T @ (w * y))
    if weighted:
        Ni = linalg.inv(N)
        s.velocity_sigma = math.sqrt(_max([Ni[0, 0], Ni[1, 1], Ni[2, 2]]))
    else:
        s.velocity_sigma = 0.0
    s.velocity_valid = True
    return s
