"""radar_node.solution.solve (its compiled kernel) and solve_numpy against the all-numpy
form they replaced, to the last bit on any machine (all make the same BLAS and LAPACK
calls; the kernel through edl_core.blas, the newer forms do their sums, maxima and
weights on floats): random beam sets with 0..4 valid beams, beams above the
horizon, zero sigmas (noise off), a NaN sigma, and beams that do not span three
dimensions. Against the closed form of the weighted mean and of a least-squares solve,
within round-off, as an independent check."""

from __future__ import annotations

import math

import numpy as np

from edl_core.contract import RadarBeamOut
from radar_node.geometry import altitude_from_range, altitude_range_slope
from radar_node.solution import MIN_GEOMETRY_SINGULAR_VALUE, Solution, solve, solve_numpy

R_G = 3.39e6  # [m]


def numpy_form(beams, cos_nadir, ground_radius) -> Solution:
    """solve() as it was written with numpy's reductions."""

    def weights(sigmas):
        if np.all(sigmas > 0.0):
            return 1.0 / sigmas**2, True
        return np.ones_like(sigmas), False

    s = Solution()
    good = [i for i, b in enumerate(beams) if b.valid]
    if not good:
        s.problems.append("no beam has a valid return")
        return s
    hs, sh = [], []
    for i in good:
        if cos_nadir[i] <= 0.0:
            continue
        h = altitude_from_range(beams[i].range, cos_nadir[i], ground_radius)
        slope = altitude_range_slope(beams[i].range, cos_nadir[i], ground_radius)
        if math.isfinite(h) and math.isfinite(slope):
            hs.append(h)
            sh.append(abs(slope) * beams[i].range_sigma)
    if hs:
        w, weighted = weights(np.array(sh))
        s.altitude = float(np.dot(w, hs) / np.sum(w))
        s.altitude_sigma = float(1.0 / math.sqrt(np.sum(w))) if weighted else 0.0
        s.altitude_valid = True
    else:
        s.problems.append("no valid beam points below the horizon")
    if len(good) < 3:
        s.problems.append(f"velocity needs 3 valid beams, {len(good)} valid")
        return s
    D = np.array([beams[i].direction for i in good])
    if float(np.linalg.svd(D, compute_uv=False)[-1]) < MIN_GEOMETRY_SINGULAR_VALUE:
        s.problems.append("valid beams do not span three dimensions")
        return s
    y = np.array([beams[i].doppler_velocity for i in good])
    w, weighted = weights(np.array([beams[i].doppler_sigma for i in good]))
    N = D.T @ (w[:, None] * D)
    s.velocity = np.linalg.solve(N, D.T @ (w * y))
    s.velocity_sigma = float(math.sqrt(np.max(np.diag(np.linalg.inv(N))))) if weighted else 0.0
    s.velocity_valid = True
    return s


def _beams(rng, kind: int):
    n = 4
    D = rng.normal(0.0, 1.0, (n, 3)) + [0.0, 0.0, 3.0]
    if kind == 1:  # all in one plane: no 3-D span
        D[:, 2] = 0.0
        D[:, 0] += 2.0
    D /= np.linalg.norm(D, axis=1)[:, None]
    beams, cos = [], np.empty(n)
    for i in range(n):
        b = RadarBeamOut(i, D[i])
        b.valid = bool(rng.random() < 0.85)
        b.range = float(rng.uniform(20.0, 3000.0))
        b.range_sigma = float(rng.choice([0.0, rng.uniform(0.01, 5.0)])) if kind != 2 else 0.5
        b.doppler_velocity = float(rng.normal(0.0, 60.0))
        b.doppler_sigma = float(rng.uniform(0.01, 1.0)) if kind != 3 else 0.0
        if kind == 4 and i == 2:
            b.range_sigma = b.doppler_sigma = math.nan
        beams.append(b)
        cos[i] = float(rng.uniform(-0.2, 1.0))  # some above the horizon
    return beams, cos


def _bits(x) -> bytes:
    return np.asarray(x, dtype=float).tobytes()


def test_solve_equals_the_numpy_form_to_the_last_bit():
    rng = np.random.default_rng(17)
    seen = {"alt": 0, "vel": 0, "no_span": 0, "noise_off": 0}
    for k in range(4000):
        beams, cos = _beams(rng, k % 5)
        want = numpy_form(beams, cos, R_G)
        for got in (solve(beams, cos, R_G), solve_numpy(beams, cos, R_G)):
            for f in ("altitude", "altitude_sigma", "velocity", "velocity_sigma"):
                assert _bits(getattr(got, f)) == _bits(getattr(want, f)), (k, f)
            assert (got.altitude_valid, got.velocity_valid) == (
                want.altitude_valid,
                want.velocity_valid,
            )
            assert got.problems == want.problems
        seen["alt"] += got.altitude_valid
        seen["vel"] += got.velocity_valid
        seen["no_span"] += "span" in " ".join(got.problems)
        seen["noise_off"] += got.velocity_valid and got.velocity_sigma == 0.0
    assert all(v > 50 for v in seen.values()), seen


def test_solve_is_the_weighted_mean_and_the_least_squares_velocity():
    """Closed forms: the altitude is the inverse-variance mean of the beams' heights, the
    velocity the weighted least-squares solution of d_i . v = doppler_i."""
    rng = np.random.default_rng(3)
    for _ in range(300):
        beams, cos = _beams(rng, 0)
        for b in beams:
            b.valid, b.range_sigma = True, float(rng.uniform(0.1, 2.0))
        cos = np.abs(cos) + 0.1
        got = solve(beams, cos, R_G)
        h = [altitude_from_range(b.range, c, R_G) for b, c in zip(beams, cos, strict=True)]
        sig = [
            abs(altitude_range_slope(b.range, c, R_G)) * b.range_sigma
            for b, c in zip(beams, cos, strict=True)
        ]
        wts = [1.0 / s**2 for s in sig]
        mean = sum(w * x for w, x in zip(wts, h, strict=True)) / sum(wts)
        assert math.isclose(got.altitude, mean, rel_tol=1e-12, abs_tol=1e-9)
        assert math.isclose(got.altitude_sigma, sum(wts) ** -0.5, rel_tol=1e-12)
        D = np.array([b.direction for b in beams])
        W = np.sqrt([1.0 / b.doppler_sigma**2 for b in beams])
        v, *_ = np.linalg.lstsq(W[:, None] * D, W * [b.doppler_velocity for b in beams])
        assert np.allclose(got.velocity, v, rtol=1e-10, atol=1e-9)
