"""The parachute body made at line stretch (sim_node/events.line_stretch): its axis along
the bag line, pitched by Table 2's "mortar pitch to parachute" about the confluence."""

from __future__ import annotations

import numpy as np
import pytest
from _physics import environment

from edl_bench.scenario import CONFIG_DIR
from edl_core.params import edited
from edl_core.rotation import dcm_from_quat
from sim_node import events as ev
from sim_node.aero_tables import load_parachute_aero
from sim_node.initial import InitialState, initial_train
from sim_node.vehicle import Vehicle

VEH = CONFIG_DIR / "vehicle" / "phoenix.yaml"


def _stretched(parachute_pitch_deg: float):
    q = {"value": parachute_pitch_deg, "unit": "deg", "source": "E: test"}
    edit = {"mortar.parachute_pitch": q}
    with edited({VEH: edit}):
        v = Vehicle.from_files(VEH, CONFIG_DIR / "vehicle" / "phoenix_aero.yaml")
    env = environment()
    pa = load_parachute_aero(CONFIG_DIR / "vehicle" / "phoenix_parachute.yaml")
    init = InitialState.from_file(CONFIG_DIR / "initial" / "deploy_start.yaml")
    tr, _ = initial_train(env, v, pa, init, False)
    tr = ev.mortar_fire(tr, v, 0.0)
    # put the bag at the stretched distance straight aft of the plate, along the capsule axis
    ic, p_rel = ev.plate_point(tr, v)
    cs = tr.states[ic]
    Rc = dcm_from_quat(cs[6:10])
    plate = cs[0:3] + Rc @ p_rel
    ib = tr.index("parachute_bag")
    tr.states[ib][0:3] = plate - Rc[:, 0] * ev.stow_length(v)
    out = ev.line_stretch(tr, v)
    ip = out.index("parachute")
    ps = out.states[ip]
    conf = ps[0:3] + dcm_from_quat(ps[6:10])[:, 0] * v.parachute["cg_aft_of_confluence"]
    return Rc, dcm_from_quat(ps[6:10]), conf, plate, tr.states[ib][0:3]


@pytest.mark.parametrize("pitch", [180.0, 182.5, 175.0])
def test_the_canopy_is_pitched_about_the_confluence_by_the_mortar_pitch_to_parachute(pitch):
    Rc, Rp, conf, plate, bag = _stretched(pitch)
    # the parachute's x axis (canopy -> confluence) against the bag line (toward the plate)
    line = (plate - bag) / np.linalg.norm(plate - bag)
    off = np.degrees(np.arccos(np.clip(Rp[:, 0] @ line, -1.0, 1.0)))
    assert off == pytest.approx(abs(pitch - 180.0), abs=1e-9)
    # in the capsule's pitch plane: the axis stays normal to the capsule's y axis
    assert abs(Rp[:, 0] @ Rc[:, 1]) < 1e-9  # unit vectors from MCI differences
    # the confluence stays on the bag line, at the same point for every pitch
    _, _, conf0, _, _ = _stretched(180.0)
    assert np.linalg.norm(conf - conf0) < 1e-9
