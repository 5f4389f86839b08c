"""Jettisoned bodies reaching the ground (heatshield, backshell, parachute).

The lander's own touchdown is an integration stop located inside the step (core.py,
its footpads against the ground sphere). A jettisoned body needs less: where and how fast
it came down, for recontact studies (the paper names recontact with jettisoned elements as
a use of the simulation). Once per cycle, every body that does not carry the lander and
whose CG has gone below the ground is put at rest on it:

- the contact time and point come from linear interpolation of the CG's height over the
  cycle (the cycle is 50 ms; at 100 m/s the curvature of the path over one cycle is
  below g dt^2 / 8 = 1.2 mm), the point moved radially onto the ground sphere;
- from the contact on the body turns with Mars (dynamics._on_ground): over the rest of the
  cycle the point is carried by Mars' rotation, its velocity is omega x r and its body rate
  Mars' rate in body axes; its attitude is the one it had at the end of the cycle;
- the body is named in Train.grounded, so it stays at rest through later configuration
  changes, and the lines to it keep pulling on their other ends only.

What this is not: an impact model (no bounce, no tumbling on the surface, no terrain). The
impact speed reported is the CG's ground-relative speed at the contact.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from edl_core.frames import rot_z
from edl_core.rotation import dcm_from_quat, norm

from .model import Model
from .train import Environment, Train


@dataclass(frozen=True)
class GroundContact:
    body: str
    t: float  # [s] sim time of the contact (interpolated inside the cycle)
    speed: float  # [m/s] ground-relative CG speed at the contact
    position_enu: np.ndarray  # [m] contact point, landing-site ENU (up = 0 on the ground)


def candidates(train: Train) -> list[int]:
    """Bodies that can land on their own: not the lander's carrier (its touchdown ends the
    run), not the riser/bridle junction, not already on the ground."""
    return [
        i
        for i, b in enumerate(train.bodies)
        if "lander" not in b.parts and b.name != "junction" and b.name not in train.grounded
    ]


def settle(
    train: Train,
    y: np.ndarray,
    y0: np.ndarray,
    model: Model,
    env: Environment,
    t0: float,
    t1: float,
) -> tuple[Train, list[GroundContact]]:
    """Put every candidate body whose CG is below the ground at t1 at rest on it (y and
    model.b_gnd change in place); y0 is the state at t0, the start of the cycle."""
    ground = env.ground_radius
    omega = env.planet.rotation_rate
    w_axis = np.array([0.0, 0.0, omega])
    contacts: list[GroundContact] = []
    for i in candidates(train):
        o = int(model.b_off[i])
        r1 = y[o : o + 3].copy()
        a1 = norm(r1) - ground
        if a1 > 0.0:
            continue
        r0, v0, v1 = y0[o : o + 3], y0[o + 3 : o + 6], y[o + 3 : o + 6].copy()
        a0 = norm(r0) - ground
        f = min(1.0, max(0.0, a0 / (a0 - a1))) if a0 > a1 else 1.0
        tc = t0 + f * (t1 - t0)
        rc = r0 + f * (r1 - r0)
        vc = v0 + f * (v1 - v0)
        speed = norm(vc - np.cross(w_axis, rc))
        rc = rc * (ground / norm(rc))
        r_end = rot_z(omega * (t1 - tc)) @ rc
        y[o : o + 3] = r_end
        y[o + 3 : o + 6] = np.cross(w_axis, r_end)
        if train.bodies[i].rigid:
            R = dcm_from_quat(y[o + 6 : o + 10])
            y[o + 10 : o + 13] = R.T @ w_axis
        model.b_gnd[i] = 1
        name = train.bodies[i].name
        train = replace(train, grounded=train.grounded | {name})
        p_enu = np.asarray(env.site.enu_from_mci(env.planet, tc, rc), float)
        contacts.append(GroundContact(name, tc, speed, p_enu))
    return train, contacts
