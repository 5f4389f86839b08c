"""What the beams see: the antenna pose from the truth, and per beam the first thing met.

The antenna rides on the body whose parts include "lander": its phase centre sits at the
mount position (capsule structural frame) offset from that body's CG station. Velocities
are ground-relative (ENU rotates with Mars): the lever-arm term uses the body rate
relative to the ground, the truth's inertial body rate minus the Mars spin.

A beam meets the ground (a sphere; no usable echo beyond `max_incidence`) or a target body
(a disk of configured radius normal to the body x axis at its CG) seen inside the beam's
cone; the nearest wins. Its true Doppler is d . (v_antenna - v_hit point), positive closing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from edl_core.contract import BodyTruth
from edl_core.rotation import cross, dcm_from_quat, norm

from .geometry import disk_range_in_beam, ray_sphere
from .parameters import RadarParams

# Numerical tolerance (not physical): |q| of a unit quaternion from the truth.
QUAT_NORM_TOL = 1e-6


def bad_body(b: BodyTruth) -> str:
    """Why a body's truth state is unusable, or "" if it is fine."""
    vals = np.concatenate(
        [b.position_enu, b.velocity_enu, b.orientation_enu, b.angular_velocity, b.cg_station]
    )
    if not np.all(np.isfinite(vals)):
        return f"truth state of '{b.name}' has a non-finite value"
    qn = float(norm(b.orientation_enu))
    if abs(qn - 1.0) > QUAT_NORM_TOL:
        return f"truth quaternion of '{b.name}' not normalised (|q| = {qn:.9f})"
    return ""


@dataclass
class Pose:
    p: np.ndarray  # [m] antenna phase centre, ENU
    v: np.ndarray  # [m/s] its ground-relative velocity, ENU
    A: np.ndarray  # antenna -> ENU rotation
    rate: float  # [rad/s] norm of the carrier's inertial body rate
    up: np.ndarray  # local vertical at the antenna, ENU


@dataclass
class Hit:
    range: float  # [m] true range to the first thing met, +inf none
    target: str  # ground, a target body name, or none
    doppler: float  # [m/s] true closing speed along the beam (NaN if none)
    cos_nadir: float  # cosine of the beam's angle from the local downward vertical


class Scene:
    def __init__(self, params: RadarParams, ground_radius: float, spin_enu: np.ndarray):
        self.p = params
        self.ground_radius = ground_radius
        self.centre_enu = np.array([0.0, 0.0, -ground_radius])
        self.spin_enu = np.asarray(spin_enu, float)  # [rad/s] Mars spin, site ENU

    def _rel_rate(self, b: BodyTruth, R: np.ndarray) -> np.ndarray:
        """Body rate relative to the ground [rad/s], body axes."""
        return np.asarray(b.angular_velocity, float) - R.T @ self.spin_enu

    def pose(self, carrier: BodyTruth) -> Pose:
        R = dcm_from_quat(carrier.orientation_enu)  # body -> ENU
        rho = self.p.mount_position - np.asarray(carrier.cg_station)  # antenna rel. CG, body
        p_ant = np.asarray(carrier.position_enu, float) + R @ rho
        v_ant = np.asarray(carrier.velocity_enu, float) + R @ cross(self._rel_rate(carrier, R), rho)
        r = p_ant - self.centre_enu
        rate = norm(carrier.angular_velocity)
        return Pose(p_ant, v_ant, R @ self.p.mount_dcm, rate, r / norm(r))

    def point_velocity(self, b: BodyTruth, q: np.ndarray) -> np.ndarray:
        """Ground-relative velocity [m/s, ENU] of the point q [m, ENU] fixed to body b."""
        R = dcm_from_quat(b.orientation_enu)
        r_body = R.T @ (q - np.asarray(b.position_enu, float))
        return np.asarray(b.velocity_enu, float) + R @ np.cross(self._rel_rate(b, R), r_body)

    def hits(
        self, pose: Pose, others: list[BodyTruth], radii: dict[str, float] | None = None
    ) -> list[Hit]:
        """Per beam, the first thing it meets (`others`: the target bodies present;
        `radii`: their disk radii [m], the parameter file's unless given)."""
        radii = self.p.targets if radii is None else radii
        out = []
        cos_max_inc = math.cos(self.p.max_incidence)
        # each target disk's centre and normal (its body +x), the same for every beam
        disks = [
            (b, np.asarray(b.position_enu, float), dcm_from_quat(b.orientation_enu)[:, 0])
            for b in others
        ]
        for d_ant, half in zip(self.p.beams, self.p.beam_half_width, strict=True):
            d = pose.A @ d_ant
            cos_nadir = -float(np.dot(d, pose.up))
            rng = ray_sphere(pose.p, d, self.centre_enu, self.ground_radius)
            target, v_t = "ground", np.zeros(3)
            if math.isfinite(rng):
                n = pose.p + rng * d - self.centre_enu
                if -float(np.dot(d, n)) / float(norm(n)) < cos_max_inc:
                    rng = math.inf  # grazing: no usable echo from the ground
            for b, centre, normal in disks:
                s = disk_range_in_beam(pose.p, d, half, centre, normal, radii[b.name])
                if s < rng:
                    rng, target = s, b.name
                    v_t = self.point_velocity(b, pose.p + s * d)
            if math.isfinite(rng):
                out.append(Hit(rng, target, float(np.dot(d, pose.v - v_t)), cos_nadir))
            else:
                out.append(Hit(math.inf, "none", math.nan, cos_nadir))
        return out
