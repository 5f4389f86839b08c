"""What each beam meets, compiled (edl_core.jit; EDL_NO_JIT=1 runs it as plain Python):
the ground sphere and the target disks along every beam in one call. The geometry is
geometry.py's (ray_sphere, disk_range_in_beam), written here allocation-free with the
same arithmetic in the same order, so the ranges are the same to the last bit
(tests/unit/test_beam_kernel.py): dot products as numpy's (OpenBLAS: fused
multiply-adds, left to right; edl_core.jit.fma), norms as edl_core.rotation.norm,
everything else elementwise.

`antenna_pose` is scene.Scene.pose's arithmetic (and each beam's ENU direction and the
closing speed it sees on the ground) in one call, numpy's products through its own BLAS
(edl_core.blas), the rotation matrix as edl_core.rotation.dcm_from_quat forms it.

Frames as scene.py: ENU at the landing site, unit beam directions in ENU.
"""

from __future__ import annotations

import math

import numpy as np

from edl_core import blas
from edl_core.jit import dcm_of, dot3, njit

from .geometry import _PARALLEL_COS


@njit
def _ray_sphere(p, d, c0, c1, c2, radius) -> float:
    """geometry.ray_sphere."""
    m0, m1, m2 = p[0] - c0, p[1] - c1, p[2] - c2
    b = dot3(m0, m1, m2, d[0], d[1], d[2])
    c = dot3(m0, m1, m2, m0, m1, m2) - radius * radius
    if c <= 0.0:
        return 0.0
    disc = b * b - c
    if disc < 0.0 or b >= 0.0:
        return math.inf
    return c / (-b + math.sqrt(disc))


@njit
def _disk_range(p, d, cos_half, cen, nor, radius) -> float:
    """geometry.disk_range_in_beam with cos(half_width) given."""
    p0, p1, p2 = p[0], p[1], p[2]
    d0, d1, d2 = d[0], d[1], d[2]
    c0, c1, c2 = cen[0], cen[1], cen[2]
    n0, n1, n2 = nor[0], nor[1], nor[2]
    # ray_disk
    den = dot3(d0, d1, d2, n0, n1, n2)
    s = math.inf
    if not abs(den) < _PARALLEL_COS:
        s = dot3(c0 - p0, c1 - p1, c2 - p2, n0, n1, n2) / den
        if s < 0.0:
            s = math.inf
        else:
            e0, e1, e2 = p0 + s * d0 - c0, p1 + s * d1 - c1, p2 + s * d2 - c2
            if not math.sqrt(dot3(e0, e1, e2, e0, e1, e2)) <= radius:
                s = math.inf
    if math.isfinite(s):
        return s
    # disk_point_nearest_beam
    s = dot3(c0 - p0, c1 - p1, c2 - p2, d0, d1, d2)
    if not s > 0.0:  # Python's max(0.0, s)
        s = 0.0
    h0, h1, h2 = p0 + s * d0, p1 + s * d1, p2 + s * d2
    k = dot3(h0 - c0, h1 - c1, h2 - c2, n0, n1, n2)
    h0, h1, h2 = h0 - k * n0, h1 - k * n1, h2 - k * n2
    o0, o1, o2 = h0 - c0, h1 - c1, h2 - c2
    n = math.sqrt(dot3(o0, o1, o2, o0, o1, o2))
    if n > radius:
        f = radius / n
        o0, o1, o2 = o0 * f, o1 * f, o2 * f
    q0, q1, q2 = c0 + o0, c1 + o1, c2 + o2
    v0, v1, v2 = q0 - p0, q1 - p1, q2 - p2
    rng = math.sqrt(dot3(v0, v1, v2, v0, v1, v2))
    if rng == 0.0:
        return 0.0
    cos_off = dot3(v0, v1, v2, d0, d1, d2) / rng
    return rng if cos_off >= cos_half else math.inf


@njit
def beam_ranges(
    p: np.ndarray,
    up: np.ndarray,
    D: np.ndarray,
    cos_half: np.ndarray,
    centre: np.ndarray,
    ground_radius: float,
    cos_max_inc: float,
    C: np.ndarray,
    N: np.ndarray,
    radii: np.ndarray,
    rng: np.ndarray,
    target: np.ndarray,
    cos_nadir: np.ndarray,
) -> None:
    """Per beam i (unit direction D[i], ENU, from the antenna at p): the range [m] to the
    first thing met into rng[i] (+inf none), what it is into target[i] (-1 the ground,
    k the disk k: centre C[k], unit normal N[k], radius radii[k]; the ground when rng is
    +inf) and the cosine of its angle from the local downward vertical `up` into
    cos_nadir[i], as scene.Scene.hits finds them."""
    c0, c1, c2 = centre[0], centre[1], centre[2]
    for i in range(D.shape[0]):
        d = D[i]
        cos_nadir[i] = -dot3(d[0], d[1], d[2], up[0], up[1], up[2])
        r = _ray_sphere(p, d, c0, c1, c2, ground_radius)
        tgt = -1
        if math.isfinite(r):
            n0, n1, n2 = p[0] + r * d[0] - c0, p[1] + r * d[1] - c1, p[2] + r * d[2] - c2
            nn = math.sqrt(dot3(n0, n1, n2, n0, n1, n2))
            if -dot3(d[0], d[1], d[2], n0, n1, n2) / nn < cos_max_inc:
                r = math.inf  # grazing: no usable echo from the ground
        for k in range(C.shape[0]):
            s = _disk_range(p, d, cos_half[i], C[k], N[k], radii[k])
            if s < r:
                r, tgt = s, k
        rng[i] = r
        target[i] = tgt


@njit
def antenna_pose(
    q: np.ndarray,
    pos: np.ndarray,
    vel: np.ndarray,
    w: np.ndarray,
    cg: np.ndarray,
    mount_position: np.ndarray,
    spin: np.ndarray,
    centre: np.ndarray,
    mount_dcm: np.ndarray,
    beams: np.ndarray,
    p: np.ndarray,
    v: np.ndarray,
    A: np.ndarray,
    up: np.ndarray,
    D: np.ndarray,
    dop: np.ndarray,
) -> float:
    """The antenna pose of the carrier (attitude q body -> ENU, CG position and velocity,
    inertial body rate w, CG station cg) into p, v, A and up, as Scene.pose: R = dcm(q),
    rho = mount_position - cg, p = pos + R @ rho, v = vel + R @ ((w - R.T @ spin) x rho),
    A = R @ mount_dcm, up = (p - centre) / |p - centre|; each beam's ENU direction
    D[i] = A @ beams[i] and D[i] @ v into dop[i]. Returns |w|."""
    R = dcm_of(q)
    rho, t = np.empty(3), np.empty(3)
    for i in range(3):
        rho[i] = mount_position[i] - cg[i]
    blas.gemv(R, rho, t)
    for i in range(3):
        p[i] = pos[i] + t[i]
    blas.vecmat(spin, R, t)  # R.T @ spin
    a0, a1, a2 = w[0] - t[0], w[1] - t[1], w[2] - t[2]  # the rate relative to the ground
    b0, b1, b2 = rho[0], rho[1], rho[2]
    c = np.empty(3)
    c[0], c[1], c[2] = a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0
    blas.gemv(R, c, t)
    for i in range(3):
        v[i] = vel[i] + t[i]
    blas.gemm(R, mount_dcm, A, False)
    r = np.empty(3)
    for i in range(3):
        r[i] = p[i] - centre[i]
    nr = math.sqrt(blas.dot(3, r, r))
    for i in range(3):
        up[i] = r[i] / nr
    d = np.empty(3)
    for i in range(beams.shape[0]):
        blas.gemv(A, beams[i], d)
        for j in range(3):
            D[i, j] = d[j]
        dop[i] = blas.dot(3, d, v)
    return math.sqrt(blas.dot(3, w, w))
