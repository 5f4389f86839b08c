"""summary.json from a bag: events and key figures, units in the names.

Computed from the recorded messages only (edl_bench.bagdata, one decoding pass), so a bag
from the bench, the in-process runner or anywhere else gives the same summary.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np

from edl_core.names import Ev, Source

from .bagdata import RunData, read_run
from .metrics import table1

# past the opening transient, the parachute's trim is the median of its angle of attack
TRIM_AFTER_LINE_STRETCH_S = 20.0
# the sim's ground_contact event reason (sim_node/core.py; EdlEvent.msg): "<body>: on the
# ground at <speed> m/s, ..."
_CONTACT = re.compile(r"^(\w+): on the ground at ([-+0-9.eE]+) m/s")
JETTISONED = ("heatshield", "backshell", "parachute")


def ground_contacts(data: RunData) -> dict[str, float]:
    """Where and how each jettisoned body came down, and how far from the lander (the
    recontact figures): from the sim's ground_contact events and each body's last truth
    state (at rest on the ground it no longer moves in site ENU)."""
    f: dict[str, float] = {}
    td = data.touchdown
    lander = None if td is None else np.asarray(td.position_enu, float)
    landed = set()
    for e in data.events:
        m = _CONTACT.match(e.reason) if e.name == Ev.GROUND_CONTACT else None
        if m is None:
            continue
        body = m.group(1)
        landed.add(body)
        f[f"{body}_ground_contact_time_s"] = float(e.t)
        f[f"{body}_impact_speed_mps"] = float(m.group(2))
        last = data.bodies_last.get(body)
        if last is not None and lander is not None:
            d = last[2][:2] - lander[:2]
            f[f"{body}_east_of_lander_m"] = float(d[0])
            f[f"{body}_north_of_lander_m"] = float(d[1])
            f[f"{body}_distance_from_lander_m"] = float(np.hypot(d[0], d[1]))
    for body in JETTISONED:
        last = data.bodies_last.get(body)
        if last is not None and body not in landed:
            f[f"{body}_altitude_at_end_m"] = float(last[1])
    return f


def figures(data: RunData) -> dict[str, float]:
    f: dict[str, float] = {}
    tr = data.truth
    if tr is None or not len(tr):
        return f
    cyc, t, agl = tr.cycle, tr.t, tr.agl
    rate = np.linalg.norm(tr.w, axis=1)
    f["sim_time_s"] = float(t[-1])
    f["cycles"] = int(cyc[-1])
    riser = tr.line_peak.get("riser")
    f["peak_parachute_force_n"] = float(np.nanmax(riser)) if riser is not None else 0.0
    if np.any(np.isfinite(tr.chute_drag)):
        f["peak_parachute_drag_n"] = float(np.nanmax(tr.chute_drag))
    f["max_capsule_rate_dps"] = float(np.degrees(np.nanmax(rate)))
    # the flight software's command if there is one (closed loop), else the sim's record
    sep = data.event(Ev.LANDER_SEPARATION, Source.FSW) or data.event(Ev.LANDER_SEPARATION)
    if sep is not None:
        k = tr.index_of_cycle(sep.cycle)
        f["separation_time_s"] = float(sep.t)
        f["separation_cycle"] = int(sep.cycle)
        f["separation_agl_m"] = float(agl[k])
        f["descent_speed_at_separation_mps"] = float(-tr.v_enu[k, 2])
        f["rate_at_separation_dps"] = float(np.degrees(rate[k]))
        rad = {int(r.cycle): r for r in data.radar}
        if sep.cycle in rad:
            f["separation_radar_altitude_m"] = float(rad[sep.cycle].altitude)
        ls = data.event(Ev.LINE_STRETCH)
        k0 = tr.index_of_cycle(ls.cycle) if ls else 0
        f["max_capsule_rate_on_parachute_dps"] = float(np.degrees(np.nanmax(rate[k0 : k + 1])))
        # the paper's Table 1 definition as edl_bench.metrics states it (from a near-vertical
        # path), and the window from line stretch beside it
        t1 = table1(data)
        for key in (
            "max_attitude_from_nadir_on_parachute_deg",
            "max_attitude_from_nadir_from_line_stretch_deg",
            "max_attitude_from_nadir_from_heatshield_deg",
            "max_attitude_from_nadir_from_radar_on_deg",
            "max_total_aoa_after_heatshield_deg",
            "max_lateral_rate_on_parachute_dps",
        ):
            if key in t1 and math.isfinite(t1[key]):
                f[key] = t1[key]
        if ls is not None:
            k1 = int(np.searchsorted(t, ls.t + TRIM_AFTER_LINE_STRETCH_S))
            if k1 < k:
                f["parachute_trim_aoa_deg"] = float(np.degrees(np.nanmedian(tr.chute_aoa[k1:k])))
        hs = data.event(Ev.HEATSHIELD_JETTISON, Source.SIM)
        if hs is not None:
            kh = tr.index_of_cycle(hs.cycle)
            f["max_rate_after_heatshield_separation_dps"] = float(
                np.degrees(np.nanmax(rate[kh : k + 1]))
            )
        f["capsule_aoa_at_separation_deg"] = float(np.degrees(tr.aoa[k]))
    td = data.touchdown
    if td is not None:
        f["touchdown_time_s"] = float(td.t)
        f["touchdown_vertical_speed_mps"] = float(td.vertical_speed)
        f["touchdown_horizontal_speed_mps"] = float(td.horizontal_speed)
        f["touchdown_attitude_deg"] = float(math.degrees(td.attitude))
        f["touchdown_rate_dps"] = float(math.degrees(td.rate))
    f.update(ground_contacts(data))
    return f


def event_rows(data: RunData) -> list[dict]:
    return [
        {"name": str(e.name), "t": e.t, "cycle": int(e.cycle), "source": str(e.source),
         "reason": e.reason}
        for e in data.events
    ]  # fmt: skip


def write_summary(
    out_dir: Path,
    bag_dir: Path | None,
    scenario: str,
    mode: str,
    seed: int,
    extra: dict | None = None,
    data: RunData | None = None,
) -> dict:
    data = data or read_run(bag_dir)
    figs = figures(data)
    if extra:
        figs.update(extra)
    summary = {
        "scenario": scenario,
        "mode": mode,
        "seed": seed,
        "events": event_rows(data),
        "figures": figs,
        "bag": None if bag_dir is None else str(bag_dir),
    }
    (Path(out_dir) / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary
