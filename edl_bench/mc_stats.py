"""The Monte Carlo report's statistics (edl_bench.mc_report): the paper's three numbers
with their confidence intervals, proportions, rank correlations and the dispersion ellipse,
and the results table's columns as arrays. Independent truths in tests/unit/test_mc_stats.py.
The conventions are the report's (its module doc)."""

from __future__ import annotations

import math
import warnings

import numpy as np
from scipy import stats

LOW_P, HIGH_P = 1.0, 99.0  # percentiles of "99 % low" and "99 % high" (see mc_report)
CONFIDENCE = 0.95
BOOTSTRAP_RESAMPLES = 2000
BOOTSTRAP_SEED = 20080525  # fixed: the same results give the same report


def finite(x) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    return a[np.isfinite(a)]


def mean_ci(x, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Bootstrap (BCa) interval of the mean; nan for fewer than 3 values or no spread."""
    x = finite(x)
    if len(x) < 3 or np.ptp(x) == 0.0:
        return math.nan, math.nan
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = stats.bootstrap(
            (x,),
            np.mean,
            confidence_level=confidence,
            n_resamples=BOOTSTRAP_RESAMPLES,
            method="BCa",
            rng=np.random.default_rng(BOOTSTRAP_SEED),
        )
    ci = res.confidence_interval
    return float(ci.low), float(ci.high)


def quantile_ci(x, p: float, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Distribution-free interval of the p-th percentile from the order statistics (nan
    where too few cases bound it: below about 300 cases for the 1st and 99th)."""
    x = finite(x)
    if len(x) < 2:
        return math.nan, math.nan
    res = stats.quantile_test(x, q=float(np.percentile(x, p)), p=p / 100.0)
    ci = res.confidence_interval(confidence_level=confidence)
    lo, hi = float(ci.low), float(ci.high)
    return (lo if math.isfinite(lo) else math.nan), (hi if math.isfinite(hi) else math.nan)


def proportion_ci(k: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Clopper-Pearson (exact) interval of a proportion k/n."""
    if n <= 0:
        return math.nan, math.nan
    ci = stats.binomtest(int(k), int(n)).proportion_ci(confidence, method="exact")
    return float(ci.low), float(ci.high)


def three_numbers(x) -> dict[str, float]:
    """99 % low, mean, 99 % high (see LOW_P, HIGH_P) with their intervals, and n."""
    x = finite(x)
    nan = math.nan
    if not len(x):
        return {
            "n": 0,
            "low": nan,
            "mean": nan,
            "high": nan,
            "low_ci": (nan, nan),
            "mean_ci": (nan, nan),
            "high_ci": (nan, nan),
        }
    return {
        "n": len(x),
        "low": float(np.percentile(x, LOW_P)),
        "mean": float(np.mean(x)),
        "high": float(np.percentile(x, HIGH_P)),
        "low_ci": quantile_ci(x, LOW_P),
        "mean_ci": mean_ci(x),
        "high_ci": quantile_ci(x, HIGH_P),
    }


def spearman(inputs: dict[str, np.ndarray], y) -> list[tuple[str, float, float, int]]:
    """(input, rho, p-value, n) of every input with a spread against y, |rho| first."""
    y = np.asarray(y, float)
    out = []
    for name, x in inputs.items():
        m = np.isfinite(x) & np.isfinite(y)
        if m.sum() < 3 or np.ptp(x[m]) == 0.0 or np.ptp(y[m]) == 0.0:
            continue
        res = stats.spearmanr(x[m], y[m])
        out.append((name, float(res.statistic), float(res.pvalue), int(m.sum())))
    return sorted(out, key=lambda t: -abs(t[1]))


def ellipse(east, north, prob: float = 0.99) -> tuple[np.ndarray, np.ndarray, dict] | None:
    """The `prob` dispersion ellipse of points (normal fit: mean and covariance, radius
    from the chi-square quantile with 2 degrees of freedom); (x, y, axes) or None."""
    e, n = np.asarray(east, float), np.asarray(north, float)
    m = np.isfinite(e) & np.isfinite(n)
    if m.sum() < 3:
        return None
    P = np.vstack([e[m], n[m]])
    mu, C = P.mean(axis=1), np.cov(P)
    w, V = np.linalg.eigh(C)
    w = np.clip(w, 0.0, None)
    k = math.sqrt(stats.chi2.ppf(prob, 2))
    th = np.linspace(0.0, 2 * math.pi, 181)
    pts = mu[:, None] + V @ (k * np.sqrt(w)[:, None] * np.vstack([np.cos(th), np.sin(th)]))
    major = V[:, 1]
    axes = {
        "major_m": 2 * k * math.sqrt(w[1]),
        "minor_m": 2 * k * math.sqrt(w[0]),
        "major_azimuth_deg": math.degrees(math.atan2(major[0], major[1])) % 180.0,
        "centre_east_m": float(mu[0]),
        "centre_north_m": float(mu[1]),
    }
    return pts[0], pts[1], axes


def columns(table) -> dict[str, np.ndarray]:
    out = {}
    for name in table.column_names:
        col = table.column(name)
        try:
            out[name] = col.to_numpy(zero_copy_only=False)
        except Exception:  # noqa: BLE001 - a column arrow cannot give numpy keeps its list
            out[name] = np.asarray(col.to_pylist(), dtype=object)
    return out


def num(c: dict, key: str) -> np.ndarray:
    if key not in c:
        return np.full(len(c["case"]), np.nan)
    v = c[key]
    try:
        return np.asarray([np.nan if x is None else float(x) for x in v], float)
    except (TypeError, ValueError):
        return np.full(len(v), np.nan)
