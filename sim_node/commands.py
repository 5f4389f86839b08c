"""How the truth core carries out the flight software's commands (TruthSim.apply): the
pyros in their firing order (each a configuration change, events.py), the RCS on-times and
engine duties as cycle-average wrenches on the body carrying the lander, and the propellant
the engines burn leaving the lander's mass. A mixin of sim_node.core.TruthSim: it changes
the core's train and model through the core's own packing methods."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from edl_core.contract import Command, Event
from edl_core.names import Pyro, fault

from . import events as ev
from .assembly import refresh_body

PYRO_ORDER = tuple(Pyro)


class Commands:
    """TruthSim's command side: apply() each cycle, _burn() after each integration."""

    def _set_wrenches(self) -> None:
        """RCS and engine forces on the body carrying the lander (cycle averages)."""
        key = (self.rcs_frac.tobytes(), self.engine_duty.tobytes(), self.propellant > 0.0)
        if key == self._wrench_key:
            return
        self._wrench_key = key
        M = self.model
        M.b_fext[:] = 0.0
        M.b_mext[:] = 0.0
        i = self.train.carrier_of("lander")
        if i < 0:
            return
        cg = self.train.bodies[i].cg
        v = self.vehicle
        if self.propellant <= 0.0:
            self.engine_duty[:] = 0.0
        for th, frac in ((v.rcs, self.rcs_frac), (v.engines, self.engine_duty)):
            if np.any(frac > 0):
                F, Mo = th.wrench(frac, cg)
                M.b_fext[i] += F
                M.b_mext[i] += Mo

    def _check_list(self, vals, n: int, what: str) -> np.ndarray:
        a = np.zeros(n)
        if len(vals) == 0:
            return a
        arr = np.asarray(vals, dtype=float)
        if arr.shape != (n,) or not np.all(np.isfinite(arr)):
            self._event(
                fault("command"),
                f"{what} must be {n} finite numbers, got {list(vals)}; treated as all off",
            )
            return a
        return arr

    def _all_off(self, rcs, duty) -> bool:
        """No thruster or engine on: each list empty, or as long as it must be and all
        exact zeros (what the checked path gives for them too: zero fractions, no fault;
        a NaN is not a zero and takes the checked path)."""
        for vals, n in ((rcs, self.vehicle.rcs.n), (duty, self.vehicle.engines.n)):
            if not len(vals):
                continue
            if len(vals) != n:
                return False
            if type(vals) is list:  # the common form: count the exact zeros (-0.0 is one)
                if vals.count(0.0) != n:
                    return False
            elif any(x != 0.0 for x in vals):
                return False
        return True

    def apply(self, cmd: Command) -> list[Event]:
        """Carry out the flight software's commands for the current cycle."""
        n0 = len(self.pending_events)
        self.radar_power = bool(cmd.radar_power)
        if not cmd.pyro and self._all_off(cmd.rcs_on_time, cmd.engine_duty):
            # the common case; already off with the wrenches set for it: nothing to do
            # (nothing but apply writes the fractions; a new model clears _wrench_key)
            if self._cmd_off and self._wrench_key is not None:
                return []
            self.rcs_frac[:] = 0.0
            self.engine_duty[:] = 0.0
            self._cmd_off = True
            self._set_wrenches()
            return []
        self._cmd_off = False
        self.rcs_frac = np.clip(
            self._check_list(cmd.rcs_on_time, self.vehicle.rcs.n, "rcs_on_time") / self.dt, 0.0, 1.0
        )
        self.engine_duty = np.clip(
            self._check_list(cmd.engine_duty, self.vehicle.engines.n, "engine_duty"), 0.0, 1.0
        )
        for p in sorted(
            set(cmd.pyro), key=lambda x: PYRO_ORDER.index(x) if x in PYRO_ORDER else 99
        ):
            if p in self.fired:
                continue
            why = self._pyro(p)
            if why is None:
                self.fired.add(p)
            else:
                self._event(fault(f"pyro_{p}"), why)
        self._set_wrenches()
        return self.pending_events[n0:]

    def _pyro(self, p: str) -> str | None:
        """Fire one pyro; None if done, else why it could not be."""
        train = self.train
        v = self.vehicle
        if p == Pyro.MORTAR_FIRE:
            if train.carrier_of("parachute_pack") < 0:
                return "no packed parachute on board"
            tr, aux = self._unpacked()
            self._repack(ev.mortar_fire(tr, v, self.t), aux)
            self._event(p, f"mortar fired at {v.mortar['velocity']:.2f} m/s")
        elif p == Pyro.HEATSHIELD_JETTISON:
            if train.has("heatshield") or train.carrier_of("heatshield") < 0:
                return "no heatshield attached"
            tr, aux = self._unpacked()
            self._repack(ev.heatshield_jettison(tr, v), aux)
            self._event(p, "heatshield released")
        elif p == Pyro.LEG_DEPLOY:
            self.legs_deployed = True
            self._stop_cache = None
            self.t_leg_deploy = self.t
            self._event(p, "legs deployed")
        elif p == Pyro.LANDER_SEPARATION:
            i = train.carrier_of("lander")
            if i < 0 or len(train.bodies[i].parts) < 2:
                return "lander not attached"
            tr, aux = self._unpacked()
            self._repack(ev.lander_separation(tr, v), aux)
            self._open_fine(2, self.t)
            self._event(p, "lander released")
        else:
            return f"unknown pyro '{p}'"
        return None

    def _burn(self) -> bool:
        """Propellant used by the engines over the cycle leaves the lander; True if any
        did (the lander's model rows are then rewritten)."""
        if self.propellant <= 0 or self._cmd_off or not self.engine_duty.any():
            return False
        dm = min(self.vehicle.engines.mass_flow(self.engine_duty) * self.dt, self.propellant)
        self.propellant -= dm
        part = self.vehicle.parts["lander"]
        scale = (part.mass - dm) / part.mass
        part.mass -= dm
        part.J = part.J * scale  # propellant spread like the dry mass (estimate)
        i = self.train.carrier_of("lander")
        old = self.train.bodies[i]
        aero = "lander" if old.parts == ("lander",) else "backshell_lander"
        bodies = list(self.train.bodies)
        bodies[i] = self.vehicle.capsule_body(old.name, old.parts, aero)
        # The same model as a repack of the train would give (the state vector is
        # unchanged), written in place: only the lander's rows change (assembly.refresh_body).
        self.train = replace(self.train, bodies=bodies)
        self._jn_total += self.model.jn_stat
        refresh_body(self.model, self.train, i, self.vehicle)
        self._reset_solver()
        return True
