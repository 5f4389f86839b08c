"""The landing radar: a truth-side sensor model (ROS-free), `Radar.measure(truth)` once a cycle.

From the truth multi-body state it forms what the Phoenix radar reports: per beam the slant
range to the first thing the beam meets (the ground, or a jettisoned heatshield/backshell
modelled as a disk) and the Doppler velocity along it; the derived altitude above ground
and the ground-relative velocity in antenna axes (see solution.py), each with a validity
flag and an estimated 1-sigma accuracy.

Frames. Antenna frame: origin at the antenna phase centre, axes fixed to the lander; the
mount gives its position and roll-pitch-yaw in the capsule structural frame (x forward,
toward the ground under the parachute). The antenna rides on the body whose parts include
"lander". Beams are unit vectors in antenna axes. Geometry is done in site ENU with the
ground a sphere of radius datum + site elevation centred at (0, 0, -(datum + elevation)).

Doppler is positive closing: d . (v_antenna - v_target), the antenna velocity including
the lever arm (body rate relative to the rotating ground) x (antenna offset from the CG),
the target velocity that of the hit point (zero for the ground).

Measurement rate. The core is called every lock-step cycle and publishes every cycle.
Ranges and Doppler are measured at the radar's own rate (`measurement_rate`); between
measurements the last values are held (sample-and-hold, as a radar output register read by
the flight software), so `t`/`cycle` are the publishing cycle's. The lock state is checked
every cycle: a held value becomes invalid the cycle the antenna rate exceeds the threshold
or the input turns bad. With the Phoenix file the rate equals the 20 Hz cycle rate, so
every published measurement is fresh.

Lock. The tracking-loop state per beam is tracker.py's; the antenna rate gate uses the
norm of the carrier's inertial body rate (the rate the truth and a gyro report).
Modes: off (unpowered), acquiring (no lock yet since power-on, or re-acquiring after a
loss once its cause cleared), tracking, degraded (valid, but the rate is above
`degraded_rate_fraction` of the threshold or not every beam is valid), lost (lock was held
and a cause now prevents it: over-rate, bad input, no echo on any beam).

Injected faults (fault injection, the rig's fault plans): `inject(name, kind, on, params)`
switches a fault of the model itself on or off: `radar_beam_lost` (the beam's receiver
gets no echo: its tracker loses lock, the beam reports no return), `radar_beam_stuck`
(the beam's output register frozen at the value it held when the fault began: the
solution keeps using it), `radar_lock_heatshield` (the jettisoned heatshield seen as a disk
of the given radius, so the beams lock on it wherever it is in them), `radar_power_loss`
(the radar's supply fails: it is off whatever the power relay says).

Invalid readings follow REP-117: NaN erroneous (no lock, over-rate, bad input), +Inf no
return (nothing within max range, a ground echo beyond the usable incidence, or power off),
-Inf a target nearer than the minimum range. A bad truth input (NaN, unnormalised
quaternion, no lander) yields an invalid measurement with the reason in `detail`, never an
exception, and counts as a bad return for the trackers.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from edl_core import seeds
from edl_core.contract import RadarBeamOut, RadarOut, Truth
from edl_core.frames import Planet, Site
from edl_core.names import RadarMode

from .inputs import RadarInputs
from .parameters import RadarParams
from .scene import Hit, Scene, bad_body
from .solution import solve
from .tracker import TIME_TOL, BeamTracker

# the fields of a beam with nothing measured (RadarBeamOut's defaults), for _blank
_BLANK_BEAM = dict(RadarBeamOut(0, np.zeros(3)).__dict__)
# an unpowered cycle's output, field by field in the dataclass's order (radar_off)
_OFF = dict(RadarOut(0, 0.0, False, RadarMode.OFF, [], detail="radar not powered").__dict__)
# a measured cycle's output before its fields are filled in (measure)
_TRACKING = dict(RadarOut(0, 0.0, True, "tracking", []).__dict__)
_NAN3 = np.full(3, math.nan)

__all__ = ["Radar", "RadarParams"]


def _copy_beam(b: RadarBeamOut) -> RadarBeamOut:
    """A copy of a beam (as dataclasses.replace(b), without running the constructor
    again). Its direction is the radar's read-only boresight array, shared."""
    c = object.__new__(RadarBeamOut)
    c.__dict__.update(b.__dict__)
    return c


class Radar:
    """Landing radar core: `measure(truth)` once per cycle."""

    def __init__(self, params: RadarParams, planet: Planet, site: Site, seed: int = 0):
        self.p = params
        self.ground_radius = site.ground_radius(planet)
        # Mars spin vector in site ENU (geocentric latitude): the ground's rotation rate
        lat = site.latitude
        spin_enu = planet.rotation_rate * np.array([0.0, math.cos(lat), math.sin(lat)])
        self.scene = Scene(params, self.ground_radius, spin_enu)
        self.rng = seeds.rng(seed, "radar")  # `seed` is the run seed
        p = params
        # the beams' boresights as every output carries them: read-only, so outputs can
        # share them (a consumer that wrote into one would raise, not corrupt the next)
        self._dirs = []
        for d in p.beams:
            d = np.array(d, float)
            d.setflags(write=False)
            self._dirs.append(d)
        self.trackers = [
            BeamTracker(p.acquisition_time, p.reacquisition_time, p.acquisition_returns)
            for _ in p.beams
        ]
        self.powered = False
        self.last_update_t: float | None = None
        self.held: list[RadarBeamOut] = self._blank(math.nan)
        self.held_cos: np.ndarray = np.full(len(p.beams), math.nan)
        self.injected: dict[str, tuple[str, dict]] = {}  # fault name -> (kind, params)
        self._stuck: dict[int, tuple[RadarBeamOut, float]] = {}  # beam -> frozen output

    # ------------------------------------------------------------------ injected faults
    INJECTABLE = (
        "radar_beam_lost",
        "radar_beam_stuck",
        "radar_lock_heatshield",
        "radar_power_loss",
    )

    def inject(self, name: str, kind: str, on: bool, params: dict | None = None) -> None:
        """Switch an injected fault of the radar on or off (see the module doc)."""
        if kind not in self.INJECTABLE:
            raise ValueError(f"radar: no injectable fault {kind!r} (known: {self.INJECTABLE})")
        params = dict(params or {})
        n = len(self.p.beams)
        beam_kind = kind in ("radar_beam_lost", "radar_beam_stuck")
        if on and beam_kind and not 0 <= int(params.get("beam", -1)) < n:
            raise ValueError(f"radar: fault {name}: beam {params.get('beam')} (beams 0..{n - 1})")
        if on:
            self.injected[name] = (kind, params)
        else:
            self.injected.pop(name, None)
        live = {int(p["beam"]) for k, p in self.injected.values() if k == "radar_beam_stuck"}
        self._stuck = {b: v for b, v in self._stuck.items() if b in live}

    def set_injected(self, active: list) -> None:
        """Make the injected faults exactly `active` ([name, kind, params] each, in order):
        those no longer listed are switched off, new ones on."""
        names = [a[0] for a in active]
        for name in [n for n in self.injected if n not in names]:
            self.inject(name, self.injected[name][0], False)
        for name, kind, params in active:
            if name not in self.injected:
                self.inject(name, kind, True, params)

    def _faulty(self, kind: str) -> list[dict]:
        if not self.injected:
            return []  # the common cycle: no fault injected
        return [p for k, p in self.injected.values() if k == kind]

    @classmethod
    def from_inputs(cls, inputs: RadarInputs, seed: int = 0) -> Radar:
        f = inputs.files
        return cls.from_files(f["radar"], f["mars"], f["site"], seed)

    @classmethod
    def from_files(
        cls, radar_path: str | Path, mars_path: str | Path, site_path: str | Path, seed: int = 0
    ) -> Radar:
        return cls(
            RadarParams.from_file(radar_path),
            Planet.from_file(mars_path),
            Site.from_file(site_path),
            seed,
        )

    # ------------------------------------------------------------------ outputs
    def _blank(self, value: float, target: str = "none") -> list[RadarBeamOut]:
        """Beams with no measurement (range `value`), fresh objects each call."""
        out = []
        for i, d in enumerate(self._dirs):
            b = object.__new__(RadarBeamOut)  # RadarBeamOut(i, d, value, target=..)
            b.__dict__.update(_BLANK_BEAM, id=i, direction=d, range=value, target=target)
            out.append(b)
        return out

    def _invalid(self, truth: Truth, reason: str) -> RadarOut:
        had = any(tr.had_lock for tr in self.trackers)
        return RadarOut(
            truth.cycle,
            truth.t,
            True,
            "lost" if had else "acquiring",
            self._blank(math.nan),
            detail=reason,
        )

    def _fresh_beam(self, i: int, hit: Hit, rate: float, over: bool, z: list) -> RadarBeamOut:
        """Beam i's output from what it met; z: its two standard normal draws."""
        # RadarBeamOut(i, direction, target=hit.target), without the constructor's call
        b = object.__new__(RadarBeamOut)
        b.__dict__.update(_BLANK_BEAM, id=i, direction=self._dirs[i], target=hit.target)
        if not math.isfinite(hit.range):
            b.range = math.inf
        elif hit.range < self.p.min_range:
            b.range = -math.inf
        elif hit.range > self.p.max_range:
            b.range, b.target = math.inf, "none"
        elif over or not self.trackers[i].locked:
            b.range = math.nan
        else:
            r, rs, d, ds = self.p.errors.beam(hit.range, hit.doppler, rate, z[0], z[1])
            b.range, b.range_sigma, b.doppler_velocity, b.doppler_sigma = r, rs, d, ds
            b.valid = b.locked = True
        return b

    def off(self, cycle: int, t: float) -> RadarOut:
        """The output of a cycle with the radar unpowered: it needs no truth geometry, so
        a caller that knows the power relay is open may skip building the snapshot."""
        if self.powered or not getattr(self, "_reset", False):
            # the power relay opened (or the first cycle): trackers off, nothing held.
            # Unpowered, nothing changes them (measure powers the radar on first).
            for tr in self.trackers:
                tr.power_off()
            self.powered, self.last_update_t = False, None
            self.held = self._blank(math.nan)
            self._reset = True
        # RadarOut(cycle, t, False, RadarMode.OFF, blank beams, detail="radar not powered"),
        # without running the constructor's per-field __setattr__
        out = object.__new__(RadarOut)
        out.__dict__.update(
            _OFF, cycle=cycle, t=t, beams=self._blank(math.inf), velocity=_NAN3.copy()
        )
        return out

    def measure(self, truth: Truth) -> RadarOut:
        p = self.p
        if not truth.radar_power or self._faulty("radar_power_loss"):
            return self.off(truth.cycle, truth.t)
        if not self.powered:
            for tr in self.trackers:
                tr.power_on()
            self.powered, self._reset = True, False
        fresh = (
            self.last_update_t is None
            or truth.t - self.last_update_t >= p.measurement_period - TIME_TOL
        )
        if fresh:
            self.last_update_t = truth.t
            z = self.rng.standard_normal((len(p.beams), 2))
        carrier = next((b for b in truth.bodies if "lander" in b.parts), None)
        radii = dict(p.targets)
        for f in self._faulty("radar_lock_heatshield"):
            radii["heatshield"] = float(f["radius"])
        others = [b for b in truth.bodies if b.name in radii and b is not carrier]
        problem = "no body carries the lander antenna" if carrier is None else ""
        for b in ([carrier] if carrier is not None else []) + others:
            problem = problem or bad_body(b)
        if problem:
            for tr in self.trackers:
                tr.bad_return()
            self.held = self._blank(math.nan)
            return self._invalid(truth, problem)
        pose = self.scene.pose(carrier)
        over = pose.rate > p.rate_threshold
        reasons = []
        if over:
            reasons.append(
                f"antenna rate {math.degrees(pose.rate):.1f} deg/s above the "
                f"{math.degrees(p.rate_threshold):.1f} deg/s threshold"
            )
        if fresh:
            hits = self.scene.hits(pose, others, radii)
            for f in self._faulty("radar_beam_lost"):
                b = int(f["beam"])
                hits[b] = Hit(math.inf, "none", math.nan, hits[b].cos_nadir)
            for tr, h in zip(self.trackers, hits, strict=True):
                echo = p.min_range <= h.range <= p.max_range
                if over or not echo:
                    tr.bad_return()
                else:
                    tr.good_return(truth.t)
            zl = z.tolist()
            beams = [self._fresh_beam(i, h, pose.rate, over, zl[i]) for i, h in enumerate(hits)]
            self.held = [_copy_beam(b) for b in beams]
            self.held_cos = np.array([h.cos_nadir for h in hits])
        else:
            if over:
                for tr in self.trackers:
                    tr.bad_return()
            beams = [_copy_beam(b) for b in self.held]
            for i, b in enumerate(beams):
                if b.valid and not self.trackers[i].locked:
                    b.range = b.doppler_velocity = math.nan
                    b.range_sigma = b.doppler_sigma = math.nan
                    b.valid = b.locked = False
        for i, b in enumerate(beams):
            tr = self.trackers[i]
            if not b.valid and not math.isnan(b.range):
                reasons.append(
                    f"beam {i}: "
                    + ("no return in range" if b.range > 0 else "target inside the minimum range")
                )
            elif not b.valid and not over:
                dwell = truth.t - tr.first_good_t if tr.count else 0.0
                reasons.append(
                    f"beam {i}: acquiring ({tr.count} of {tr.returns} returns, "
                    f"{dwell:.2f} of {tr.dwell:.2f} s)"
                )
        cos = self.held_cos
        if self._faulty("radar_beam_stuck"):
            cos = cos.copy()
            for f in self._faulty("radar_beam_stuck"):
                b = int(f["beam"])
                if b not in self._stuck:
                    self._stuck[b] = (
                        _copy_beam(beams[b]),
                        cos[b],
                    )
                frozen, c = self._stuck[b]
                beams[b] = _copy_beam(frozen)
                cos[b] = c
        sol = solve(beams, cos, self.ground_radius)
        # RadarOut(cycle, t, True, "tracking", beams, the solution's six fields), without
        # the constructor's per-field __setattr__ (its mode_id is the template's)
        out = object.__new__(RadarOut)
        out.__dict__.update(
            _TRACKING,
            cycle=truth.cycle,
            t=truth.t,
            beams=beams,
            altitude=sol.altitude,
            altitude_sigma=sol.altitude_sigma,
            altitude_valid=sol.altitude_valid,
            velocity=sol.velocity,
            velocity_sigma=sol.velocity_sigma,
            velocity_valid=sol.velocity_valid,
        )
        if not sol.altitude_valid:
            had = any(tr.had_lock for tr in self.trackers)
            no_echo = all(not math.isnan(b.range) for b in beams)
            out.mode = "lost" if had and (over or no_echo) else "acquiring"
        elif (
            pose.rate >= p.degraded_rate
            or not all(b.valid for b in beams)
            or not sol.velocity_valid
        ):
            out.mode = "degraded"
        if reasons or sol.problems:
            out.detail = "; ".join(
                reasons + [s for s in sol.problems if not (reasons and s.startswith("no beam"))]
            )
        return out
