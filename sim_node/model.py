"""The arrays of one multi-body configuration (dynamics.Model), the rhs scratch arrays
(Work) and the index constants the hot path shares. Plain data; see dynamics.py for the
state vector and the equations, aero.py for the aerodynamics."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from edl_core.jit import borrow, njit

AERO_NONE = 0
AERO_CAPSULE = 1
AERO_PARACHUTE = 2
AERO_DRAG_AREA = 3

# columns of Model.b_aero_par
AP_SREF, AP_LREF, AP_RX, AP_RY, AP_RZ, AP_CDA, AP_SCALE = range(7)
# columns of Model.pc_par
(
    PC_T_MORTAR,
    PC_T_FULL,
    PC_DISP,
    PC_BR_AMP,
    PC_BR_FREQ,
    PC_BR_T0,
    PC_BR_DUR,
    PC_S_CN,
    PC_S_CA,
    PC_S_CM,
) = range(10)
# columns of the per-body diagnostics
DB_ALPHA, DB_MACH, DB_QBAR, DB_FX, DB_FY, DB_FZ, DB_RHO, DB_INFL = range(8)
# the massless junction's solved point (MCI position, velocity) and a flag that they are set:
# its placeholder state only follows the solved velocity, so the truth reports these
DB_SOLVED, DB_PX = 8, 9  # DB_PX..DB_PX + 5: x, y, z, vx, vy, vz
N_DIAG_BODY = 15
N_AUX = 6
# riser/bridle junction forms (Model.jn[0]; see junction.py)
JN_MASS = 0  # a light 3-DOF point mass with its own states
JN_MASSLESS = 1  # massless, solved on its slow manifold at every evaluation
# Model.jn_stat counters: solves, Newton iterations, clipped lines, unconverged, slack
JS_CALLS, JS_ITERS, JS_CLIPS, JS_FAIL, JS_SLACK = range(5)


class Model(NamedTuple):
    """The arrays of one configuration. Every array field is a view into one of two flat
    buffers, fb (float64) and ib (int64), laid out by lay (see LAYOUT, build): compiled
    entry points take those three arrays and remake the tuple inside numba (from_flat),
    because unboxing a tuple of ~40 arrays at every call from Python costs ~25 us, more
    than a one-body RK4 step. Writes into a field (wrenches, counters) reach the buffers."""

    planet: np.ndarray  # [gm, Req, J2, omega, Rpolar, R gas, gamma, ground sphere radius]
    ground_elev: float  # [m] ground elevation above the datum (flat terrain in the dynamics)
    atm_sc: np.ndarray
    atm_tab: np.ndarray
    wind_sc: np.ndarray  # [h0 AGL m, dh m]
    wind_tab: np.ndarray  # [n, 2] east, north [m/s]
    b_rigid: np.ndarray  # int64 [nb] 1 = 6-DOF, 0 = 3-DOF
    b_gnd: np.ndarray  # int64 [nb] 1 = at rest on the ground (turns with Mars)
    b_off: np.ndarray  # int64 [nb] offset of the body in y
    b_mass: np.ndarray  # [nb] kg
    b_air_vol: np.ndarray  # [nb] m^3 entrained air along body x (apparent mass rho*vol*infl)
    b_air_lat: np.ndarray  # [nb] m^3 apparent volume across the x axis (y, z), same scaling
    b_air_pt: np.ndarray  # [nb, 3] m, point where the apparent mass acts, rel. CG, body frame
    b_J: np.ndarray  # [nb, 3, 3] kg m^2 about the CG, body axes
    b_Jinv: np.ndarray  # [nb, 3, 3]
    b_aero: np.ndarray  # int64 [nb] aero model kind
    b_aero_par: np.ndarray  # [nb, 7] Sref m^2, Lref m, ref point rel. CG (3) m, CdA m^2, scale
    b_aero_pt: np.ndarray  # [nb, 3] m, point whose air-relative velocity gives alpha, rel. CG, body
    b_fext: np.ndarray  # [nb, 3] N, body frame, at the CG
    b_mext: np.ndarray  # [nb, 3] N m, body frame, about the CG
    l_ab: np.ndarray  # int64 [nl, 2] body indices
    l_pa: np.ndarray  # [nl, 3] attachment on body a, rel. CG, body frame (zero for 3-DOF)
    l_pb: np.ndarray  # [nl, 3]
    l_kcl: np.ndarray  # [nl, 3] stiffness N/m, damping N s/m, unstretched length m
    l_on: np.ndarray  # int64 [nl] 1 active
    cap_mach: np.ndarray  # [m]
    cap_alpha: np.ndarray  # [n] rad
    cap_coef: np.ndarray  # [m, n, 3] CA, CN, Cm (body axes, about the reference point)
    cap_cmq: np.ndarray  # [m] pitch-damping sum Cmq + Cmalphadot (per rad)
    pc_alpha: np.ndarray  # [n] rad
    pc_coef: np.ndarray  # [n, 3] CN, CA, Cm about the confluence point
    pc_mach: np.ndarray  # [m]
    pc_mmult: np.ndarray  # [m] multiplier on CA
    pc_infl: np.ndarray  # [k, 2] time since mortar fire / t_full, inflation ratio
    pc_par: np.ndarray  # [10] see PC_*
    wrist: np.ndarray  # [5] on, body index, point rel. CG (3): "wrist mode" parachute drag
    wrist_par: np.ndarray  # [2] parachute reference area m^2, CA at zero alpha
    imu_body: int
    imu_pos: np.ndarray  # [3] m, IMU position rel. that body's CG, body frame
    imu_dcm: np.ndarray  # [3, 3] body -> IMU axes
    jn: np.ndarray  # int64 [2] junction form JN_*, junction body index (-1: none)
    jn_p: np.ndarray  # [8] warm start of the massless junction's spring balance
    jn_stat: np.ndarray  # int64 [5] JS_* counters
    fb: np.ndarray  # the float64 buffer every float field views
    ib: np.ndarray  # the int64 buffer every int field views
    lay: np.ndarray  # int64 [len(LAYOUT), 4]: offset in its buffer, then up to 3 dimensions

    def __reduce__(self):
        # pickled (and deep-copied) as its buffers, so the copy's fields are views into
        # the copy's buffers again: field by field, each view would become an independent
        # array, and writes into one (wrenches, counters) would no longer reach the
        # buffers the compiled code reads (a checkpoint would fly a different vehicle)
        return from_buffers, (self.fb, self.ib, self.lay)


# The Model's fields in order: (name, f = float64 / i = int64, number of dimensions; 0: a
# scalar). build() packs them into two flat buffers; from_flat() remakes the tuple inside
# compiled code from those buffers alone (see the Model docstring).
LAYOUT = (
    ("planet", "f", 1),
    ("ground_elev", "f", 0),
    ("atm_sc", "f", 1),
    ("atm_tab", "f", 2),
    ("wind_sc", "f", 1),
    ("wind_tab", "f", 2),
    ("b_rigid", "i", 1),
    ("b_gnd", "i", 1),
    ("b_off", "i", 1),
    ("b_mass", "f", 1),
    ("b_air_vol", "f", 1),
    ("b_air_lat", "f", 1),
    ("b_air_pt", "f", 2),
    ("b_J", "f", 3),
    ("b_Jinv", "f", 3),
    ("b_aero", "i", 1),
    ("b_aero_par", "f", 2),
    ("b_aero_pt", "f", 2),
    ("b_fext", "f", 2),
    ("b_mext", "f", 2),
    ("l_ab", "i", 2),
    ("l_pa", "f", 2),
    ("l_pb", "f", 2),
    ("l_kcl", "f", 2),
    ("l_on", "i", 1),
    ("cap_mach", "f", 1),
    ("cap_alpha", "f", 1),
    ("cap_coef", "f", 3),
    ("cap_cmq", "f", 1),
    ("pc_alpha", "f", 1),
    ("pc_coef", "f", 2),
    ("pc_mach", "f", 1),
    ("pc_mmult", "f", 1),
    ("pc_infl", "f", 2),
    ("pc_par", "f", 1),
    ("wrist", "f", 1),
    ("wrist_par", "f", 1),
    ("imu_body", "i", 0),
    ("imu_pos", "f", 1),
    ("imu_dcm", "f", 2),
    ("jn", "i", 1),
    ("jn_p", "f", 1),
    ("jn_stat", "i", 1),
)


@njit(inline="always")
def _v1(buf: np.ndarray, lay: np.ndarray, k: int) -> np.ndarray:
    o = lay[k, 0]
    return buf[o : o + lay[k, 1]]


@njit(inline="always")
def _v2(buf: np.ndarray, lay: np.ndarray, k: int) -> np.ndarray:
    o, d0, d1 = lay[k, 0], lay[k, 1], lay[k, 2]
    return buf[o : o + d0 * d1].reshape((d0, d1))


@njit(inline="always")
def _v3(buf: np.ndarray, lay: np.ndarray, k: int) -> np.ndarray:
    o, d0, d1, d2 = lay[k, 0], lay[k, 1], lay[k, 2], lay[k, 3]
    return buf[o : o + d0 * d1 * d2].reshape((d0, d1, d2))


def build(**fields) -> Model:
    """A Model from its fields (every LAYOUT name): the values are copied into the two
    flat buffers and the returned tuple's fields are views into them."""
    missing = [n for n, _, _ in LAYOUT if n not in fields]
    extra = sorted(set(fields) - {n for n, _, _ in LAYOUT})
    if missing or extra:
        raise TypeError(f"Model fields: missing {missing}, unknown {extra}")
    lay = np.zeros((len(LAYOUT), 4), dtype=np.int64)
    parts: dict[str, list[np.ndarray]] = {"f": [], "i": []}
    used = {"f": 0, "i": 0}
    for k, (name, kind, nd) in enumerate(LAYOUT):
        a = np.asarray(fields[name], dtype=np.float64 if kind == "f" else np.int64)
        if a.ndim != nd:
            raise ValueError(f"Model.{name}: {a.ndim} dimensions, expected {nd}")
        lay[k, 0] = used[kind]
        lay[k, 1 : 1 + nd] = a.shape
        parts[kind].append(a.ravel())
        used[kind] += a.size
    fb = np.concatenate(parts["f"] + [np.zeros(1)])  # never empty
    ib = np.concatenate(parts["i"] + [np.zeros(1, dtype=np.int64)])
    return from_buffers(fb, ib, lay)


def from_buffers(fb: np.ndarray, ib: np.ndarray, lay: np.ndarray) -> Model:
    """The Model whose fields are views into fb and ib as laid out in lay (build's
    buffers, or a pickled Model's: see Model.__reduce__)."""
    views = {}
    for k, (name, kind, nd) in enumerate(LAYOUT):
        buf = fb if kind == "f" else ib
        o = int(lay[k, 0])
        if nd == 0:
            views[name] = float(buf[o]) if kind == "f" else int(buf[o])
        else:
            shape = tuple(int(x) for x in lay[k, 1 : 1 + nd])
            views[name] = buf[o : o + int(np.prod(shape))].reshape(shape)
    return Model(**views, fb=fb, ib=ib, lay=lay)


def rebuilt(M: Model, **changes) -> Model:
    """A new Model (new buffers) with some fields replaced."""
    return build(**{**{n: getattr(M, n) for n, _, _ in LAYOUT}, **changes})


@njit
def from_flat(fb: np.ndarray, ib: np.ndarray, lay: np.ndarray) -> Model:
    """The Model whose fields are views into fb (float64) and ib (int64) as laid out in
    lay (rows of LAYOUT: offset, then the shape); numba builds it without unboxing.

    The views have no owner (edl_core.jit.borrow): the compiled code counts no references
    on them, which it otherwise does each time a function binds a field or passes one on
    (an atomic increment and decrement each: a third of a one-body right-hand side's
    time, docs/speed.md). The buffers are the entry point's arguments, which its caller
    keeps alive through the call; no kernel returns a field or keeps one."""
    fb, ib, lay = borrow(fb), borrow(ib), borrow(lay)
    return Model(
        _v1(fb, lay, 0),  # planet
        fb[lay[1, 0]],  # ground_elev
        _v1(fb, lay, 2),  # atm_sc
        _v2(fb, lay, 3),  # atm_tab
        _v1(fb, lay, 4),  # wind_sc
        _v2(fb, lay, 5),  # wind_tab
        _v1(ib, lay, 6),  # b_rigid
        _v1(ib, lay, 7),  # b_gnd
        _v1(ib, lay, 8),  # b_off
        _v1(fb, lay, 9),  # b_mass
        _v1(fb, lay, 10),  # b_air_vol
        _v1(fb, lay, 11),  # b_air_lat
        _v2(fb, lay, 12),  # b_air_pt
        _v3(fb, lay, 13),  # b_J
        _v3(fb, lay, 14),  # b_Jinv
        _v1(ib, lay, 15),  # b_aero
        _v2(fb, lay, 16),  # b_aero_par
        _v2(fb, lay, 17),  # b_aero_pt
        _v2(fb, lay, 18),  # b_fext
        _v2(fb, lay, 19),  # b_mext
        _v2(ib, lay, 20),  # l_ab
        _v2(fb, lay, 21),  # l_pa
        _v2(fb, lay, 22),  # l_pb
        _v2(fb, lay, 23),  # l_kcl
        _v1(ib, lay, 24),  # l_on
        _v1(fb, lay, 25),  # cap_mach
        _v1(fb, lay, 26),  # cap_alpha
        _v3(fb, lay, 27),  # cap_coef
        _v1(fb, lay, 28),  # cap_cmq
        _v1(fb, lay, 29),  # pc_alpha
        _v2(fb, lay, 30),  # pc_coef
        _v1(fb, lay, 31),  # pc_mach
        _v1(fb, lay, 32),  # pc_mmult
        _v2(fb, lay, 33),  # pc_infl
        _v1(fb, lay, 34),  # pc_par
        _v1(fb, lay, 35),  # wrist
        _v1(fb, lay, 36),  # wrist_par
        ib[lay[37, 0]],  # imu_body
        _v1(fb, lay, 38),  # imu_pos
        _v2(fb, lay, 39),  # imu_dcm
        _v1(ib, lay, 40),  # jn
        _v1(fb, lay, 41),  # jn_p
        _v1(ib, lay, 42),  # jn_stat
        fb,
        ib,
        lay,
    )


class Work(NamedTuple):
    """Scratch arrays of one rhs evaluation (allocated once per integration call).

    The hot path passes whole arrays and indices, never slices or many separate array
    arguments: numba pays ~50 ns per array argument or view at every call."""

    F: np.ndarray  # [nb, 3] force, MCI
    Mb: np.ndarray  # [nb, 3] moment about the CG, body frame
    Rs: np.ndarray  # [nb, 3, 3] body -> MCI
    meff: np.ndarray  # [nb] translational inertia (mass + entrained air)
    g: np.ndarray  # [3]
    vr: np.ndarray  # [3] air-relative velocity
    pa: np.ndarray  # [3]
    va: np.ndarray  # [3]
    pb: np.ndarray  # [3]
    vb: np.ndarray  # [3]
    E: np.ndarray  # [3, 3] local ENU axes
    pj: np.ndarray  # [3] massless junction position (MCI)
    vj: np.ndarray  # [3] massless junction velocity
    jq: np.ndarray  # [8, 3] far ends of the junction's lines, relative to jo
    ju: np.ndarray  # [8, 3] their velocities
    jl: np.ndarray  # int64 [8] line index of each (-1 past the last)
    jt: np.ndarray  # [8] solved tension of each
    ja: np.ndarray  # int64 [8] stretched at the spring balance
    jo: np.ndarray  # [3] MCI origin of jq (the first far end)
    jm: np.ndarray  # [4, 3] full balance: -dG/dp rows 0-2, G row 3
    K6: np.ndarray  # [6, 6] a body's inertia with an offset apparent mass (dynamics._am_accel)
    f6: np.ndarray  # [6] its right-hand side, then its solution


# The scratch of one integration call (sim_node.integrator.rk4_steps_m) in two flat
# buffers the caller keeps (work_buffers): the Work of nb bodies, then the RK4 stages
# (5 rows of the state's length m), a trial state (m) and the line lengths before and
# after a step (nl each); int64: the Work's two index arrays.
WORK_FLOATS_PER_BODY = 16  # F, Mb (3 each), Rs (9), meff (1)
WORK_FLOATS_FIXED = 146  # g, vr, pa, va, pb, vb, pj, vj (3 each), E 9, jq, ju 24, jt 8, jo 3,
# jm 12, K6 36, f6 6
WORK_INTS = 16  # jl, ja (8 each)


def work_buffers(nb: int, m: int, nl: int) -> tuple[np.ndarray, np.ndarray]:
    """The (float64, int64) scratch buffers of an integration call of nb bodies, a state of
    length m and nl lines (work_from carves them)."""
    n = WORK_FLOATS_PER_BODY * nb + WORK_FLOATS_FIXED + 6 * m + 2 * nl
    return np.empty(n), np.empty(WORK_INTS, dtype=np.int64)


@njit
def work_from(
    wf: np.ndarray, wi: np.ndarray, nb: int, m: int, nl: int
) -> tuple[Work, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(Work, stages (5, m), trial state (m), lengths before (nl), after (nl)) as views
    with no owner into the caller's buffers (work_buffers; edl_core.jit.borrow: no
    reference counting on them), the Work zeroed as make_work makes it."""
    f, ii = borrow(wf), borrow(wi)
    nw = WORK_FLOATS_PER_BODY * nb + WORK_FLOATS_FIXED
    for k in range(nw):
        f[k] = 0.0
    for k in range(WORK_INTS):
        ii[k] = 0
    o = 0
    F = f[o : o + 3 * nb].reshape((nb, 3))
    o += 3 * nb
    Mb = f[o : o + 3 * nb].reshape((nb, 3))
    o += 3 * nb
    Rs = f[o : o + 9 * nb].reshape((nb, 3, 3))
    o += 9 * nb
    meff = f[o : o + nb]
    o += nb
    g, vr, pa, va = f[o : o + 3], f[o + 3 : o + 6], f[o + 6 : o + 9], f[o + 9 : o + 12]
    pb, vb, pj, vj = f[o + 12 : o + 15], f[o + 15 : o + 18], f[o + 18 : o + 21], f[o + 21 : o + 24]
    o += 24
    E = f[o : o + 9].reshape((3, 3))
    o += 9
    jq = f[o : o + 24].reshape((8, 3))
    o += 24
    ju = f[o : o + 24].reshape((8, 3))
    o += 24
    jt = f[o : o + 8]
    o += 8
    jo = f[o : o + 3]
    o += 3
    jm = f[o : o + 12].reshape((4, 3))
    o += 12
    K6 = f[o : o + 36].reshape((6, 6))
    o += 36
    f6 = f[o : o + 6]
    o += 6
    ws = Work(F, Mb, Rs, meff, g, vr, pa, va, pb, vb, E, pj, vj, jq, ju, ii[0:8], jt, ii[8:16],
              jo, jm, K6, f6)  # fmt: skip
    stages = f[o : o + 5 * m].reshape((5, m))
    o += 5 * m
    ytry = f[o : o + m]
    o += m
    before = f[o : o + nl]
    after = f[o + nl : o + 2 * nl]
    return ws, stages, ytry, before, after


@njit
def make_work(nb: int) -> Work:
    return Work(
        np.zeros((nb, 3)),
        np.zeros((nb, 3)),
        np.zeros((nb, 3, 3)),
        np.zeros(nb),
        np.zeros(3),
        np.zeros(3),
        np.zeros(3),
        np.zeros(3),
        np.zeros(3),
        np.zeros(3),
        np.zeros((3, 3)),
        np.zeros(3),
        np.zeros(3),
        np.zeros((8, 3)),
        np.zeros((8, 3)),
        np.zeros(8, dtype=np.int64),
        np.zeros(8),
        np.zeros(8, dtype=np.int64),
        np.zeros(3),
        np.zeros((4, 3)),
        np.zeros((6, 6)),
        np.zeros(6),
    )


@njit
def pack_cycle(
    y: np.ndarray, ib: np.ndarray, diag_l: np.ndarray, fb: np.ndarray, seen: np.ndarray,
    out: np.ndarray,
) -> int:  # fmt: skip
    """A cycle's state as one int64 buffer, for a second process that builds its truth
    (edl_bench.bagproc): the bits of y, ib and the bits of diag_l whole, then the indices
    of the float buffer's entries whose bits differ from `seen`, then their bits (compared
    as integers, so a -0.0 and a NaN are told apart); `seen` is updated. Returns the length
    used (`out` holds at least len(y) + len(ib) + diag_l.size + 2 len(fb))."""
    yb, fbb, sb = y.view(np.int64), fb.view(np.int64), seen.view(np.int64)
    dl = diag_l.reshape(-1).view(np.int64)
    o = 0
    for j in range(yb.shape[0]):
        out[o] = yb[j]
        o += 1
    for j in range(ib.shape[0]):
        out[o] = ib[j]
        o += 1
    for j in range(dl.shape[0]):
        out[o] = dl[j]
        o += 1
    k = 0
    for j in range(fbb.shape[0]):
        if fbb[j] != sb[j]:
            k += 1
    v = o + k
    for j in range(fbb.shape[0]):
        if fbb[j] != sb[j]:
            sb[j] = fbb[j]
            out[o] = j
            out[v] = fbb[j]
            o += 1
            v += 1
    return v
