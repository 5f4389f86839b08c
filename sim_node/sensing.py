"""What the truth core reports at a cycle (TruthSim's outputs, sensing.py): the truth
snapshot, the IMU increments, the discrete switches (leg touchdown sensors, separation
switches), the events since the last call, the touchdown record, and the probe the
scripted timeline reads. A mixin of sim_node.core.TruthSim: it reads the state the core
keeps (y, model, train, env, vehicle) and changes none of what the integration carries."""

from __future__ import annotations

import numpy as np

from edl_core.contract import DiscreteSample, Event, ImuSample, Touchdown, Truth
from edl_core.rotation import dcm_from_quat, norm

from . import dynamics as dyn
from .integrator import points_below
from .outputs import motion_snapshot, truth_snapshot


class Sensing:
    def _footpads(self, b: int) -> np.ndarray:
        """The footpads of body b (body frame, relative to its CG) [m]: (3, 3), the same
        array while the legs' state and the body's CG stay as they are (callers only read
        it: the compiled stop function and points_below)."""
        cg = self.train.bodies[b].cg
        key = (self.legs_deployed, cg.tobytes())
        cache = getattr(self, "_pads_cache", None)
        if cache is not None and cache[0] == key:
            return cache[1]
        v = self.vehicle
        st = v.footpad_station if self.legs_deployed else v.stowed_footpad_station
        ang = v.footpad_clock
        pts = np.column_stack(
            [np.full(3, st), v.footpad_radius * np.cos(ang), v.footpad_radius * np.sin(ang)]
        )
        pts = np.ascontiguousarray(pts - cg)
        self._pads_cache = (key, pts)
        return pts

    def _touchdown_record(self, t: float) -> Touchdown:
        i = self.train.carrier_of("lander")
        o = int(self.model.b_off[i])
        y = self.y
        r, v = y[o : o + 3], y[o + 3 : o + 6]
        up = r / norm(r)
        vrel = v - np.cross([0.0, 0.0, self.env.planet.rotation_rate], r)
        vv = -float(np.dot(vrel, up))
        vh = float(norm(vrel + vv * up))
        R = dcm_from_quat(y[o + 6 : o + 10])
        att = float(np.arccos(np.clip(np.dot(R[:, 0], -up), -1.0, 1.0)))
        p_enu = self.env.site.enu_from_mci(self.env.planet, t, r.copy())
        return Touchdown(
            t=t,
            cycle=self.cycle,
            vertical_speed=vv,
            horizontal_speed=vh,
            attitude=att,
            rate=float(norm(y[o + 10 : o + 13])),
            position_enu=np.asarray(p_enu, float),
        )

    def imu(self) -> ImuSample:
        """IMU increments over the cycle that ended at the current cycle."""
        return self._last_imu

    def _diagnose(self) -> None:
        """The right-hand side at the current state, for its diagnostics only: nothing the
        integration carries (peak tensions, the junction's warm start and counters) moves,
        so reading the truth never changes the run."""
        dy = getattr(self, "_dy_scratch", None)
        if dy is None or dy.shape != self.y.shape:
            dy = self._dy_scratch = np.zeros_like(self.y)
        dyn.diagnose(self.t, self.y, self.model, dy, self.diag_b, self.diag_l)

    def probe(self) -> tuple[float, float]:
        """(Mach, CG height above ground) of the body carrying the lander at the current
        cycle, exactly as truth() reports them, without building the whole snapshot or
        evaluating the whole right-hand side (dynamics.probe)."""
        self.probe_ahead = True  # a caller that probes: each integration call probes ahead
        done = self.__dict__.get("_probed")
        if done is not None and done[0] == self.cycle and done[1] is self.train:
            return done[2], done[3]  # taken by the cycle's integration call (TruthSim)
        i = self._carrier_index()
        if i < 0:
            return 0.0, float("nan")
        return dyn.probe(self.model, self.y, i, self.env.ground_radius)

    def _carrier_index(self) -> int:
        """train.carrier_of("lander"), kept while the train is the same object (trains
        are replaced, never edited)."""
        train = self.train
        key = self.__dict__.get("_probe_key")
        if key is None or key[0] is not train:
            key = self._probe_key = (train, train.carrier_of("lander"))
        return key[1]

    def discrete(self) -> DiscreteSample:
        """The discrete switches at the current cycle: leg touchdown sensors close when a
        footpad is on the ground, and chatter closed for the deploy transient after the
        legs snap open; separation switches follow the configuration."""
        i, heatshield_off, alone = self._switch_facts()
        contact = [False, False, False]
        if i >= 0 and self.legs_deployed:
            below = np.zeros(3, dtype=np.bool_)
            points_below(self.model, self.y, i, self._footpads(i), self.env.ground_radius, below)
            contact = below.tolist()
            if 0.0 <= self.t - self.t_leg_deploy <= self.vehicle.leg_deploy_transient:
                contact = [True, True, True]
        return DiscreteSample(
            self.cycle, self.t, contact, self.legs_deployed, heatshield_off, alone
        )

    def _switch_facts(self) -> tuple[int, bool, bool]:
        """(the lander's carrier, heatshield separated, lander separated) of the train,
        kept while the train is the same object (trains are replaced, never edited)."""
        train = self.train
        key = self.__dict__.get("_switch_key")
        if key is None or key[0] is not train:
            i = self._carrier_index()
            alone = i >= 0 and train.bodies[i].parts == ("lander",)
            hs_off = train.has("heatshield") or (
                i >= 0 and "heatshield" not in train.bodies[i].parts
            )
            key = self._switch_key = (train, i, hs_off, alone)
        return key[1], key[2], key[3]

    def take_events(self) -> list[Event]:
        """The events since the last call, in time order: events located inside a step
        (line stretch, touchdown, a jettisoned body's ground contact) are found body by
        body, not in the order they happened (a bag's topic must not go back in time)."""
        out, self.pending_events = self.pending_events, []
        return sorted(out, key=lambda e: e.t)

    def truth(self) -> Truth:
        """The truth state at the current cycle."""
        self._diagnose()
        return truth_snapshot(
            self.train,
            self.y,
            self.model,
            self.diag_b,
            self.diag_l,
            self.env,
            self.t,
            self.cycle,
            self.radar_power,
        )

    def motion(self) -> Truth:
        """The bodies' motion at the current cycle, as truth() gives it, without the
        right-hand side's diagnostics (outputs.motion_snapshot: no lines, no aerodynamic
        figures, no massless junction); nothing in the state or the diagnostics moves."""
        return motion_snapshot(
            self.train, self.y, self.model, self.diag_b, self.env, self.t, self.cycle,
            self.radar_power,
        )  # fmt: skip
