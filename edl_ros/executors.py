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
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # rclpy is imported only where an executor is made: the launcher
    from rclpy.executors import Executor  # checks the kind without loading it
    from rclpy.node import Node

KINDS = ("events", "single")


def kind() -> str:
    k = os.environ.get("EDL_EXECUTOR", "events").strip().lower() or "events"
    if k not in KINDS:
        raise ValueError(f"EDL_EXECUTOR={k!r}: expected one of {', '.join(KINDS)}")
    return k


def for_node(node: Node) -> Executor:
    """A new executor of the configured kind with `node` added."""
    from rclpy.executors import SingleThreadedExecutor

    if kind() == "events":
        from rclpy.experimental import EventsExecutor

        ex = EventsExecutor(context=node.context)
    else:
        ex = SingleThreadedExecutor(context=node.context)
    ex.add_node(node)
    return ex
