"""The executor every bench process spins (imports rclpy).

Each node spins its own executor, made once (`for_node`): `rclpy.spin_once(node)` uses the
global executor and adds and removes the node on every call, rebuilding its wait set each
time; in the lock-step loop, where every cycle is a handful of single callbacks, that cost
more than the cores' work.

The kind is `EDL_EXECUTOR` in the environment (the launcher's children inherit it):
- `events` (default): rclpy.experimental.EventsExecutor, which dispatches from the
  middleware's event callbacks instead of building and waiting on a wait set per call;
- `single`: rclpy's SingleThreadedExecutor (the wait-set executor), as a fallback.
Both run the callbacks in the spinning thread, one at a time, so the lock-step order and
the recorded bytes are the same with either (tests/bench).

The recorder is the exception: it spins the wait-set executor whatever EDL_EXECUTOR says
(`EDL_RECORDER_EXECUTOR`, default `single`, overrides it for the recorder alone); after
each wake it takes what its subscriptions hold directly and pauses (a third of the CPU
it took woken for every message: edl_ros.recorder, at DRAIN_LIMIT). Why the wait-set
executor: a recorder starved for more than about a second at a time (stopped with SIGSTOP
for 1.5 s every 1.6 s through a drop on the bench) lost whole runs of messages with the
EventsExecutor: a hundred imu increments, or every radar measurement from cycle 1058 to
the end, in 5 of 6 runs (and with shared memory off, or its port health check at 60 s,
still), while the nodes of the loop, never starved, had every one of them. With the
wait-set executor none was lost, in 5 runs; tests/bench/test_recorder_stall.py stops it
twelve times. That was while the sim waited on the recorder's truth/state progress
alone. Waiting on the slowest stream (edl_ros.recorder), the EventsExecutor recorder still
failed that test in 2 of 12 runs alone (one lacked the last 42 radar measurements, 1498 of
1540), and the wait-set one with its direct takes once (the radar measurements from cycle
1172 to the end): a stream held back at the end of the run, the run over before its writer
repaired it. Since the sim also waits at the end for the recorder's last messages
(sim_node.node), both passed every run (6 of 6 and 4 of 4). The recorder keeps the
wait-set executor with its direct takes: it costs less CPU than the EventsExecutor (0.84
and 0.69 against 1.08 and 0.91 ms a cycle through the nominal on the bench, back to
back; the wall time the same within the host's noise). The nodes of the loop keep the
EventsExecutor: a message they lose would stall the lock-step with an error naming the
topic; one the recorder lost would fail the run after it
(edl_bench.launcher.check_recording), but the bag would be short.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # rclpy is imported only where an executor is made: the launcher
    from rclpy.executors import Executor  # checks the kind without loading it
    from rclpy.node import Node

KINDS = ("events", "single")


def kind(var: str = "EDL_EXECUTOR", default: str = "events") -> str:
    """The executor kind `var` in the environment names (`default` when unset or empty)."""
    k = os.environ.get(var, default).strip().lower() or default
    if k not in KINDS:
        raise ValueError(f"{var}={k!r}: expected one of {', '.join(KINDS)}")
    return k


def recorder_kind() -> str:
    """The recorder's executor kind (the wait-set one unless EDL_RECORDER_EXECUTOR says)."""
    return kind("EDL_RECORDER_EXECUTOR", "single")


def for_node(node: Node, which: str | None = None) -> Executor:
    """A new executor with `node` added: of kind `which`, or the configured kind."""
    from rclpy.executors import SingleThreadedExecutor

    which = kind() if which is None else which
    if which not in KINDS:
        raise ValueError(f"executor kind {which!r}: expected one of {', '.join(KINDS)}")
    if which == "events":
        from rclpy.experimental import EventsExecutor

        ex = EventsExecutor(context=node.context)
    else:
        ex = SingleThreadedExecutor(context=node.context)
    ex.add_node(node)
    return ex
