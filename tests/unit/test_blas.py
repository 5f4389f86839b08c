"""edl_core.blas gives numpy's bits on this machine, whatever its OpenBLAS kernels sum in
(no premise: it calls the same library with numpy's arguments), and the navigation's
kernels built on it give the bits of the numpy code they replaced (Navigator.propagate's
C @ dth, C @ dv and divisions; altitude(), altitude_above_datum() and |v_rel()|)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from edl_bench import cores
from edl_bench.scenario import load_scenario
from edl_core import blas
from edl_core.rotation import cross, norm
from fsw_node import kernels as K


def _bits(a) -> bytes:
    return np.asarray(a, dtype=np.float64).tobytes()


def _vectors(rng, n, shape):
    """Entries of mixed sign over ten decades (1e-5 .. 1e5), as the cores' products see."""
    return rng.standard_normal((n, *shape)) * 10.0 ** rng.uniform(-5, 5, (n, *shape))


def test_dot_is_numpys_matmul_of_two_vectors():
    rng = np.random.default_rng(5)
    for n in (1, 3, 9):
        xs, ys = _vectors(rng, 4000, (n,)), _vectors(rng, 4000, (n,))
        for x, y in zip(xs, ys, strict=True):
            assert _bits(blas.dot(n, x, y)) == _bits(x @ y), (x, y)


def test_dot_keeps_numpys_signed_zero_and_non_finite_values():
    one = np.array([1.0])
    for x in (-0.0, 0.0, math.nan, math.inf, -math.inf):
        a = np.array([x])
        assert _bits(blas.dot(1, a, one)) == _bits(a @ one), x  # -0.0 comes out +0.0
    a = np.array([math.inf, 1.0, -math.inf])
    with np.errstate(invalid="ignore"):
        assert math.isnan(blas.dot(3, a, np.ones(3))) and math.isnan(float(a @ np.ones(3)))


@pytest.mark.parametrize("shape", [(3, 3), (1, 9), (3, 9), (9, 9), (9, 3)])
def test_gemv_is_numpys_matrix_times_vector(shape):
    rng = np.random.default_rng(sum(shape))
    m, n = shape
    y = np.empty(m)
    for A, x in zip(_vectors(rng, 2000, shape), _vectors(rng, 2000, (n,)), strict=True):
        A = np.ascontiguousarray(A)
        blas.gemv(A, x, y)
        assert _bits(y) == _bits(A @ x)


def test_a_numpy_without_its_openblas_is_named(monkeypatch, tmp_path):
    fake = tmp_path / "site" / "numpy" / "__init__.py"
    fake.parent.mkdir(parents=True)
    monkeypatch.setattr(np, "__file__", str(fake))
    with pytest.raises(blas.BlasMissingError, match=r"libscipy_openblas64_.*numpy.libs"):
        blas.openblas_path()


@pytest.fixture(scope="module")
def nav():
    return cores.make_fsw(load_scenario("nominal"), 0).nav


def _random_state(rng, nav):
    """A navigator state near Mars with a random attitude and covariance."""
    r = rng.standard_normal(3)
    r *= (nav.p.req + rng.uniform(-5e3, 1.3e5)) / np.linalg.norm(r)
    v = rng.standard_normal(3) * rng.uniform(1.0, 5e3)
    q = rng.standard_normal(4)
    q /= np.linalg.norm(q)
    L = rng.standard_normal((9, 9))
    return r, v, q, L @ L.T


def test_imu_interval_is_propagates_numpy_form(nav):
    rng = np.random.default_rng(8)
    p = nav.p
    dt = p.cycle
    Q = nav._process_noise(dt)
    C0 = np.ascontiguousarray(p.C_body_imu)
    # a mount that is not the identity, so that the rotation's sums matter
    a, b = 0.3, -1.1
    Cr = np.array([[math.cos(a), -math.sin(a), 0.0], [math.sin(a), math.cos(a), 0.0], [0, 0, 1]])
    Cr = Cr @ np.array([[math.cos(b), 0.0, math.sin(b)], [0.0, 1.0, 0.0], [-math.sin(b), 0, 1]])
    for C in (C0, np.ascontiguousarray(Cr)):
        for _ in range(300):
            r, v, q, P = _random_state(rng, nav)
            dth_imu, dv_imu = rng.standard_normal(3) * 1e-3, rng.standard_normal(3) * 0.5
            prev = rng.standard_normal(3) * 1e-3
            # the numpy form (Navigator.propagate before the fused kernel)
            want = [q.copy(), r.copy(), v.copy(), prev.copy(), P.copy()]
            dth, dv = C @ dth_imu, C @ dv_imu
            w_want, f_want = dth / dt, dv / dt
            scratch = np.empty((9, 9))
            K.strapdown_step(*want[:4], dth, dv, dt, p.gm, p.req, p.j2, want[4], Q, scratch)
            got = [q.copy(), r.copy(), v.copy(), prev.copy(), P.copy()]
            w, f = np.empty(3), np.empty(3)
            K.imu_interval(
                C, dth_imu, dv_imu, dt, *got[:4], p.gm, p.req, p.j2, got[4], Q, np.empty((9, 9)),
                w, f,
            )  # fmt: skip
            for x, y in zip(got + [w, f], want + [w_want, f_want], strict=True):
                assert _bits(x) == _bits(y)


def test_cycle_outputs_are_the_navigators_numpy_forms(nav):
    rng = np.random.default_rng(9)
    p = nav.p
    spin = np.array([0.0, 0.0, p.omega])
    o, o9 = np.empty(12), np.empty(9)
    for _ in range(3000):
        r, v, q, P = _random_state(rng, nav)
        K.cycle_outputs(q, r, v, P, p.omega, p.req, p.rpol, o)
        K.state_outputs(q, r, v, P, p.omega, o9)
        assert _bits(o[:9]) == _bits(o9)
        assert _bits(o[9]) == _bits(norm(r))  # Navigator.altitude() + ground radius
        x, y, z = r.tolist()
        a, b = p.req, p.rpol
        r2 = x * x + y * y + z * z
        h = math.sqrt(r2) - a * b / math.sqrt((b * b * (x * x + y * y) + a * a * z * z) / r2)
        assert _bits(o[10]) == _bits(h)  # Navigator.altitude_above_datum()
        assert _bits(o[11]) == _bits(norm(v - cross(spin, r)))  # |Navigator.v_rel()|


def test_the_navigators_cycle_outputs_match_its_methods(nav):
    h, h_datum, speed = nav.cycle_outputs()
    assert (h, h_datum, speed) == (nav.altitude(), nav.altitude_above_datum(), norm(nav.v_rel()))
    s_kept, s_new = nav.state(3, outputs_current=True), nav.state(3)
    assert s_kept.v_enu.tolist() == s_new.v_enu.tolist()
    assert s_kept.altitude == s_new.altitude and s_kept.up_body.tolist() == s_new.up_body.tolist()


@pytest.mark.parametrize(
    "shape", [(9, 9, 9), (3, 9, 9), (9, 9, 3), (9, 3, 3), (9, 3, 9), (2, 5, 7)]
)
def test_gemm_is_numpys_matrix_product(shape):
    rng = np.random.default_rng(sum(shape) + 1)
    m, n, p = shape
    C = np.empty((m, p))
    for _ in range(1500):
        A, B = _vectors(rng, 1, (m, n))[0], _vectors(rng, 1, (n, p))[0]
        blas.gemm(A, B, C, False)
        assert _bits(C) == _bits(A @ B)
        Bt = np.ascontiguousarray(B.T)
        blas.gemm(A, Bt, C, True)
        assert _bits(C) == _bits(A @ Bt.T)


def test_outer_is_numpys_product_over_a_core_dimension_of_one():
    rng = np.random.default_rng(12)
    C, c = np.empty((9, 9)), np.empty((9, 1))
    for a, b in zip(_vectors(rng, 500, (9,)), _vectors(rng, 500, (9,)), strict=True):
        blas.outer(a, b, C)
        assert _bits(C) == _bits(a[:, None] @ b[None, :])
        blas.outer(a, b[:1], c)
        assert _bits(c) == _bits(a[:, None] @ b[:1].reshape(1, 1))
    z = np.array([-0.0])
    blas.outer(z, np.array([1.0]), c[:1])
    assert _bits(c[:1]) == _bits(z[:, None] @ np.ones((1, 1)))  # +0.0, as numpy's loop


@pytest.mark.parametrize("k", [1, 3])
def test_kalman_apply_is_the_filters_numpy_update(k):
    rng = np.random.default_rng(20 + k)
    Pn, x = np.empty((9, 9)), np.empty(9)
    for _ in range(1000):
        L = rng.standard_normal((9, 9)) * 10.0 ** rng.uniform(-3, 3, 9)
        P = L @ L.T
        H = rng.standard_normal((k, 9)) * 10.0 ** rng.uniform(-2, 3, (k, 9))
        y = rng.standard_normal(k) * 10.0
        Rm = np.eye(k) * rng.uniform(0.01, 100.0)
        Sinv = np.linalg.inv(H @ P @ H.T + Rm)
        # Navigator._apply before the kernel
        G = P @ H.T @ Sinv
        IKH = np.eye(9) - G @ H
        want_P, want_x = IKH @ P @ IKH.T + G @ Rm @ G.T, G @ y
        K.kalman_apply(P, H, y, Rm, Sinv, Pn, x)
        assert _bits(Pn) == _bits(want_P) and _bits(x) == _bits(want_x)
