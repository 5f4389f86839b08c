"""Packing a train (bodies, states, lines) into the state vector y and the arrays of
dynamics.Model, and back. Done at every configuration change."""

from __future__ import annotations

import numpy as np

from edl_core import blas
from edl_core.rotation import rpy_to_dcm

from . import dynamics as dyn
from .aero_tables import ParachuteAero
from .train import Environment, Train
from .vehicle import Vehicle


def pack(
    train: Train, aux: np.ndarray, env: Environment, v: Vehicle, pa: ParachuteAero
) -> tuple[np.ndarray, dyn.Model]:
    """(y, Model) of the train: body states then the IMU accumulators `aux`."""
    bodies, lines = train.bodies, train.lines
    nb, nl = len(bodies), len(lines)
    off = np.zeros(nb, dtype=np.int64)
    n = 0
    for i, b in enumerate(bodies):
        off[i] = n
        n += 13 if b.rigid else 6
    y = np.concatenate(train.states + [aux])
    l_ab = np.zeros((nl, 2), dtype=np.int64)
    l_pa = np.zeros((nl, 3))
    l_pb = np.zeros((nl, 3))
    l_kcl = np.zeros((nl, 3))
    for i, ln in enumerate(lines):
        a, c = train.index(ln.body_a), train.index(ln.body_b)
        l_ab[i] = (a, c)
        ba, bc = bodies[a], bodies[c]
        l_pa[i] = ln.point_a - ba.cg if ba.rigid else 0.0
        l_pb[i] = ln.point_b - bc.cg if bc.rigid else 0.0
        l_kcl[i] = (ln.stiffness, ln.damping, ln.unstretched_length)
    imu_b = train.carrier_of("lander")
    imu_pos = v.imu_position - bodies[imu_b].cg if imu_b >= 0 else np.zeros(3)
    pc_par = np.zeros(10)
    pc_par[dyn.PC_T_MORTAR] = train.t_mortar
    pc_par[dyn.PC_T_FULL] = pa.inflation_time
    pc_par[dyn.PC_DISP] = pa.dispersion
    pc_par[dyn.PC_BR_AMP] = pa.breathing[0]
    pc_par[dyn.PC_BR_FREQ] = pa.breathing[1]
    pc_par[dyn.PC_BR_T0] = train.t_mortar
    pc_par[dyn.PC_BR_DUR] = pa.breathing[2]
    pc_par[dyn.PC_S_CN : dyn.PC_S_CM + 1] = pa.sensitivity
    wrist = np.zeros(5)
    wrist_par = np.zeros(2)
    if train.wrist is not None:
        wb = train.index(train.wrist.body)
        wrist[0], wrist[1] = 1.0, wb
        wrist[2:5] = train.wrist.point - bodies[wb].cg
        wrist_par = np.array([pa.reference_area, pa.coef[0, 1]])
    atm_sc, atm_tab = env.atmosphere.arrays()
    w_sc, w_tab = env.winds.arrays()
    ca = v.capsule_aero
    M = dyn.build(
        planet=np.append(env.planet.as_array(), env.ground_radius),
        ground_elev=float(env.site.ground_elevation),
        atm_sc=atm_sc,
        atm_tab=atm_tab,
        wind_sc=w_sc,
        wind_tab=w_tab,
        b_rigid=np.array([1 if b.rigid else 0 for b in bodies], dtype=np.int64),
        b_gnd=np.array([1 if b.name in train.grounded else 0 for b in bodies], dtype=np.int64),
        b_off=off,
        b_mass=np.array([b.mass for b in bodies]),
        b_air_vol=np.array([b.air_volume for b in bodies]),
        b_air_lat=np.array([b.air_lateral for b in bodies]),
        b_air_pt=np.ascontiguousarray(np.array([b.air_point for b in bodies], float)),
        b_J=np.ascontiguousarray(np.array([b.J for b in bodies])),
        b_Jinv=np.ascontiguousarray(np.array([np.linalg.inv(b.J) for b in bodies])),
        b_aero=np.array([b.aero_kind for b in bodies], dtype=np.int64),
        b_aero_par=np.ascontiguousarray(np.array([b.aero_par for b in bodies])),
        b_aero_pt=np.ascontiguousarray(np.array([b.aero_point for b in bodies], float)),
        b_fext=np.zeros((nb, 3)),
        b_mext=np.zeros((nb, 3)),
        l_ab=l_ab,
        l_pa=l_pa,
        l_pb=l_pb,
        l_kcl=l_kcl,
        l_on=np.ones(nl, dtype=np.int64),
        cap_mach=ca.mach,
        cap_alpha=ca.alpha,
        cap_coef=ca.coef,
        cap_cmq=ca.cmq,
        pc_alpha=pa.alpha,
        pc_coef=np.ascontiguousarray(pa.coef),
        pc_mach=pa.mach,
        pc_mmult=pa.mach_mult,
        pc_infl=pa.inflation,
        pc_par=pc_par,
        wrist=wrist,
        wrist_par=wrist_par,
        imu_body=int(imu_b),
        imu_pos=imu_pos,
        imu_dcm=rpy_to_dcm(v.imu_rpy).T,  # body -> IMU axes
        jn=np.array(
            [
                dyn.JN_MASSLESS if v.massless_junction else dyn.JN_MASS,
                train.index("junction") if train.has("junction") else -1,
            ],
            dtype=np.int64,
        ),
        jn_p=np.zeros(8),
        jn_stat=np.zeros(5, dtype=np.int64),
    )
    return y, M


def refresh_body(M: dyn.Model, train: Train, i: int, v: Vehicle) -> None:
    """Write body i of `train` (its mass properties changed, its name, parts and the
    state vector's layout not) into M in place, and reset what pack starts from (the
    junction's warm start and counters, the lines all on, the external wrenches): M is then
    equal to the model pack() would build for the train."""
    b = train.bodies[i]
    M.b_rigid[i] = 1 if b.rigid else 0
    M.b_gnd[:] = [1 if x.name in train.grounded else 0 for x in train.bodies]
    M.b_mass[i] = b.mass
    M.b_air_vol[i] = b.air_volume
    M.b_air_lat[i] = b.air_lateral
    M.b_air_pt[i] = np.asarray(b.air_point, float)
    M.b_J[i] = b.J
    if blas.inv(np.ascontiguousarray(b.J, dtype=float), M.b_Jinv[i]) != 0:  # numpy's inv
        raise np.linalg.LinAlgError(f"Singular matrix: the inertia of body {b.name!r}")
    M.b_aero[i] = b.aero_kind
    M.b_aero_par[i] = b.aero_par
    M.b_aero_pt[i] = np.asarray(b.aero_point, float)
    for j, ln in enumerate(train.lines):
        if train.index(ln.body_a) == i:
            M.l_pa[j] = ln.point_a - b.cg if b.rigid else 0.0
        if train.index(ln.body_b) == i:
            M.l_pb[j] = ln.point_b - b.cg if b.rigid else 0.0
    if train.carrier_of("lander") == i:
        M.imu_pos[:] = v.imu_position - b.cg
    M.b_fext[:] = 0.0
    M.b_mext[:] = 0.0
    M.l_on[:] = 1
    M.jn_p[:] = 0.0
    M.jn_stat[:] = 0


def unpack(y: np.ndarray, M: dyn.Model, train: Train) -> tuple[Train, np.ndarray]:
    """The train with its states read back from y, and the IMU accumulators."""
    states = []
    for i, b in enumerate(train.bodies):
        o = int(M.b_off[i])
        states.append(y[o : o + (13 if b.rigid else 6)].copy())
    return train.with_states(states), y[-dyn.N_AUX :].copy()
