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

`solve` computes both in one compiled call (`solution_kernel`: the same operations as
`solve_numpy`, numpy's products through its own BLAS and LAPACK, edl_core.blas, so the same
bits; tests/unit/test_radar_solution.py holds the two equal). A radar of 8 beams or more
(numpy sums 8 or more weights pairwise) takes `solve_numpy` itself.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from edl_core import blas, linalg
from edl_core.contract import RadarBeamOut
from edl_core.jit import njit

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


@njit
def _weights_into(sig: np.ndarray, w: np.ndarray) -> bool:
    """_weights into w: inverse variances if every sigma is > 0, else ones."""
    n = sig.shape[0]
    for i in range(n):
        if not sig[i] > 0.0:
            for j in range(n):
                w[j] = 1.0
            return False
    for i in range(n):
        w[i] = 1.0 / (sig[i] * sig[i])
    return True


@njit
def solution_kernel(
    valid: np.ndarray,
    rng: np.ndarray,
    rsig: np.ndarray,
    cos_nadir: np.ndarray,
    ground_radius: float,
    D: np.ndarray,
    dop: np.ndarray,
    dsig: np.ndarray,
    velocity: bool,
    out: np.ndarray,
    v: np.ndarray,
) -> int:
    """solve_numpy's arithmetic: the altitude from the valid beams below the horizon into
    out[0:3] (altitude, sigma, 1.0 if any), and when `velocity` (three or more valid
    beams spanning three dimensions: D their directions, dop and dsig their Dopplers and
    sigmas) the least-squares velocity into v and its sigma into out[3]. Returns LAPACK's
    info (not 0: numpy's LinAlgError)."""
    n = valid.shape[0]
    hs, sh = np.empty(n), np.empty(n)
    m = 0
    for i in range(n):
        if not valid[i] or cos_nadir[i] <= 0.0:
            continue
        h, slope = altitude_and_slope(rng[i], cos_nadir[i], ground_radius)
        if math.isfinite(h) and math.isfinite(slope):
            hs[m], sh[m] = h, abs(slope) * rsig[i]
            m += 1
    out[2] = 0.0
    if m:
        w = np.empty(m)
        weighted = _weights_into(sh[:m], w)
        sw = 0.0
        for i in range(m):  # numpy's sum of fewer than 8: left to right
            sw += w[i]
        out[0] = blas.dot(m, w, hs[:m].copy()) / sw
        out[1] = 1.0 / math.sqrt(sw) if weighted else 0.0
        out[2] = 1.0
    if not velocity:
        return 0
    k = D.shape[0]
    w = np.empty(k)
    weighted = _weights_into(dsig, w)
    WD, wy = np.empty((k, 3)), np.empty(k)
    for i in range(k):
        wy[i] = w[i] * dop[i]
        for j in range(3):
            WD[i, j] = w[i] * D[i, j]
    N = np.empty((3, 3))
    blas.gemm_tn(D, WD, N)  # D.T @ (w[:, None] * D)
    blas.vecmat(wy, D, v)  # D.T @ (w * y)
    info = blas.gesv(N.copy(), v)
    if info != 0:
        return info
    if weighted:
        Ni = np.zeros((3, 3))
        for i in range(3):
            Ni[i, i] = 1.0
        info = blas.gesv(N, Ni)
        if info != 0:
            return info
        mx = Ni[0, 0]
        for x in (Ni[1, 1], Ni[2, 2]):  # _max: a NaN anywhere wins
            if x > mx or x != x:
                mx = x
        out[3] = math.sqrt(mx)
    else:
        out[3] = 0.0
    return 0


def solve(beams: list[RadarBeamOut], cos_nadir: np.ndarray, ground_radius: float) -> Solution:
    """Altitude and velocity from the valid beams; `cos_nadir[i]` is the cosine of beam i's
    angle from the local downward vertical when it measured (solve_numpy's figures, in one
    compiled call)."""
    if len(beams) >= 8:
        return solve_numpy(beams, cos_nadir, ground_radius)
    s = Solution()
    good = [i for i, b in enumerate(beams) if b.valid]
    if not good:
        s.problems.append("no beam has a valid return")
        return s
    vel = len(good) >= 3
    D = np.array([beams[i].direction for i in good]) if vel else _NO_D
    if vel and _smallest_singular_value(D) < MIN_GEOMETRY_SINGULAR_VALUE:
        vel = False
        spans = False
    else:
        spans = True
    out, v = np.zeros(4), np.full(3, math.nan)
    info = solution_kernel(
        np.array([b.valid for b in beams], dtype=np.bool_),
        np.array([b.range for b in beams], dtype=float),
        np.array([b.range_sigma for b in beams], dtype=float),
        np.ascontiguousarray(cos_nadir, dtype=float),
        float(ground_radius),
        D,
        np.array([beams[i].doppler_velocity for i in good], dtype=float),
        np.array([beams[i].doppler_sigma for i in good], dtype=float),
        vel,
        out,
        v,
    )
    if info:
        raise np.linalg.LinAlgError("Singular matrix")  # numpy's own error
    if out[2]:
        s.altitude, s.altitude_sigma, s.altitude_valid = float(out[0]), float(out[1]), True
    else:
        s.problems.append("no valid beam points below the horizon")
    if len(good) < 3:
        s.problems.append(f"velocity needs 3 valid beams, {len(good)} valid")
    elif not spans:
        s.problems.append("valid beams do not span three dimensions")
    else:
        s.velocity, s.velocity_sigma, s.velocity_valid = v, float(out[3]), True
    return s


_NO_D = np.zeros((0, 3))


def solve_numpy(beams: list[RadarBeamOut], cos_nadir: np.ndarray, ground_radius: float) -> Solution:
    """solve's figures with numpy (the form the kernel reproduces, and the one of radars of
    8 or more beams)."""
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
