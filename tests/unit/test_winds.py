"""Wind tables (config/winds/): lookup, the shear suite, the representative profiles.

Winds are (east, north) [m/s] in the site ENU frame against altitude above ground [m].
Each tolerance is named with its reason.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest
import yaml

from edl_core.params import ParameterError, read_yaml
from sim_node.winds import Winds

ROOT = Path(__file__).resolve().parents[2]
WIND = ROOT / "config" / "winds"
SHEARS = {"shear_4km": 4000.0, "shear_3km": 3000.0, "shear_2km": 2000.0, "shear_1km": 1000.0}
MODELS = ("tke", "les", "pedlam")
GENERATED = (*SHEARS, *MODELS)
ALL = ("calm", *GENERATED)

# Interpolation round-off on values of order 20 m/s.
ROUNDOFF = 1e-12
# The files carry 3 decimals: one rounding unit, plus a little for FFT last-bit differences
# between machines when the generator is re-run.
ROUNDING = 1.5e-3  # [m/s]
SHEAR_SPEED = 20.0  # [m/s] "robust to wind shears of 20 m/s" (paper, sec. VII)
# The paper's capsule settles within ~250 m after the shear; a ramp shorter than that keeps
# the shear a near-step for the system, as its ~30 deg transient implies.
SETTLING_DISTANCE = 250.0  # [m]
PARACHUTE_TOP = 18000.0  # [m AGL] deploy at ~13.5 km above the datum = 17.6 km AGL
# Vertical wavelength below which content counts as "high frequency": 200 m is ~3 s at the
# 60 m/s terminal descent and ~0.5 s at deploy speeds, the capsule-under-parachute time scales.
HF_WAVELENGTH = 200.0  # [m]
# The paper only says PEDLAM has "more high frequency content"; a factor 3 makes it
# unambiguous rather than marginal (the files give ~100x).
HF_RATIO_MIN = 3.0
# Mixed layer 6-7 km deep (phoenix-data.md): fluctuations below it exceed those aloft by at
# least this factor in rms (TKE 12 vs 0.3-1 m^2/s^2 gives 2.5-6).
MIXED_LAYER_RATIO_MIN = 2.0


def rows(name: str) -> np.ndarray:
    return np.asarray(read_yaml(WIND / f"{name}.yaml")["profile"]["rows"], dtype=float)


@pytest.mark.parametrize("name", ALL)
def test_lookup_exact_at_knots_and_linear_between(name):
    w, K = Winds.from_file(WIND / f"{name}.yaml"), rows(name)
    sc, tab = w.arrays()
    assert sc.shape == (2,) and tab.shape == (len(w.altitudes()), 2) and tab.flags.c_contiguous
    assert w.altitudes()[0] == K[0, 0] and w.altitudes()[-1] == pytest.approx(K[-1, 0])
    for h, e, n in K:
        assert np.array_equal(w.at(h), [e, n, 0.0])
    for (h0, e0, n0), (h1, e1, n1) in zip(K[:-1], K[1:], strict=True):
        h = h0 + 0.3 * (h1 - h0)
        expect = [0.7 * e0 + 0.3 * e1, 0.7 * n0 + 0.3 * n1, 0.0]
        np.testing.assert_allclose(w.at(h), expect, rtol=0, atol=ROUNDOFF)
    # outside the table the end values are held
    assert np.array_equal(w.at(K[0, 0] - 500.0), [K[0, 1], K[0, 2], 0.0])
    assert np.array_equal(w.at(K[-1, 0] + 1e5), [K[-1, 1], K[-1, 2], 0.0])


@pytest.mark.parametrize("name, onset", SHEARS.items())
def test_shear_starts_at_its_altitude_and_reaches_20_m_s(name, onset):
    w = Winds.from_file(WIND / f"{name}.yaml")
    z, speed = w.altitudes(), np.hypot(*w.table.T)
    assert np.all(speed[z >= onset] == 0.0)  # calm at and above the onset
    assert speed[z == onset - w.dh][0] > 0.0  # blowing one grid step below it
    full = z[speed == SHEAR_SPEED]
    assert len(full) and np.all(speed[z <= full.max()] == SHEAR_SPEED)  # held to the ground
    assert 0.0 < onset - full.max() < SETTLING_DISTANCE
    assert speed.max() == SHEAR_SPEED
    assert np.all(w.table[:, 1] == 0.0)  # one direction (east)


def _hf_power(name: str) -> float:
    """Power at vertical wavelengths < HF_WAVELENGTH, both components, 0-18 km AGL, after
    removing a linear trend (Hann window)."""
    w = Winds.from_file(WIND / f"{name}.yaml")
    z = w.altitudes()
    m = z <= PARACHUTE_TOP
    x = w.table[m]
    trend = np.polynomial.polynomial.polyfit(z[m], x, 1)
    x = (x - np.polynomial.polynomial.polyval(z[m], trend).T) * np.hanning(m.sum())[:, None]
    k = np.fft.rfftfreq(m.sum(), d=w.dh)  # [cycles/m]
    P = np.sum(np.abs(np.fft.rfft(x, axis=0)) ** 2, axis=1)
    return float(P[k > 1.0 / HF_WAVELENGTH].sum())


def test_pedlam_has_the_most_high_frequency_energy():
    hf = {n: _hf_power(n) for n in MODELS}
    assert hf["pedlam"] > HF_RATIO_MIN * max(hf["tke"], hf["les"]), hf


@pytest.mark.parametrize("name", MODELS)
def test_representative_profiles_peak_near_20_m_s_with_a_mixed_layer(name):
    w = Winds.from_file(WIND / f"{name}.yaml")
    z, speed = w.altitudes(), np.hypot(*w.table.T)
    assert abs(speed[z <= PARACHUTE_TOP].max() - 20.0) < ROUNDING * 2
    # fluctuation: the profile minus its 1 km running mean
    n = int(round(1000.0 / w.dh))
    kern = np.ones(n) / n
    fluct = np.column_stack([c - np.convolve(c, kern, mode="same") for c in w.table.T])
    rms = np.hypot(*fluct.T)

    def band(lo, hi):
        return np.sqrt(np.mean(rms[(z >= lo) & (z <= hi)] ** 2))

    assert band(500.0, 6000.0) > MIXED_LAYER_RATIO_MIN * band(8000.0, 17000.0)
    assert w.at(0.0)[:2].tolist() == [0.0, 0.0]  # no slip at the ground


@pytest.mark.parametrize("name", ALL)
def test_representative_flags_and_sources(name):
    w = Winds.from_file(WIND / f"{name}.yaml")
    assert w.name == name
    if name == "calm":
        assert not w.representative and w.source.startswith("S:")
    else:
        assert w.representative and w.source.startswith("E:")
        assert "not mission data" in w.source


def test_generator_reproduces_the_files_and_keeps_them_small():
    spec = importlib.util.spec_from_file_location("make_winds", ROOT / "scripts/make_winds.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    texts = gen.render_all()
    assert sorted(texts) == sorted(f"{n}.yaml" for n in GENERATED)
    for fname, text in texts.items():
        on_disk = (WIND / fname).read_bytes()
        assert len(on_disk) < 300 * 1024
        fresh = np.asarray(yaml.safe_load(text)["profile"]["rows"], dtype=float)
        np.testing.assert_allclose(rows(fname[:-5]), fresh, rtol=0, atol=ROUNDING)


# ------------------------------------------------------------------ bad files


def _swap(d):
    r = d["profile"]["rows"]
    r[1], r[2] = r[2], r[1]


def _unit(d):
    d["profile"]["units"] = ["m", "km/h", "m/s"]


def _off_grid(d):
    d["profile"]["rows"][1][0] += 3.0


def _claims_data(d):
    d["profile"]["source"] = "F: mesoscale model output"


def _no_tag(d):
    d["profile"]["source"] = "made up"


def _text_speed(d):
    d["profile"]["rows"][0][1] = "fast"


@pytest.mark.parametrize(
    "mutate, reason",
    [
        (_swap, "profile: column 'altitude_agl' must be strictly increasing"),
        (_unit, "profile: units must be ['m', 'm/s', 'm/s']"),
        (_off_grid, "profile: knot at altitude_agl"),
        (_claims_data, "profile: source must start with 'E:' for a representative profile"),
        (_no_tag, "profile: source tag must be"),
        (_text_speed, "profile: rows must be lists of 3 numbers"),
    ],
)
def test_bad_file_raises_naming_file_key_and_reason(tmp_path, mutate, reason):
    d = read_yaml(WIND / "shear_2km.yaml")
    mutate(d)
    p = tmp_path / "bad_winds.yaml"
    p.write_text(yaml.safe_dump(d))
    with pytest.raises(ParameterError) as e:
        Winds.from_file(p)
    assert str(p) in str(e.value) and reason in str(e.value)


@pytest.mark.parametrize("name", ["shear_2km", "tke", "pedlam"])
def test_wind_at_equals_np_interp_on_the_grid(name):
    """Winds.at (floats, edl_core.interp) gives np.interp's values on the grid index:
    random heights, the grid nodes, the ends and beyond them, and NaN."""
    import math

    w = Winds.from_file(WIND / f"{name}.yaml")
    i = np.arange(len(w.table))
    rng = np.random.default_rng(4)
    top = w.h0 + w.dh * (len(w.table) - 1)
    hs = list(rng.uniform(w.h0 - 100.0, top + 100.0, 3000)) + list(w.altitudes()) + [top, w.h0]
    for h in hs:
        x = min(max((h - w.h0) / w.dh, 0.0), float(len(w.table) - 1))
        want = [np.interp(x, i, w.table[:, 0]), np.interp(x, i, w.table[:, 1]), 0.0]
        assert w.at(h).tolist() == want, h
    assert np.isnan(w.at(math.nan)[:2]).all()
