"""Error model of the landing radar: a pipeline truth -> bias -> noise -> quantisation.

Range noise is a floor plus a part proportional to the range; Doppler noise a floor plus a
part proportional to the beam's line-of-sight speed. Both grow with the antenna angular
rate as the tracking loop nears the rate at which it loses lock:

    sigma(rate) = sigma_0 * (1 + gain * (rate / threshold) ** exponent),  rate <= threshold

The reported 1-sigma accuracy is that random part combined with the quantisation
(uniform, variance q^2 / 12); the biases are true errors the radar does not know, so they
are not in the reported sigma.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


def quantise(x: float, quantum: float) -> float:
    """Round to the nearest multiple of `quantum` (no rounding when quantum is 0)."""
    return quantum * round(x / quantum) if quantum > 0.0 else x


@dataclass(frozen=True)
class ErrorModel:
    range_floor: float  # [m] 1-sigma
    range_fraction: float  # [-] 1-sigma per metre of range
    range_bias: float  # [m]
    range_quantum: float  # [m]
    doppler_floor: float  # [m/s] 1-sigma
    doppler_fraction: float  # [-] 1-sigma per m/s of line-of-sight speed
    doppler_bias: float  # [m/s]
    doppler_quantum: float  # [m/s]
    rate_threshold: float  # [rad/s]
    rate_gain: float  # [-] noise growth at the threshold
    rate_exponent: float  # [-]

    def rate_factor(self, rate: float) -> float:
        """Noise multiplier at antenna rate `rate` [rad/s] (capped at the threshold)."""
        x = min(max(rate, 0.0) / self.rate_threshold, 1.0)
        return 1.0 + self.rate_gain * x**self.rate_exponent

    def range_noise(self, rng: float, rate: float) -> float:
        """1-sigma random range error [m] before quantisation."""
        return (self.range_floor + self.range_fraction * abs(rng)) * self.rate_factor(rate)

    def doppler_noise(self, speed: float, rate: float) -> float:
        """1-sigma random Doppler error [m/s] before quantisation."""
        return (self.doppler_floor + self.doppler_fraction * abs(speed)) * self.rate_factor(rate)

    def range_sigma(self, rng: float, rate: float) -> float:
        """Reported 1-sigma range accuracy [m]: noise and quantisation."""
        return math.hypot(self.range_noise(rng, rate), self.range_quantum / math.sqrt(12.0))

    def doppler_sigma(self, speed: float, rate: float) -> float:
        """Reported 1-sigma Doppler accuracy [m/s]: noise and quantisation."""
        return math.hypot(self.doppler_noise(speed, rate), self.doppler_quantum / math.sqrt(12.0))

    def measure_range(self, true_range: float, rate: float, z: float) -> float:
        """Measured range [m] from the true range with a standard normal draw z."""
        noisy = true_range + self.range_bias + self.range_noise(true_range, rate) * z
        return quantise(noisy, self.range_quantum)

    def beam(
        self, true_range: float, true_doppler: float, rate: float, z_range: float, z_doppler: float
    ) -> tuple[float, float, float, float]:
        """measure_range, range_sigma, measure_doppler and doppler_sigma of one beam at
        once (the rate factor formed once): each the same expression, so the same bits."""
        f = self.rate_factor(rate)
        rn = (self.range_floor + self.range_fraction * abs(true_range)) * f
        dn = (self.doppler_floor + self.doppler_fraction * abs(true_doppler)) * f
        s12 = math.sqrt(12.0)
        return (
            quantise(true_range + self.range_bias + rn * z_range, self.range_quantum),
            math.hypot(rn, self.range_quantum / s12),
            quantise(true_doppler + self.doppler_bias + dn * z_doppler, self.doppler_quantum),
            math.hypot(dn, self.doppler_quantum / s12),
        )

    def measure_doppler(self, true_doppler: float, rate: float, z: float) -> float:
        """Measured Doppler velocity [m/s] (positive closing) with a standard normal draw z."""
        noisy = true_doppler + self.doppler_bias + self.doppler_noise(true_doppler, rate) * z
        return quantise(noisy, self.doppler_quantum)
