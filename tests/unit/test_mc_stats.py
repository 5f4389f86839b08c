"""The Monte Carlo report's statistics (edl_bench/mc_stats.py) against independent truths:
closed forms, binomial coverage computed here, known covariances."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from edl_bench import mc_stats as R
from edl_bench.constraints import load_constraints

CONF = 0.95


def test_percentile_convention_is_1_and_99():
    x = np.arange(0.0, 101.0)  # 0..100: the p-th percentile of this grid is p
    s = R.three_numbers(x)
    assert (s["low"], s["mean"], s["high"]) == (1.0, 50.0, 99.0)
    assert s["n"] == 101


def test_clopper_pearson_closed_forms():
    # k = 0: [0, 1 - (alpha/2)^(1/n)]; k = n: [(alpha/2)^(1/n), 1]
    for n in (5, 10, 2000):
        lo, hi = R.proportion_ci(0, n)
        assert lo == 0.0 and hi == pytest.approx(1 - 0.025 ** (1 / n), rel=1e-9)
        lo, hi = R.proportion_ci(n, n)
        assert hi == 1.0 and lo == pytest.approx(0.025 ** (1 / n), rel=1e-9)
    # the paper's 6 of 2000: 0.3 % inside its interval, which is about 0.11-0.65 %
    lo, hi = R.proportion_ci(6, 2000)
    assert lo < 0.003 < hi and lo == pytest.approx(0.0011, abs=0.0001)
    assert hi == pytest.approx(0.0065, abs=0.0001)


def test_percentile_interval_covers_by_the_binomial():
    """The distribution-free interval of the p-th percentile is [x_(l), x_(u)] with
    P(l <= B < u) >= 95 % for B ~ Bin(n, p): check the ranks it picked."""
    rng = np.random.default_rng(3)
    n = 2000
    x = np.sort(rng.standard_normal(n))
    for p in (0.01, 0.5, 0.99):
        lo, hi = R.quantile_ci(x, 100 * p)
        l_rank = int(np.searchsorted(x, lo)) + 1  # 1-based order statistics
        u_rank = int(np.searchsorted(x, hi)) + 1
        cover = stats.binom.cdf(u_rank - 1, n, p) - stats.binom.cdf(l_rank - 1, n, p)
        assert cover >= CONF - 1e-9, (p, l_rank, u_rank, cover)
        assert lo <= np.percentile(x, 100 * p) <= hi
    # too few cases to bound the 1st percentile from below
    lo, hi = R.quantile_ci(x[:50], 1.0)
    assert math.isnan(lo)


def test_mean_interval_near_the_normal_one():
    rng = np.random.default_rng(4)
    x = rng.normal(10.0, 2.0, 3000)
    lo, hi = R.mean_ci(x)
    half = 1.96 * x.std(ddof=1) / math.sqrt(len(x))
    assert lo == pytest.approx(x.mean() - half, abs=0.1 * half)
    assert hi == pytest.approx(x.mean() + half, abs=0.1 * half)
    assert all(math.isnan(v) for v in R.mean_ci([1.0, 1.0, 1.0]))


def test_dispersion_ellipse_of_a_known_covariance():
    rng = np.random.default_rng(5)
    C = np.array([[4.0e8, 1.0e8], [1.0e8, 1.0e8]])  # m^2
    P = rng.multivariate_normal([1000.0, -2000.0], C, 20000)
    _, _, ax = R.ellipse(P[:, 0], P[:, 1], 0.99)
    w = np.linalg.eigvalsh(C)
    k = math.sqrt(-2.0 * math.log(1 - 0.99))  # chi-square, 2 dof, closed form
    assert ax["major_m"] == pytest.approx(2 * k * math.sqrt(w[1]), rel=0.03)
    assert ax["minor_m"] == pytest.approx(2 * k * math.sqrt(w[0]), rel=0.03)
    assert ax["centre_east_m"] == pytest.approx(1000.0, abs=500.0)
    # 99 % of the points inside it
    d = P - P.mean(axis=0)
    m2 = np.einsum("ij,jk,ik->i", d, np.linalg.inv(np.cov(P.T)), d)
    assert np.mean(m2 <= k * k) == pytest.approx(0.99, abs=0.003)


def test_spearman_ranks_the_driver_first():
    rng = np.random.default_rng(6)
    a, b, c = rng.normal(size=(3, 500))
    y = np.exp(a) + 0.1 * b  # monotone in a: rank correlation near 1
    res = R.spearman({"a": a, "b": b, "c": c, "flat": np.ones(500)}, y)
    assert [r[0] for r in res][0] == "a" and res[0][1] > 0.95
    assert "flat" not in [r[0] for r in res]


def test_constraints_check_margins_and_status():
    cons = {c.name: c for c in load_constraints()}
    v = cons["touchdown_vertical_speed"]
    assert (v.lo, v.hi) == (1.4, 3.0)
    assert v.check({"final_vertical_velocity_mps": 2.5})[1:] == (pytest.approx(0.5), "ok")
    assert v.check({"final_vertical_velocity_mps": 1.2})[1:] == (pytest.approx(-0.2), "violated")
    assert v.check({})[2] == "n/a"
    h = cons["touchdown_horizontal_speed"]
    assert h.check({"final_horizontal_velocity_mps": 1.25})[1:] == (-0.25, "violated")
    # limits in the figure's unit although loaded in SI (deg -> rad -> deg)
    assert cons["deploy_total_aoa"].hi == pytest.approx(10.0, abs=1e-12)
    assert cons["radar_antenna_rate"].hi == pytest.approx(100.0, abs=1e-12)
