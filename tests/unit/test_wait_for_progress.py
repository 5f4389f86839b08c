"""edl_ros.node.wait_for_progress, the end-of-run wait of sim_node and the replay player
for the recorder's last messages, on a fake clock: it returns as soon as the count is
reached, waits as long as the count keeps advancing, and gives up only after `timeout`
without an advance."""

from __future__ import annotations

from edl_ros.node import wait_for_progress


class Rig:
    """A recorder's count advancing by `steps[i]` on the i-th spin; each spin is 0.1 s."""

    def __init__(self, steps, start=0):
        self.count, self.t, self.steps, self.spins = start, 0.0, list(steps), 0

    def spin(self):
        self.t += 0.1
        self.count += self.steps[self.spins] if self.spins < len(self.steps) else 0
        self.spins += 1


def _wait(rig, target, timeout):
    return wait_for_progress(lambda: rig.count, target, timeout, rig.spin, lambda: rig.t)


def test_a_count_already_there_returns_at_once_without_spinning():
    rig = Rig([], start=10)
    assert _wait(rig, 10, 1.0) and rig.spins == 0


def test_it_waits_as_long_as_the_count_advances_even_past_the_timeout():
    # one message every 0.5 s for 3 s: 6 s of waiting in all, never 1 s without progress
    rig = Rig([1 if i % 5 == 4 else 0 for i in range(60)])
    assert _wait(rig, 12, 1.0)
    assert rig.count == 12 and rig.t > 5.9


def test_it_gives_up_after_the_timeout_without_an_advance():
    rig = Rig([1, 1, 1])  # three messages, then nothing
    assert not _wait(rig, 5, 1.0)
    assert rig.count == 3
    assert 1.3 < rig.t < 1.45  # the last advance at 0.3 s, then the first spin past 1 s more
