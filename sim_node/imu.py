"""The IMU: a truth-side sensor model turning ideal increments into what the unit outputs.

Input: the ideal accumulated increments of one lock-step cycle (sim_node.dynamics integrates
the specific force and the body rate at the IMU's mounting point, in IMU axes, over the
cycle: ``delta_v`` [m/s], ``delta_angle`` [rad]). Output: the same ImuSample with the
errors of a strapdown unit, applied per axis in this order:

1. scale factor:   (1 + s) * ideal                  s ~ N(0, sigma_s), drawn at turn-on
2. bias:           + b * dt                          b ~ N(0, sigma_b), drawn at turn-on
3. random walk:    + N(0, (N_rw)^2 * dt)             velocity / angle random walk
4. saturation:     clipped to +-range * dt           full-scale range of the sensor
5. quantisation:   whole pulses of `quantum`; the remainder is carried into the next cycle,
                   as a pulse-counting IMU does, so the sum of the outputs stays within one
                   quantum of the sum of the (erroneous) inputs.

Frames: IMU case axes (as the truth delivers them). Units in the parameter file are the
datasheet's (deg/h, deg/sqrt(h), micro-g, ppm, g, arcsec), converted to SI at load.

Random numbers: one generator, the run seed's "imu" stream (edl_core.seeds: independent of
the radar's); turn-on errors are drawn first, then six
normal deviates per cycle, so a run is reproducible from its seed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from edl_core import seeds
from edl_core.contract import ImuSample
from edl_core.jit import njit
from edl_core.params import Qty, load

_NONNEG = {"min": 0.0}
SCHEMA = {
    "accelerometer": {
        "bias_sigma": Qty("ug", **_NONNEG),
        "scale_factor_sigma": Qty("ppm", **_NONNEG),
        "velocity_random_walk": Qty("ug/sqrt(Hz)", **_NONNEG),
        "range": Qty("g", min=0.0, min_exclusive=True),
        "quantum": Qty("m/s", **_NONNEG),
    },
    "gyro": {
        "bias_sigma": Qty("deg/h", **_NONNEG),
        "scale_factor_sigma": Qty("ppm", **_NONNEG),
        "angle_random_walk": Qty("deg/sqrt(h)", **_NONNEG),
        "range": Qty("deg/s", min=0.0, min_exclusive=True),
        "quantum": Qty("arcsec", **_NONNEG),
    },
}


@dataclass(frozen=True)
class SensorErrors:
    """One sensor triad's error parameters in SI (per axis, 1-sigma)."""

    bias_sigma: float  # [m/s^2] or [rad/s]
    scale_factor_sigma: float  # [-]
    random_walk: float  # [m/s/sqrt(s)] or [rad/sqrt(s)]
    range: float  # [m/s^2] or [rad/s], full scale
    quantum: float  # [m/s] or [rad], one output pulse (0: no quantisation)


@dataclass(frozen=True)
class ImuParams:
    accel: SensorErrors
    gyro: SensorErrors

    @classmethod
    def from_file(cls, path: str | Path) -> ImuParams:
        d = load(path, SCHEMA)
        a, g = d["accelerometer"], d["gyro"]
        return cls(
            SensorErrors(
                a["bias_sigma"],
                a["scale_factor_sigma"],
                a["velocity_random_walk"],  # ug/sqrt(Hz) == ug*sqrt(s)
                a["range"],
                a["quantum"],
            ),
            SensorErrors(
                g["bias_sigma"],
                g["scale_factor_sigma"],
                g["angle_random_walk"],
                g["range"],
                g["quantum"],
            ),
        )


class _Triad:
    """Turn-on errors of one sensor triad: scale factors and biases, drawn once."""

    def __init__(self, e: SensorErrors, rng: np.random.Generator):
        self.e = e
        self.scale = e.scale_factor_sigma * rng.standard_normal(3)
        self.bias = e.bias_sigma * rng.standard_normal(3)


@njit
def _apply_errors(
    dv: np.ndarray,
    dth: np.ndarray,
    z: np.ndarray,
    gain: np.ndarray,
    bias_dt: np.ndarray,
    walk_dt: np.ndarray,
    lim: np.ndarray,
    q: np.ndarray,
    quantised: np.ndarray,
    residual: np.ndarray,
    out: np.ndarray,
) -> None:
    """One cycle of the error model on the 6-vector (dv, dth) into out; residual carried.
    Element by element the arithmetic of numpy's form (ImuModel.measure's doc): scale
    factor, bias, random walk, the clip as np.maximum then np.minimum (a NaN passes
    through), quantisation rounding half to even (np.round)."""
    for i in range(6):
        x = dv[i] if i < 3 else dth[i - 3]
        y = gain[i] * x + bias_dt[i]
        y = y + walk_dt[i] * z[i]
        if y < -lim[i]:
            y = -lim[i]
        if y > lim[i]:
            y = lim[i]
        if quantised[i]:
            total = residual[i] + y
            o = np.rint(total / q[i]) * q[i]
            residual[i] = total - o
            out[i] = o
        else:
            out[i] = y


# cycles of random-walk draws taken from the generator at once (ImuModel.measure)
_DRAWS = 512


class ImuModel:
    """Errors of a strapdown IMU applied to the ideal per-cycle increments.

    The two triads' errors are drawn as _Triad describes them (accelerometer first); the
    per-cycle model runs on both at once as 6-vectors (accelerometer 0..2, gyro 3..5):
    scale factor, bias, random walk, saturation, then quantisation with the remainder
    carried to the next cycle."""

    def __init__(self, params: ImuParams, seed: int = 0):
        self.p = params
        self.rng = seeds.rng(seed, "imu")
        self.accel = _Triad(params.accel, self.rng)
        self.gyro = _Triad(params.gyro, self.rng)
        a, g = params.accel, params.gyro
        self._gain = 1.0 + np.concatenate([self.accel.scale, self.gyro.scale])
        self._bias = np.concatenate([self.accel.bias, self.gyro.bias])
        self._walk = np.repeat([a.random_walk, g.random_walk], 3)
        self._range = np.repeat([a.range, g.range], 3)
        q = np.repeat([a.quantum, g.quantum], 3)
        self._quantised = q > 0.0
        self._q = np.where(self._quantised, q, 1.0)
        self.residual = np.zeros(6)
        self._dt = math.nan  # the interval of the terms measure() caches
        # the per-cycle standard normal draws, _DRAWS cycles at a time: numpy's generator
        # gives a block's rows as the same number of separate draws of 6 would (nothing
        # else draws from this generator after the turn-on errors; the block is part of
        # the pickled core, so a checkpoint resumes on the draws it had not used)
        self._z = np.empty((0, 6))
        self._zi = 0

    @classmethod
    def from_file(cls, path: str | Path, seed: int = 0) -> ImuModel:
        return cls(ImuParams.from_file(path), seed)

    def measure(self, ideal: ImuSample) -> ImuSample:
        """The unit's output for one cycle. An interval of zero length (the sample before
        the first cycle) or an invalid sample passes through unchanged."""
        if not ideal.valid or ideal.dt <= 0.0:
            return ideal
        dt = ideal.dt
        if dt != self._dt:  # the interval's terms, the same each cycle
            self._dt = dt
            self._bias_dt = self._bias * dt
            self._walk_dt = self._walk * math.sqrt(dt)
            self._lim = self._range * dt
        zi = self._zi
        if zi >= self._z.shape[0]:
            self._z, zi = self.rng.standard_normal((_DRAWS, 6)), 0
        z = self._z[zi]
        self._zi = zi + 1
        out = np.empty(6)
        _apply_errors(
            _f64(ideal.delta_v),
            _f64(ideal.delta_angle),
            z,
            self._gain,
            self._bias_dt,
            self._walk_dt,
            self._lim,
            self._q,
            self._quantised,
            self.residual,
            out,
        )
        # ImuSample(ideal.cycle, ideal.t, dt, out[:3], out[3:], ideal.valid), without the
        # constructor's call
        m = object.__new__(ImuSample)
        m.__dict__.update(
            cycle=ideal.cycle, t=ideal.t, dt=dt, delta_v=out[:3], delta_angle=out[3:],
            valid=ideal.valid,
        )  # fmt: skip
        return m


def _f64(a) -> np.ndarray:
    """A contiguous float64 3-vector (as given when it already is one)."""
    if type(a) is np.ndarray and a.dtype == np.float64 and a.flags.c_contiguous:
        return a
    return np.ascontiguousarray(a, dtype=float)
