"""The IMU error model (sim_node/imu.py) against independently computed expectations."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from edl_core.contract import ImuSample
from sim_node.imu import ImuModel, ImuParams

REPO = Path(__file__).resolve().parents[2]
PHOENIX_IMU = REPO / "config" / "imu" / "phoenix_imu.yaml"
DT = 0.05  # [s] the bench's cycle
G = 9.80665  # [m/s^2] one g, to convert datasheet units independently of the model

# Statistical tolerances: relative standard error of a sample standard deviation from n
# normal draws is 1/sqrt(2 n); 5 of them keep a false failure below 1e-6.
N_DRAWS = 4000
SIGMA_REL_TOL = 5.0 / math.sqrt(2 * N_DRAWS)


def _file(tmp_path: Path, **over) -> Path:
    """A parameter file: every error zero unless overridden as section_key=value."""
    d = {
        "accelerometer": {
            "bias_sigma": ("ug", 0.0),
            "scale_factor_sigma": ("ppm", 0.0),
            "velocity_random_walk": ("ug/sqrt(Hz)", 0.0),
            "range": ("g", 36.8),
            "quantum": ("m/s", 0.0),
        },
        "gyro": {
            "bias_sigma": ("deg/h", 0.0),
            "scale_factor_sigma": ("ppm", 0.0),
            "angle_random_walk": ("deg/sqrt(h)", 0.0),
            "range": ("deg/s", 400.0),
            "quantum": ("arcsec", 0.0),
        },
    }
    for k, v in over.items():
        sec, key = k.split("__")
        d[sec][key] = (d[sec][key][0], v)
    out = {
        s: {k: {"value": v, "unit": u, "source": "E: test"} for k, (u, v) in kv.items()}
        for s, kv in d.items()
    }
    p = tmp_path / "imu.yaml"
    p.write_text(yaml.safe_dump(out))
    return p


def _sample(k: int, dv, da) -> ImuSample:
    return ImuSample(k, k * DT, DT, np.asarray(dv, float), np.asarray(da, float))


def test_phoenix_file_loads_in_si():
    p = ImuParams.from_file(PHOENIX_IMU)
    assert p.accel.range == pytest.approx(36.8 * G)  # F: 36.8 g full scale
    assert p.gyro.random_walk == pytest.approx(0.005 * math.pi / 180 / 60)  # deg/sqrt(h)
    assert p.gyro.bias_sigma == pytest.approx(0.01 * math.pi / 180 / 3600)  # deg/h
    assert p.gyro.quantum == pytest.approx(math.pi / 180 / 3600)  # 1 arcsec
    assert p.accel.random_walk == pytest.approx(10e-6 * G)  # ug/sqrt(Hz) -> m/s/sqrt(s)


def test_without_errors_the_output_is_the_ideal_increment(tmp_path):
    m = ImuModel.from_file(_file(tmp_path), seed=3)
    s = _sample(5, [0.1, -0.2, 0.3], [1e-3, 2e-3, -3e-3])
    out = m.measure(s)
    assert np.array_equal(out.delta_v, s.delta_v) and np.array_equal(out.delta_angle, s.delta_angle)
    assert (out.cycle, out.t, out.dt, out.valid) == (5, s.t, DT, True)


def test_quantisation_carries_the_remainder_between_cycles(tmp_path):
    q = 0.0005  # [m/s] pulse weight
    m = ImuModel.from_file(_file(tmp_path, accelerometer__quantum=q), seed=0)
    x = np.array([0.00013, -0.00071, 0.0])  # [m/s] per cycle, below/above one pulse
    total = np.zeros(3)
    for k in range(1, 401):
        out = m.measure(_sample(k, x, np.zeros(3))).delta_v
        assert np.allclose(out / q, np.round(out / q), atol=1e-9)  # whole pulses only
        total += out
        # the running sum of pulses stays within half a pulse of the true running sum
        assert np.all(np.abs(total - k * x) <= 0.5 * q + 1e-12)
    # without the carry a 0.00013 m/s input would round to zero forever
    assert total[0] == pytest.approx(400 * x[0], abs=0.5 * q)


def test_bias_and_scale_factor_are_drawn_once_with_the_stated_sigma(tmp_path):
    params = ImuParams.from_file(
        _file(tmp_path, accelerometer__bias_sigma=50.0, accelerometer__scale_factor_sigma=100.0)
    )
    x = np.array([1.0, 2.0, -3.0])  # [m/s]
    biases, scales = [], []
    for seed in range(N_DRAWS // 3):
        m = ImuModel(params, seed)
        a = m.measure(_sample(1, x, np.zeros(3))).delta_v
        b = m.measure(_sample(2, 2 * x, np.zeros(3))).delta_v
        # constant over the run: output = (1 + s) x + b dt, solved from two cycles
        s = (b - a) / x - 1.0
        biases.extend((a - (1 + s) * x) / DT)
        scales.extend(s)
    assert np.std(biases) == pytest.approx(50e-6 * G, rel=SIGMA_REL_TOL)
    assert np.std(scales) == pytest.approx(100e-6, rel=SIGMA_REL_TOL)
    assert abs(np.mean(biases)) < 5 * 50e-6 * G / math.sqrt(len(biases))


def test_random_walk_grows_with_the_square_root_of_time(tmp_path):
    arw = 0.005  # [deg/sqrt(h)]
    m = ImuModel.from_file(_file(tmp_path, gyro__angle_random_walk=arw), seed=11)
    n_runs, n_cycles = N_DRAWS // 3, 40
    per_cycle, summed = [], []
    for _ in range(n_runs):
        acc = np.zeros(3)
        for k in range(1, n_cycles + 1):
            d = m.measure(_sample(k, np.zeros(3), np.zeros(3))).delta_angle
            if k == 1:
                per_cycle.extend(d)
            acc += d
        summed.extend(acc)
    n_rw = arw * math.pi / 180 / 60  # [rad/sqrt(s)]
    assert np.std(per_cycle) == pytest.approx(n_rw * math.sqrt(DT), rel=SIGMA_REL_TOL)
    assert np.std(summed) == pytest.approx(n_rw * math.sqrt(n_cycles * DT), rel=SIGMA_REL_TOL)


def test_saturation_clips_at_full_scale(tmp_path):
    m = ImuModel.from_file(_file(tmp_path), seed=0)
    big = 40.0 * G * DT  # [m/s] over one cycle: above the 36.8 g range
    out = m.measure(_sample(1, [big, -big, 1.0], [0.0, 0.0, 500 * math.pi / 180 * DT]))
    assert out.delta_v.tolist() == pytest.approx([36.8 * G * DT, -36.8 * G * DT, 1.0])
    assert out.delta_angle[2] == pytest.approx(400 * math.pi / 180 * DT)


def test_reproducible_from_the_seed_and_independent_between_seeds():
    def run(seed):
        m = ImuModel.from_file(PHOENIX_IMU, seed)
        return np.array(
            [
                m.measure(_sample(k, [0.0, 0.0, 0.19], [1e-4, 0.0, 0.0])).delta_v
                for k in range(1, 200)
            ]
        )

    assert np.array_equal(run(7), run(7))
    assert not np.array_equal(run(7), run(8))


def test_invalid_and_zero_length_samples_pass_through():
    m = ImuModel.from_file(PHOENIX_IMU, 0)
    s0 = ImuSample(0, 0.0, 0.0, np.zeros(3), np.zeros(3))
    assert m.measure(s0) is s0
    bad = ImuSample(4, 0.2, DT, np.ones(3), np.ones(3), valid=False)
    assert m.measure(bad) is bad


def test_the_nominal_scenario_measures_through_the_model():
    """Wiring: TruthSim loads files.imu and the output differs from the ideal increment by
    at most the error budget of a few cycles (quantum + bias + noise)."""
    from edl_bench import cores
    from edl_bench.scenario import load_scenario

    sim = cores.make_sim(load_scenario("nominal"), 0)
    assert sim.imu_model is not None
    for _ in range(3):
        sim.advance()
    ideal, out = sim.ideal_imu, sim.imu()
    assert not np.array_equal(ideal.delta_v, out.delta_v)
    p = sim.imu_model.p
    budget = (
        p.accel.quantum + 5 * (p.accel.bias_sigma * DT + p.accel.random_walk * math.sqrt(DT)) * 3
    )
    assert np.all(np.abs(out.delta_v - ideal.delta_v) <= budget)


def test_a_triad_without_quantum_passes_its_increments_unrounded(tmp_path):
    """With the accelerometer quantised and the gyro not (quantum 0), the gyro's output
    is its input exactly, cycle after cycle (no remainder carried), while the
    accelerometer's is whole pulses."""
    q = 0.0005  # [m/s]
    m = ImuModel.from_file(_file(tmp_path, accelerometer__quantum=q), seed=0)
    dv, da = np.array([0.00013, -0.00071, 0.0]), np.array([1.234567e-4, -7.5e-7, 3.3e-5])
    for k in range(1, 21):
        out = m.measure(_sample(k, dv, da))
        assert np.array_equal(out.delta_angle, da)
        assert np.allclose(out.delta_v / q, np.round(out.delta_v / q), atol=1e-9)


def test_block_draws_are_the_per_cycle_draws_and_a_pickle_resumes_on_them():
    """The model takes its random-walk draws from the generator in blocks (sim_node.imu
    _DRAWS cycles at a time). Its outputs over several blocks equal a numpy form of the
    model that draws six normals per cycle from the same seeded generator, to the bit;
    a model pickled mid-block (a checkpoint) and restored goes on with the same outputs."""
    import pickle

    from edl_core import seeds
    from sim_node import imu as imu_mod

    p = ImuParams.from_file(PHOENIX_IMU)
    m = ImuModel(p, 3)
    rng = seeds.rng(3, "imu")
    a, g = p.accel, p.gyro
    scale = np.concatenate(
        [a.scale_factor_sigma * rng.standard_normal(3), np.zeros(3)]
    )  # drawn in the model's order: accelerometer scale, bias, then gyro scale, bias
    bias = np.concatenate([a.bias_sigma * rng.standard_normal(3), np.zeros(3)])
    scale[3:] = g.scale_factor_sigma * rng.standard_normal(3)
    bias[3:] = g.bias_sigma * rng.standard_normal(3)
    walk = np.repeat([a.random_walk, g.random_walk], 3)
    lim = np.repeat([a.range, g.range], 3) * DT
    q = np.repeat([a.quantum, g.quantum], 3)
    residual = np.zeros(6)
    rs = np.random.default_rng(4)
    n = 2 * imu_mod._DRAWS + 37
    twin = None
    for k in range(1, n):
        dv, da = rs.normal(0, 0.2, 3), rs.normal(0, 1e-3, 3)
        x = np.concatenate([dv, da])
        y = (1.0 + scale) * x + bias * DT
        y = y + walk * math.sqrt(DT) * rng.standard_normal(6)
        y = np.minimum(np.maximum(y, -lim), lim)
        total = residual + y
        want = np.where(q > 0, np.round(total / np.where(q > 0, q, 1.0)) * q, y)
        residual = np.where(q > 0, total - want, residual)
        got = m.measure(_sample(k, dv, da))
        assert got.delta_v.tobytes() == want[:3].tobytes(), k
        assert got.delta_angle.tobytes() == want[3:].tobytes(), k
        if k == imu_mod._DRAWS + 5:
            twin = pickle.loads(pickle.dumps(m))
            rest = [(k2, rs.normal(0, 0.2, 3), rs.normal(0, 1e-3, 3)) for k2 in range(k + 1, n)]
            outs = [m.measure(_sample(k2, dv2, da2)) for k2, dv2, da2 in rest]
            for (k2, dv2, da2), o in zip(rest, outs, strict=True):
                t = twin.measure(_sample(k2, dv2, da2))
                assert t.delta_v.tobytes() == o.delta_v.tobytes(), k2
            break
    assert twin is not None
