"""edl_core.blas gives numpy's bits on this machine, whatever its OpenBLAS kernels sum in
(no premise: it calls the same library with numpy's arguments), and the navigation's
kernels built on it give the bits of the numpy code they replaced (Navigator.propagate's
C @ dth, C @ dv and divisions; altitude(), altitude_above_datum() and |v_rel()|; the
radar update's measurements, gate figures and covariance update)."""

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
        S = H @ P @ H.T + Rm
        Sinv = np.linalg.inv(S)
        # Navigator._apply before the kernel
        G = P @ H.T @ Sinv
        IKH = np.eye(9) - G @ H
        want_P, want_x = IKH @ P @ IKH.T + G @ Rm @ G.T, G @ y
        assert K.kalman_apply(P, H, y, Rm, S, Pn, x) == 0
        assert _bits(Pn) == _bits(want_P) and _bits(x) == _bits(want_x)


def test_vecmat_and_gesv_are_numpys():
    from edl_core import linalg

    rng = np.random.default_rng(30)
    y = np.empty(9)
    for n in (1, 3, 9):
        for _ in range(1000):
            A = _vectors(rng, 1, (n, n))[0] + np.eye(n)
            b = _vectors(rng, 1, (n,))[0]
            x = b.copy()
            assert blas.gesv(A.copy(), x) == 0 and _bits(x) == _bits(linalg.solve(A, b))
            X = np.eye(n)
            assert blas.gesv(A.copy(), X) == 0 and _bits(X) == _bits(linalg.inv(A))
            if n == 9:
                blas.vecmat(b, A, y)
                assert _bits(y) == _bits(b @ A)
    singular = np.array([[1.0, 2.0], [2.0, 4.0]])
    with pytest.raises(np.linalg.LinAlgError):
        np.linalg.solve(singular, np.ones(2))
    assert blas.gesv(singular.copy(), np.ones(2)) != 0  # numpy raises where info is not 0


def test_pow_is_pythons_power_not_a_product():
    rng = np.random.default_rng(31)
    xs = (rng.standard_normal(100000) * 10.0 ** rng.uniform(-10, 10, 100000)).tolist()
    assert all(_bits(blas.pow(x, 2.0)) == _bits(x**2) for x in xs)
    if blas.JIT_ENABLED:  # the C library's pow is not x * x here (the reason for pow)
        assert any(x * x != x**2 for x in xs)


def _old_update_forms(nav, q, r, v, w, P, alt, s_alt, vel, s_vel):
    """Navigator.update_radar's numpy forms before the compiled measurement kernels: the
    altitude's and the velocity's (H, y, Rm, S, d2)."""
    from edl_core import linalg
    from edl_core.rotation import dcm_from_quat, skew

    p = nav.p
    R = dcm_from_quat(q)
    rn = norm(r)
    u = r / rn
    h_imu = alt - float(u @ (R @ nav.lever))
    H = np.zeros((1, 9))
    H[0, 0:3] = u
    y = np.array([h_imu - (rn - p.ground_radius)])
    Rm = np.array([[s_alt * s_alt]])
    S = H @ P @ H.T + Rm
    a = (H, y, Rm, S, float(y @ linalg.solve(S, y)))
    spin = np.array([0.0, 0.0, p.omega])
    v_b = p.C_body_ant @ vel - cross(w, nav.lever)
    v_rel = v - cross(spin, r)
    var = s_vel * s_vel + (p.att_vel_sigma * (norm(v_rel))) ** 2
    H = np.zeros((3, 9))
    H[:, 0:3] = -skew(spin)
    H[:, 3:6] = np.eye(3)
    H[:, 6:9] = skew(v_rel)
    y, Rm = R @ v_b - v_rel, np.eye(3) * var
    S = H @ P @ H.T + Rm
    return a, (H, y, Rm, S, float(y @ linalg.solve(S, y)))


def test_the_radar_measurement_kernels_are_the_filters_numpy_forms(nav):
    rng = np.random.default_rng(32)
    p = nav.p
    C_ant = np.ascontiguousarray(p.C_body_ant)
    for _ in range(1500):
        r, v, q, P = _random_state(rng, nav)
        w = rng.standard_normal(3) * 0.3
        alt, vel = rng.uniform(0.0, 5e3), rng.standard_normal(3) * rng.uniform(1.0, 200.0)
        s_alt, s_vel = rng.uniform(0.1, 30.0), rng.uniform(0.05, 3.0)
        want_a, want_v = _old_update_forms(nav, q, r, v, w, P, alt, s_alt, vel, s_vel)
        got_a = [np.empty((1, 9)), np.empty(1), np.empty((1, 1)), np.empty((1, 1))]
        d2, info = K.altitude_measurement(q, r, nav.lever, alt, s_alt, p.ground_radius, P, *got_a)
        assert info == 0
        for x, y in zip(got_a + [d2], want_a, strict=True):
            assert _bits(x) == _bits(y)
        got_v = [np.empty((3, 9)), np.empty(3), np.empty((3, 3)), np.empty((3, 3))]
        d2, info = K.velocity_measurement(
            q, r, v, w, nav.lever, p.omega, C_ant, vel, s_vel, p.att_vel_sigma, P, *got_v
        )
        assert info == 0
        for x, y in zip(got_v + [d2], want_v, strict=True):
            assert _bits(x) == _bits(y)


def test_the_snapshots_frame_turn_is_its_numpy_form():
    """sim_node.outputs._turn_and_rows against M = A @ mci_to_fixed(planet, t), its
    quat_from_dcm and _enu_rows, as truth_snapshot formed them before it."""
    from edl_core.frames import mci_to_fixed
    from edl_core.rotation import quat_from_dcm
    from sim_node import outputs as O

    sim = cores.make_sim(load_scenario("nominal"), 0)
    env, model = sim.env, sim.model
    A0 = np.ascontiguousarray(env.enu_axes)
    rng = np.random.default_rng(33)
    nb = len(sim.train.bodies)
    for k in range(400):
        # the site's axes, then random rotations (every branch of Shepperd's method)
        if k:
            Qm, _ = np.linalg.qr(rng.standard_normal((3, 3)))
            A = np.ascontiguousarray(Qm * np.sign(np.linalg.det(Qm)))
        else:
            A = A0
        t = float(rng.uniform(0.0, 1e5))
        y = sim.y * (1.0 + 1e-3 * rng.standard_normal(sim.y.shape))
        diag = rng.standard_normal(sim.diag_b.shape)
        got = [np.empty((nb, 13)), np.empty((nb, 11))]
        om = env.planet.rotation_rate
        ang = -om * t
        O._turn_and_rows(
            float(np.cos(ang)), float(np.sin(ang)), A, y, model.b_off, model.b_rigid, diag,
            om, env.origin_enu, env.ground_radius, *got,
        )  # fmt: skip
        want = [np.empty((nb, 13)), np.empty((nb, 11))]
        M = A @ mci_to_fixed(env.planet, t)
        O._enu_rows(
            y, model.b_off, model.b_rigid, diag, M, quat_from_dcm(M), om, env.origin_enu,
            env.ground_radius, *want,
        )  # fmt: skip
        assert _bits(got[0]) == _bits(want[0]) and _bits(got[1]) == _bits(want[1]), k


def test_the_radars_compiled_pose_is_its_numpy_form():
    """radar_node.scene.Scene.pose (beam_kernel.antenna_pose) against pose_numpy, and the
    beams' directions and ground closing speeds against the products hits() formed."""
    from edl_core.contract import BodyTruth

    radar = cores.make_radar(load_scenario("nominal"), 0)
    scene = radar.scene
    assert scene._compiled
    rng = np.random.default_rng(34)
    for _ in range(2000):
        q = rng.standard_normal(4)
        z3 = np.zeros(3)
        b = BodyTruth(
            name="backshell_lander",
            dof=6,
            parts=("backshell", "lander"),
            cg_station=rng.standard_normal(3),
            position=z3,
            velocity=z3,
            orientation=np.array([0.0, 0.0, 0.0, 1.0]),
            angular_velocity=rng.standard_normal(3) * rng.uniform(1e-4, 3.0),
            position_enu=rng.standard_normal(3) * rng.uniform(1.0, 1e4),
            velocity_enu=rng.standard_normal(3) * rng.uniform(0.1, 300.0),
            orientation_enu=q / np.linalg.norm(q),
            altitude_agl=0.0,
            mass=1.0,
            total_aoa=0.0,
            mach=0.0,
            dynamic_pressure=0.0,
            aero_force=z3,
        )
        got, want = scene.pose(b), scene.pose_numpy(b)
        assert got.D is not None
        for f in ("p", "v", "A", "rate", "up"):
            assert _bits(getattr(got, f)) == _bits(getattr(want, f)), f
        for i, d_ant in enumerate(scene.p.beams):
            d = want.A @ d_ant
            assert _bits(got.D[i]) == _bits(d)
            assert _bits(got.closing[i]) == _bits(float(np.dot(d, want.v)))


def test_the_flight_softwares_kernels_warm_up():
    """fsw_node's start compiles (or loads) every kernel on placeholder values
    (kernels.warm_up): none of them may raise on those (a division by zero in it once
    stopped fsw_node at its start)."""
    K.warm_up()


def test_the_compiled_rotation_matrix_is_dcm_from_quat():
    from edl_core.jit import dcm_of
    from edl_core.rotation import dcm_from_quat

    rng = np.random.default_rng(35)
    for q in rng.standard_normal((5000, 4)) * 10.0 ** rng.uniform(-3, 1, (5000, 1)):
        assert _bits(dcm_of(q)) == _bits(dcm_from_quat(q))
