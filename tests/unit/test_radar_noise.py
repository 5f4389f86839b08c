"""Landing radar errors with noise on and a fixed seed: sample mean and standard deviation
of ranges, Doppler and the derived solution against the configured values.

Statistical tolerances: with N independent samples, the sample mean has standard error
sigma/sqrt(N) and the sample standard deviation sigma/sqrt(2(N-1)); every check allows
Z = 4 standard errors (a false failure about once in 16,000 for a fixed seed that already
passes); a model wrong by 4 standard errors (2.6 % of sigma for the std) fails.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from test_radar_model import RADAR_FILE, body, hanging, radar, sphere_range, truth

from radar_node.core import RadarParams

N = 12000  # samples (one fresh measurement per cycle)
Z = 4.0  # standard errors allowed
H = 1500.0  # [m] height of the antenna
V = np.array([2.0, -3.0, -55.0])  # [m/s] ENU velocity
TILT = math.radians(10.0)


def params() -> RadarParams:
    """The Phoenix file with visible biases (the file's nominal biases are zero)."""
    p = RadarParams.from_file(RADAR_FILE)
    e = replace(p.errors, range_bias=0.8, doppler_bias=-0.05)
    return replace(p, errors=e)


@pytest.fixture(scope="module")
def samples():
    p = params()
    r = radar(p, seed=12345)
    state = [body(pos=(0.0, 0.0, H), vel=V, q=hanging(TILT), p=p)]
    outs = [r.measure(truth(state, cycle=k)) for k in range(1, N + 41)]
    outs = [o for o in outs if o.altitude_valid]  # after the power-on acquisition
    assert len(outs) >= N
    return p, outs[:N]


def _check_mean_std(x: np.ndarray, mean: float, sigma: float, what: str) -> None:
    n = len(x)
    assert abs(x.mean() - mean) < Z * sigma / math.sqrt(n), what
    assert abs(x.std(ddof=1) - sigma) < Z * sigma / math.sqrt(2 * (n - 1)), what


def test_range_mean_is_truth_plus_bias_and_std_is_the_reported_sigma(samples):
    p, outs = samples
    e = p.errors
    true0 = sphere_range(H, TILT)  # the nadir beam, 10 deg off the vertical
    x = np.array([o.beams[0].range for o in outs])
    sigma = outs[0].beams[0].range_sigma
    # the reported sigma is the configured model: (floor + fraction r) and q^2 / 12
    expected_sigma = math.hypot(e.range_floor + e.range_fraction * true0, e.range_quantum / 12**0.5)
    assert sigma == pytest.approx(expected_sigma, rel=1e-12)
    _check_mean_std(x, true0 + e.range_bias, sigma, "range")
    # quantised to the output resolution
    assert np.allclose(x / e.range_quantum, np.round(x / e.range_quantum), atol=1e-6)


def test_doppler_mean_is_truth_plus_bias_and_std_is_the_reported_sigma(samples):
    p, outs = samples
    e = p.errors
    d0 = np.array([math.sin(TILT), 0.0, -math.cos(TILT)])  # nadir beam, ENU (hand-written)
    true0 = float(d0 @ V)
    x = np.array([o.beams[0].doppler_velocity for o in outs])
    sigma = outs[0].beams[0].doppler_sigma
    expected_sigma = math.hypot(
        e.doppler_floor + e.doppler_fraction * abs(true0), e.doppler_quantum / 12**0.5
    )
    assert sigma == pytest.approx(expected_sigma, rel=1e-12)
    _check_mean_std(x, true0 + e.doppler_bias, sigma, "doppler")


def test_beams_draw_independent_noise(samples):
    _, outs = samples
    a = np.array([o.beams[1].range for o in outs])
    b = np.array([o.beams[2].range for o in outs])
    # the correlation of independent samples has standard error 1/sqrt(N)
    assert abs(np.corrcoef(a, b)[0, 1]) < Z / math.sqrt(len(a))


def test_derived_altitude_sigma_matches_its_scatter(samples):
    """The range bias is common to the beams and not in the reported sigma: the altitude's
    mean is offset by it (times each beam's dh/dr ~ cos(nadir)); its scatter is sigma."""
    p, outs = samples
    h = np.array([o.altitude for o in outs])
    sigma = float(np.mean([o.altitude_sigma for o in outs]))
    # same geometry every sample: the sigma only moves with dh/dr at the measured range
    assert np.ptp([o.altitude_sigma for o in outs]) < 1e-5 * sigma
    # offset: between cos(30 deg) b and b (the beams lie 10 to 30 deg off the vertical)
    offset = h.mean() - H
    b = p.errors.range_bias
    assert math.cos(math.radians(30.0)) * b - Z * sigma / math.sqrt(len(h)) < offset
    assert offset < b + Z * sigma / math.sqrt(len(h))
    assert abs(h.std(ddof=1) - sigma) < Z * sigma / math.sqrt(2 * (len(h) - 1))


def test_derived_velocity_scatter_is_within_the_reported_per_axis_sigma(samples):
    """velocity_sigma is the largest per-axis 1-sigma; the worst axis must match it and the
    others lie below it. The mean is the truth in antenna axes plus the Doppler bias mapped
    through the least squares."""
    _, outs = samples
    v = np.array([o.velocity for o in outs])
    sigma = outs[0].velocity_sigma
    std = v.std(axis=0, ddof=1)
    se = Z * sigma / math.sqrt(2 * (len(v) - 1))
    assert abs(std.max() - sigma) < se
    assert np.all(std < sigma + se)


def test_one_beams_errors_at_once_are_the_four_separate_methods_bit_for_bit():
    """ErrorModel.beam (the measurement's path) against measure_range, range_sigma,
    measure_doppler and doppler_sigma, over ranges, speeds, rates (below, at and above the
    threshold) and draws; and geometry.altitude_and_slope against its two functions, with
    the tangent (disc = 0), beyond it and NaN."""
    from radar_node.geometry import altitude_and_slope, altitude_from_range, altitude_range_slope

    e = params().errors
    rng = np.random.default_rng(7)
    n = 0
    for r, d, w, z0, z1 in zip(
        rng.uniform(0.0, 12000.0, 3000), rng.normal(0.0, 60.0, 3000),
        rng.uniform(0.0, 1.5 * e.rate_threshold, 3000), rng.standard_normal(3000),
        rng.standard_normal(3000), strict=True,
    ):  # fmt: skip
        r, d, w, z0, z1 = float(r), float(d), float(w), float(z0), float(z1)
        want = (
            e.measure_range(r, w, z0), e.range_sigma(r, w),
            e.measure_doppler(d, w, z1), e.doppler_sigma(d, w),
        )  # fmt: skip
        got = e.beam(r, d, w, z0, z1)
        assert [x.hex() for x in got] == [x.hex() for x in want], (r, d, w)
        n += 1
    assert n == 3000
    R = 3.39e6
    cases = [
        (float(x), float(c))
        for x, c in zip(rng.uniform(0, 9000, 500), rng.uniform(-1, 1, 500), strict=True)
    ]
    cases += [(R, 0.0), (2 * R, 0.1), (math.nan, 0.5), (100.0, math.nan)]  # tangent, beyond
    for x, c in cases:
        got = altitude_and_slope(x, c, R)
        want = (altitude_from_range(x, c, R), altitude_range_slope(x, c, R))
        assert [v.hex() for v in got] == [v.hex() for v in want], (x, c)
