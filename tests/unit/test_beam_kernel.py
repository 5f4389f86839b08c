"""The compiled beam geometry (radar_node/beam_kernel.py) against geometry.py's plain
functions it replaces in Scene.hits: over random antenna poses and target disks (facing,
tilted, edge-on, behind, inside the beam cone or just outside it, the antenna on and
below the ground), the same ranges, targets and nadir cosines to the last bit where
numpy's BLAS sums as the kernel does (tests/unit/_fma_premise.py), within round-off on
any machine."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _fma_premise import bitwise

from edl_core.rotation import norm
from radar_node.beam_kernel import beam_ranges
from radar_node.geometry import disk_range_in_beam, ray_sphere

R_G = 3.39e6  # [m] a Mars-sized ground sphere
CENTRE = np.array([0.0, 0.0, -R_G])


def reference(p, up, D, half, cos_max_inc, C, N, radii):
    """Scene.hits's loop as it was written with geometry.py (ranges, targets, cosines)."""
    out = []
    for i, d in enumerate(D):
        cos_nadir = -float(np.dot(d, up))
        rng = ray_sphere(p, d, CENTRE, R_G)
        tgt = -1
        if math.isfinite(rng):
            n = p + rng * d - CENTRE
            if -float(np.dot(d, n)) / float(norm(n)) < cos_max_inc:
                rng = math.inf
        for k in range(len(C)):
            s = disk_range_in_beam(p, d, half[i], C[k], N[k], radii[k])
            if s < rng:
                rng, tgt = s, k
        out.append((rng, tgt, cos_nadir))
    return out


def _case(rng, k):
    h = rng.choice([0.0, -1.0, 5.0, 300.0, 3000.0]) * rng.uniform(0.5, 1.5)
    p = np.array([rng.normal(0, 50), rng.normal(0, 50), h])
    up = (p - CENTRE) / np.linalg.norm(p - CENTRE)
    D = rng.normal(0, 1, (4, 3)) + np.array([0.0, 0.0, -2.0])
    D /= np.linalg.norm(D, axis=1)[:, None]
    half = rng.uniform(0.02, 0.2, 4)
    C = p + rng.normal(0, 1, (k, 3)) * rng.choice([1.0, 20.0, 200.0]) + [0, 0, -30.0]
    N = rng.normal(0, 1, (k, 3))
    if k:
        N[0] = [0.0, 0.0, 1.0]  # facing the beams
        if k > 1:
            N[1] = np.cross(D[0], [1.0, 0.0, 0.0])  # edge-on to beam 0
    N /= np.linalg.norm(N, axis=1)[:, None]
    radii = rng.uniform(0.5, 3.0, k)
    return p, up, D, half, math.cos(math.radians(80.0)), C, N, radii


def _kernel(p, up, D, half, cos_max_inc, C, N, radii):
    n = len(D)
    r, t, c = np.empty(n), np.empty(n, dtype=np.int64), np.empty(n)
    cos_half = np.array([math.cos(x) for x in half])
    beam_ranges(p, up, D, cos_half, CENTRE, R_G, cos_max_inc, C, N, radii, r, t, c)
    return list(zip(r.tolist(), t.tolist(), c.tolist(), strict=True))


@bitwise
@pytest.mark.parametrize("k", [0, 1, 2, 3])
def test_beam_ranges_equal_the_plain_geometry_to_the_last_bit(k):
    rng = np.random.default_rng(100 + k)
    hit_disk = 0
    for _ in range(1500):
        case = _case(rng, k)
        got, want = _kernel(*case), reference(*case)
        assert got == want
        hit_disk += sum(t >= 0 for _, t, _ in got)
    assert hit_disk > 0 or k == 0  # disks were met


# A range to the ground comes from the ray-sphere quadratic, whose terms are of the
# sphere's size: a rounding there moves it by ~eps * R_G (7.5e-10 m), whatever the range.
# Measured where numpy's BLAS does not fuse (an AMD EPYC: numpy plain, the kernel fused):
# up to 2.2 eps R_G. The bound is 8 eps R_G, 6 nm.
RANGE_ABS_TOL = 8.0 * np.finfo(float).eps * R_G  # [m]


def test_beam_ranges_agree_within_round_off():
    rng = np.random.default_rng(7)
    for _ in range(1500):
        case = _case(rng, 2)
        for (r, t, c), (r0, t0, c0) in zip(_kernel(*case), reference(*case), strict=True):
            assert math.isclose(c, c0, rel_tol=1e-14, abs_tol=1e-15)
            if t == t0 and math.isfinite(r0):
                assert math.isclose(r, r0, rel_tol=1e-12, abs_tol=RANGE_ABS_TOL), (r, r0)
