"""Input checks of the flight software and the fault reporter.

Every input is checked before anything uses it. A NaN, an out-of-range value, a stale or
missing sample is rejected (or, for the radar, its validity flag is cleared) and reported
as a fault event named fault_<what>; the cycle still runs: navigation dead-reckons over a
missing IMU interval and propagates without radar, the sequencer sees "no data".

Reporting: a fault is reported on the cycle it appears and again every `repeat_cycles`
while it persists, so a long outage does not flood the event stream.
"""

from __future__ import annotations

import math

import numpy as np

from edl_core.contract import DiscreteSample, Event, ImuSample, RadarOut
from edl_core.rotation import norm

from .kernels import imu_figures

Fault = tuple[str, str]  # (what, reason): reported as fault_<what>

# Longest IMU interval accepted in one sample, in cycles (a unit that buffered through
# a short bus outage); longer ones are rejected and dead-reckoned.
MAX_IMU_INTERVAL_CYCLES = 5


def _finite(*vals) -> bool:
    """Every element of every value (numbers, arrays, sequences) is finite."""
    for v in vals:
        if isinstance(v, float | int):
            if not math.isfinite(v):
                return False
            continue
        xs = v.ravel().tolist() if isinstance(v, np.ndarray) else np.ravel(v).tolist()
        for x in xs:
            if not math.isfinite(x):
                return False
    return True


def _vec3(a) -> bool:
    return type(a) is np.ndarray and a.shape == (3,) and a.dtype == np.float64


def _finite3(xs: list[float]) -> bool:
    return math.isfinite(xs[0]) and math.isfinite(xs[1]) and math.isfinite(xs[2])


def check_imu(
    imu: ImuSample | None,
    k: int,
    last_cycle: int | None,
    cycle: float,
    max_f: float,
    max_w: float,
    last_step: int | None = None,
) -> tuple[ImuSample | None, list[Fault]]:
    """The IMU sample of cycle k, or None if missing or rejected (with why). `last_cycle`:
    the last IMU cycle used; `last_step`: the last cycle the core ran (a gap is reported
    only for cycles the core never ran: those it ran without IMU were reported then)."""
    imu, faults, _ = check_imu_force(imu, k, last_cycle, cycle, max_f, max_w, last_step)
    return imu, faults


def check_imu_force(
    imu: ImuSample | None,
    k: int,
    last_cycle: int | None,
    cycle: float,
    max_f: float,
    max_w: float,
    last_step: int | None = None,
) -> tuple[ImuSample | None, list[Fault], float]:
    """check_imu, and the sample's sensed specific force |dv| / dt [m/s^2] its range check
    formed (NaN when the sample is rejected or has no interval): the flight software's
    sensed acceleration, not formed twice."""
    nan = math.nan
    if imu is None:
        return (
            None,
            [
                (
                    "imu_missing",
                    f"no IMU sample for cycle {k}; dead-reckoning with the "
                    "last good rate and specific force",
                )
            ],
            nan,
        )
    if not imu.valid:
        why = f"IMU flagged cycle {imu.cycle} invalid; dead-reckoning"
        return None, [("imu_invalid", why)], nan
    dv, da = imu.delta_v, imu.delta_angle
    # the common case: contiguous float64 3-vectors and float times, checked (and |dv| / dt,
    # |da| / dt formed) in one compiled call
    plain = _vec3(dv) and _vec3(da) and dv.flags.c_contiguous and da.flags.c_contiguous
    fw = None
    if plain and type(imu.dt) is float and type(imu.t) is float:
        fw = np.empty(2)
        ok = imu_figures(dv, da, imu.dt, imu.t, fw)
    elif plain:
        ok = _finite3(dv.tolist()) and _finite3(da.tolist()) and _finite(imu.dt, imu.t)
    elif np.shape(dv) != (3,) or np.shape(da) != (3,):
        why = f"IMU cycle {imu.cycle}: increments are not 3-vectors; rejected"
        return None, [("imu_format", why)], nan
    else:
        ok = _finite(dv, da, imu.dt, imu.t)
    if not ok:
        return (
            None,
            [
                (
                    "imu_nan",
                    f"IMU cycle {imu.cycle} has a non-finite value "
                    f"(dv {np.asarray(imu.delta_v).tolist()}, dth "
                    f"{np.asarray(imu.delta_angle).tolist()}, dt {imu.dt}); rejected",
                )
            ],
            nan,
        )
    if last_cycle is not None and imu.cycle <= last_cycle:
        why = f"IMU cycle {imu.cycle} not after the last used ({last_cycle}); rejected"
        return None, [("imu_stale", why)], nan
    faults: list[Fault] = []
    ran = last_cycle if last_step is None else max(last_step, last_cycle or -1)
    # the first cycle the sample covers (a sample summed over several cycles by the input
    # buffers, fsw_node.core.FlightSoftware.frame, covers as many as its interval holds)
    first = imu.cycle - max(1, round(imu.dt / cycle)) + 1 if imu.dt > 0.0 else imu.cycle
    if last_cycle is not None and first > ran + 1:
        faults.append(
            (
                "imu_gap",
                f"IMU cycles {ran + 1}..{first - 1} missing; the gap is dead-reckoned",
            )
        )
    if imu.dt == 0.0 and imu.cycle == 0:
        return imu, faults, nan  # the sample before the first interval: no increment yet
    if not 0.0 < imu.dt <= MAX_IMU_INTERVAL_CYCLES * cycle:
        why = f"IMU interval {imu.dt} s out of range; rejected"
        return None, faults + [("imu_dt", why)], nan
    if fw is not None:
        f, w = fw.tolist()
    else:
        if not plain:
            dv, da = np.asarray(dv, float), np.asarray(da, float)
        f, w = math.sqrt(float(dv @ dv)) / imu.dt, math.sqrt(float(da @ da)) / imu.dt
    if f > max_f or w > max_w:
        return (
            None,
            faults
            + [
                (
                    "imu_range",
                    f"IMU cycle {imu.cycle}: specific force {f:.1f} "
                    f"m/s^2 (limit {max_f:.1f}) or rate {math.degrees(w):.1f} "
                    f"deg/s (limit {math.degrees(max_w):.1f}) implausible; "
                    "rejected, dead-reckoning",
                )
            ],
            nan,
        )
    return imu, faults, f


def check_radar(
    radar: RadarOut | None, k: int, powered: bool, max_alt: float, max_speed: float
) -> tuple[RadarOut | None, list[Fault]]:
    """A copy of the radar output with implausible parts marked invalid, or None."""
    if radar is None:
        return None, ([("radar_missing", f"no radar output for cycle {k}")] if powered else [])
    if radar.cycle != k:
        return None, [("radar_stale", f"radar output of cycle {radar.cycle} in cycle {k}")]
    faults: list[Fault] = []
    # a shallow copy (as dataclasses.replace, without re-running the constructor)
    r = object.__new__(RadarOut)
    r.__dict__.update(radar.__dict__)
    v = radar.velocity
    r.velocity = v.copy() if _vec3(v) else np.asarray(v, float).copy()
    if r.altitude_valid and not (math.isfinite(r.altitude) and 0.0 <= r.altitude <= max_alt):
        faults.append(
            (
                "radar_altitude",
                f"radar altitude {r.altitude} flagged valid but "
                f"outside 0..{max_alt:g} m; treated as invalid",
            )
        )
        r.altitude_valid = False
    if r.velocity_valid and not (
        r.velocity.shape == (3,) and _finite(r.velocity) and float(norm(r.velocity)) <= max_speed
    ):
        faults.append(
            (
                "radar_velocity",
                f"radar velocity {r.velocity.tolist()} flagged valid "
                f"but non-finite or above {max_speed:g} m/s; treated as invalid",
            )
        )
        r.velocity_valid = False
    return r, faults


def _switch(x) -> bool:
    return type(x) is bool or isinstance(x, (bool, np.bool_))


def check_discrete(d: DiscreteSample | None, k: int) -> tuple[DiscreteSample | None, list[Fault]]:
    if d is None:
        return None, []
    if d.cycle != k:
        return None, [("discrete_stale", f"discrete sample of cycle {d.cycle} in cycle {k}")]
    legs = list(d.leg_contact)
    if len(legs) != 3 or not (_switch(legs[0]) and _switch(legs[1]) and _switch(legs[2])):
        return None, [("discrete", f"leg switches {legs!r} are not 3 booleans; ignored")]
    return d, []


class FaultReporter:
    """Fault events on onset and every `repeat_cycles` while a fault persists."""

    def __init__(self, repeat_cycles: int):
        self.repeat = repeat_cycles
        self.active: dict[str, int] = {}  # what -> consecutive cycles

    def cycle(self, faults: list[Fault], k: int, t: float) -> list[Event]:
        out: list[Event] = []
        seen = set()
        for what, why in faults:
            if what in seen:
                continue
            seen.add(what)
            n = self.active.get(what, 0) + 1
            self.active[what] = n
            if n == 1:
                out.append(Event(f"fault_{what}", "fsw", k, t, why))
            elif n % self.repeat == 0:
                out.append(Event(f"fault_{what}", "fsw", k, t, f"{why} (persisting {n} cycles)"))
        for what in list(self.active):
            if what not in seen:
                del self.active[what]
        return out
