"""Spinning an rclpy executor until a condition holds, for a bounded wall time."""

import time
from collections.abc import Callable

SPIN_S = 0.05
"""The longest one turn of the executor waits for work [s]."""


def spin_until(executor, predicate: Callable[[], bool], limit_s: float,
               each_turn: Callable[[], None] | None = None) -> bool:
    """Spin ``executor`` until ``predicate()`` (True) or for ``limit_s`` of wall time (False);
    ``each_turn()`` runs at every turn while the predicate is false, before the clock is read."""
    deadline = time.monotonic() + limit_s
    while not predicate():
        if each_turn is not None:
            each_turn()
        if time.monotonic() > deadline:
            return False
        executor.spin_once(timeout_sec=SPIN_S)
    return True
