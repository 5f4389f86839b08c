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

from edl_core import blas
from edl_core.contract import BodyTruth
from edl_core.jit import njit
from edl_core.rotation import cross, dcm_from_quat, norm

from .beam_kernel import antenna_pose, beam_ranges
from .parameters import RadarParams

# Numerical tolerance (not physical): |q| of a unit quaternion from the truth.
QUAT_NORM_TOL = 1e-6


@njit
def _body_figures(p, v, q, w, c) -> tuple[bool, float]:
    """bad_body's figures of contiguous float64 vectors in one call: whether every element
    is finite, and |q| as edl_core.rotation.norm forms it (numpy's q @ q, its own BLAS)."""
    ok = True
    for a in (p, v, q, w, c):
        for i in range(a.shape[0]):
            if not math.isfinite(a[i]):
                ok = False
    return ok, math.sqrt(blas.dot(q.shape[0], q, q))


def bad_body(b: BodyTruth) -> str:
    """Why a body's truth state is unusable, or "" if it is fine."""
    arrs = (b.position_enu, b.velocity_enu, b.orientation_enu, b.angular_velocity, b.cg_station)
    p, v, q, w, c = arrs
    qn = None
    if all(
        type(a) is np.ndarray and a.dtype == np.float64 and a.ndim == 1 and a.flags.c_contiguous
        for a in arrs
    ):
        finite, qn = _body_figures(p, v, q, w, c)
    elif all(type(a) is np.ndarray and a.dtype == np.float64 and a.ndim == 1 for a in arrs):
        xs = p.tolist() + v.tolist() + q.tolist() + w.tolist() + c.tolist()
        finite = all(map(math.isfinite, xs))
    else:
        finite = bool(np.all(np.isfinite(np.concatenate(arrs))))
    if not finite:
        return f"truth state of '{b.name}' has a non-finite value"
    if qn is None:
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
    D: np.ndarray | None = None  # [n, 3] the beams' directions, ENU (A @ each boresight)
    closing: np.ndarray | None = None  # [m/s] D[i] @ v: each beam's closing speed on ground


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
        self._cos_half = np.array([math.cos(h) for h in params.beam_half_width])
        self._cos_max_inc = math.cos(params.max_incidence)
        # the compiled pose (beam_kernel.antenna_pose) takes C-ordered float64 arrays
        arrays = (params.mount_position, params.mount_dcm, params.beams, self.spin_enu)
        self._compiled = all(
            type(a) is np.ndarray and a.dtype == np.float64 and a.flags.c_contiguous for a in arrays
        )

    def _pose_compiled(self, carrier: BodyTruth) -> Pose | None:
        """pose() in one compiled call, or None for a carrier of other array types."""
        arrs = (
            carrier.orientation_enu, carrier.position_enu, carrier.velocity_enu,
            carrier.angular_velocity, carrier.cg_station,
        )  # fmt: skip
        for a in arrs:
            if not (type(a) is np.ndarray and a.dtype == np.float64 and a.flags.c_contiguous):
                return None
        if arrs[0].shape != (4,) or any(a.shape != (3,) for a in arrs[1:]):
            return None
        p = self.p
        n = p.beams.shape[0]
        pa, va, up, A = np.empty(3), np.empty(3), np.empty(3), np.empty((3, 3))
        D, closing = np.empty((n, 3)), np.empty(n)
        rate = antenna_pose(
            *arrs, p.mount_position, self.spin_enu, self.centre_enu, p.mount_dcm, p.beams,
            pa, va, A, up, D, closing,
        )  # fmt: skip
        return Pose(pa, va, A, rate, up, D, closing)

    def _rel_rate(self, b: BodyTruth, R: np.ndarray) -> np.ndarray:
        """Body rate relative to the ground [rad/s], body axes."""
        return np.asarray(b.angular_velocity, float) - R.T @ self.spin_enu

    def pose(self, carrier: BodyTruth) -> Pose:
        """The antenna's pose on the carrier (compiled, with each beam's direction and
        closing speed on the ground; pose_numpy's figures)."""
        if self._compiled:
            got = self._pose_compiled(carrier)
            if got is not None:
                return got
        return self.pose_numpy(carrier)

    def pose_numpy(self, carrier: BodyTruth) -> Pose:
        """pose() with numpy (the form the kernel reproduces)."""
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
        n = len(self.p.beams)
        # each target disk's centre and normal (its body +x), the same for every beam
        k = len(others)
        C, N, rad = np.empty((k, 3)), np.empty((k, 3)), np.empty(k)
        for j, b in enumerate(others):
            C[j] = b.position_enu
            x, y, z, w = np.asarray(b.orientation_enu, float).tolist()
            # dcm_from_quat(q)[:, 0], the same float operations
            N[j] = (1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + z * w), 2.0 * (x * z - y * w))
            rad[j] = radii[b.name]
        D = pose.D
        if D is None:
            D = np.empty((n, 3))
            for i, d_ant in enumerate(self.p.beams):
                D[i] = pose.A @ d_ant  # beam by beam, as numpy's matrix-vector product
        rng, tgt, cos_nadir = np.empty(n), np.empty(n, dtype=np.int64), np.empty(n)
        beam_ranges(
            pose.p, pose.up, D, self._cos_half, self.centre_enu, self.ground_radius,
            self._cos_max_inc, C, N, rad, rng, tgt, cos_nadir,
        )  # fmt: skip
        out = []
        rows = zip(rng.tolist(), tgt.tolist(), cos_nadir.tolist(), strict=True)
        for i, (r, j, cn) in enumerate(rows):
            if not math.isfinite(r):
                out.append(Hit(math.inf, "none", math.nan, cn))
                continue
            d = D[i]
            if j < 0:  # v_t = 0: np.dot(d, pose.v)
                dop = float(np.dot(d, pose.v)) if pose.closing is None else pose.closing[i]
                out.append(Hit(r, "ground", float(dop), cn))
            else:
                v_t = self.point_velocity(others[j], pose.p + r * d)
                out.append(Hit(r, others[j].name, float(np.dot(d, pose.v - v_t)), cn))
        return out
