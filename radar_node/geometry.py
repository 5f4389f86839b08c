"""Beam geometry of the landing radar: rotations, ray/ground and beam/disk intersections,
and altitude from a slant range over spherical ground (plain functions, SI units).

Frames: ENU is the landing-site East-North-Up frame; the ground is a sphere of radius
`ground_radius` centred at (0, 0, -ground_radius) in ENU. Directions are unit vectors.
"""

from __future__ import annotations

import math

import numpy as np

from edl_core.jit import njit
from edl_core.rotation import norm

# Numerical tolerance (not a physical quantity): a ray parallel to a plane to this cosine.
_PARALLEL_COS = 1e-12


def beam_direction(cant: float, clock: float) -> np.ndarray:
    """Unit boresight in antenna axes: `cant` [rad] off the antenna +x axis, leaning
    toward +y at `clock` = 0 and toward +z at `clock` = +90 deg."""
    s = math.sin(cant)
    return np.array([math.cos(cant), s * math.cos(clock), s * math.sin(clock)])


def ray_sphere(p: np.ndarray, d: np.ndarray, centre: np.ndarray, radius: float) -> float:
    """Distance along the unit ray p + s d to its first crossing of a solid sphere: +inf if
    the ray misses it, 0 if p is on or inside it (the ground is already there)."""
    m = p - centre
    b = float(np.dot(m, d))
    c = float(np.dot(m, m)) - radius * radius
    if c <= 0.0:
        return 0.0
    disc = b * b - c
    if disc < 0.0 or b >= 0.0:
        return math.inf
    return c / (-b + math.sqrt(disc))  # the near root, without cancellation


def ray_disk(
    p: np.ndarray, d: np.ndarray, centre: np.ndarray, normal: np.ndarray, radius: float
) -> float:
    """Distance along the unit ray p + s d to a disk (centre, unit normal, radius); +inf if
    the ray misses it or runs parallel to its plane."""
    den = float(np.dot(d, normal))
    if abs(den) < _PARALLEL_COS:
        return math.inf
    s = float(np.dot(centre - p, normal)) / den
    if s < 0.0:
        return math.inf
    hit = p + s * d
    return s if float(norm(hit - centre)) <= radius else math.inf


def disk_point_nearest_beam(
    p: np.ndarray, d: np.ndarray, centre: np.ndarray, normal: np.ndarray, radius: float
) -> np.ndarray:
    """The point of a disk closest to the beam axis p + s d (s >= 0): the axis point
    nearest the disk centre, projected into the disk plane and clamped to the rim. Exact
    for a disk facing the beam; a close approximation for a tilted disk."""
    s = max(0.0, float(np.dot(centre - p, d)))
    h = p + s * d
    h = h - float(np.dot(h - centre, normal)) * normal
    off = h - centre
    n = float(norm(off))
    if n > radius:
        off = off * (radius / n)
    return centre + off


def disk_range_in_beam(
    p: np.ndarray,
    d: np.ndarray,
    half_width: float,
    centre: np.ndarray,
    normal: np.ndarray,
    radius: float,
) -> float:
    """Range [m] from the antenna p to a disk seen in a conical beam (axis d, half-angle
    `half_width` [rad]): along the boresight if the axis hits the disk, otherwise to the
    disk point nearest the axis if that point lies inside the cone; +inf if the disk is
    outside the beam."""
    s = ray_disk(p, d, centre, normal, radius)
    if math.isfinite(s):
        return s
    q = disk_point_nearest_beam(p, d, centre, normal, radius)
    v = q - p
    rng = float(norm(v))
    if rng == 0.0:
        return 0.0
    cos_off = float(np.dot(v, d)) / rng
    return rng if cos_off >= math.cos(half_width) else math.inf


def altitude_from_range(rng: float, cos_nadir: float, ground_radius: float) -> float:
    """Height [m] of the antenna above spherical ground from the slant range `rng` [m] of a
    beam whose direction makes angle nadir (cosine `cos_nadir`) with the local downward
    vertical at the antenna, the beam ending on the ground (law of cosines in the triangle
    Mars centre, antenna, ground point). NaN if no such triangle exists."""
    sin2 = max(0.0, 1.0 - cos_nadir * cos_nadir)
    disc = ground_radius * ground_radius - rng * rng * sin2
    if disc < 0.0:
        return math.nan
    return rng * cos_nadir + math.sqrt(disc) - ground_radius


@njit
def altitude_and_slope(rng: float, cos_nadir: float, ground_radius: float) -> tuple[float, float]:
    """(altitude_from_range, altitude_range_slope) at once: the same expressions, one root.
    Compiled, for the radar solution's kernel as for Python callers (max(0.0, x) written
    out as Python's max takes it: x if x > 0.0, else 0.0, a NaN included)."""
    sin2 = 1.0 - cos_nadir * cos_nadir
    if not sin2 > 0.0:
        sin2 = 0.0
    disc = ground_radius * ground_radius - rng * rng * sin2
    if disc <= 0.0:
        if disc < 0.0:
            return math.nan, math.nan
        return rng * cos_nadir + math.sqrt(disc) - ground_radius, math.nan
    root = math.sqrt(disc)
    return rng * cos_nadir + root - ground_radius, cos_nadir - rng * sin2 / root


def altitude_range_slope(rng: float, cos_nadir: float, ground_radius: float) -> float:
    """d(altitude)/d(range) of `altitude_from_range` (for propagating the range sigma)."""
    sin2 = max(0.0, 1.0 - cos_nadir * cos_nadir)
    disc = ground_radius * ground_radius - rng * rng * sin2
    if disc <= 0.0:
        return math.nan
    return cos_nadir - rng * sin2 / math.sqrt(disc)
