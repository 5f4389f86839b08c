"""EDL event triggers: small objects with a condition, persistence, an enable window and a
backup.

A trigger is enabled (armed) at some time t_e, normally when the event before it fired.
Its window opens `arm_delay` s later: only from then is its condition evaluated, once per
cycle. It fires when the condition has held for `persistence` consecutive evaluated
cycles, when its backup condition holds, or when its backup timer (`backup_time` s after
enabling: the window's end) runs out, whichever comes first; it fires at most once.
Readings from before the window opens are never looked at, so nothing can be latched
early (the Mars Polar Lander lesson: a leg-deploy transient latched as touchdown).

A pure timer ("15 s after deploy") is a trigger whose condition always holds, with the
delay as its arm_delay.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

# Numerical tolerance (not physical) on times built from cycle counts: 790.15 + 15.0 must
# compare equal to the cycle time 805.15.
TIME_EPS = 1e-6  # [s]

# A condition returns (holds, reason): the reason a str, or a function of no arguments that
# makes it (the text is only needed when the trigger fires, and formatting it in every
# cycle a condition is evaluated cost more than the test itself).
Reason = str | Callable[[], str]
Condition = Callable[[], tuple[bool, Reason]]


def _text(why: Reason) -> str:
    return why if why.__class__ is str else why()


@dataclass(frozen=True)
class Always:
    """A condition that always holds (a pure timer's), a value rather than a closure so a
    sequencer pickles as a checkpoint."""

    why: str = "timer"

    def __call__(self) -> tuple[bool, str]:
        return True, self.why


def always(why: str = "timer") -> Condition:
    return Always(why)


@dataclass
class Trigger:
    name: str
    condition: Condition  # returns (holds, reason text)
    persistence: int = 1
    backup_time: float = math.inf  # [s] after enabling
    arm_delay: float = 0.0  # [s] after enabling before the condition is evaluated
    backup: Condition | None = None  # evaluated in the window; fires at once when it holds
    enabled_at: float | None = None
    fired_at: float | None = None
    reason: str = ""
    count: int = field(default=0)

    def enable(self, t: float) -> None:
        if self.enabled_at is None:
            self.enabled_at = t

    @property
    def fired(self) -> bool:
        return self.fired_at is not None

    @property
    def enabled(self) -> bool:
        return self.enabled_at is not None

    def window_open(self, t: float) -> bool:
        return self.enabled_at is not None and t - self.enabled_at >= self.arm_delay - TIME_EPS

    def _fire(self, t: float, reason: str) -> str:
        self.fired_at, self.reason = t, reason
        return reason

    def evaluate(self, t: float) -> str | None:
        """Returns the firing reason if the trigger fires in this cycle, else None."""
        # not fired and the window open (self.fired, self.window_open(t)), without the calls
        e = self.enabled_at
        if self.fired_at is not None or e is None or not t - e >= self.arm_delay - TIME_EPS:
            return None
        holds, why = self.condition()
        self.count = self.count + 1 if holds else 0
        if self.count >= self.persistence:
            suffix = f" for {self.count} consecutive cycle(s)" if self.persistence > 1 else ""
            return self._fire(t, f"{_text(why)}{suffix}")
        if self.backup is not None:
            b_holds, b_why = self.backup()
            if b_holds:
                return self._fire(t, f"backup: {_text(b_why)}")
        if t - self.enabled_at >= self.backup_time - TIME_EPS:
            return self._fire(t, f"backup timer {self.backup_time:.3f} s expired ({_text(why)})")
        return None
