"""STALE on ``/diagnostics`` for a managed node that stopped publishing its status.

A live node publishes its status at least every ``edt_ros.diagnostics.HEARTBEAT_S`` of wall time;
one whose process exited, or that, active, sent nothing for ``STALE_AFTER_S``, is published STALE
under its own name by the supervisor (as diagnostic_aggregator does), once each time it goes stale.
A node in another state is being driven by its manager (a configuration that loads the compiled
laws blocks the node for seconds) and is not judged by its silence.
"""

import time

from diagnostic_msgs.msg import DiagnosticArray
from edt_ros.diagnostics import DIAGNOSTICS_TOPIC, STALE, STALE_AFTER_S, status_message
from edt_ros.diagnostics_cdr import read_statuses
from edt_ros.ros_common import PolledGroup, polled_callback, take_all
from rclpy.node import Node

STATUS_DEPTH = 2000
"""Statuses kept between two takes: every node's status of every step taken in 50 ms at
thousands of steps a second, so that a slow one's status is not pushed out by the others'."""


class StaleMonitor:
    """Watches the statuses of ``names`` (in ``namespace``) from ``node``."""

    def __init__(self, node: Node, namespace: str, names: tuple[str, ...]) -> None:
        ns = "/" + namespace.strip("/") if namespace.strip("/") else ""
        self.fqn = {f"{ns}/{name}": name for name in names}
        self.last: dict[str, float] = {}
        """Wall time of the latest status of each active node [s]."""
        self.stamp_ns = 0
        self.stale: set[str] = set()
        self.publisher = node.create_publisher(DiagnosticArray, DIAGNOSTICS_TOPIC, 10)
        # a status a step from each node: polled at each tick (no executor wake-up per message) and
        # read from its bytes (edt_ros.diagnostics_cdr)
        self.subscription = node.create_subscription(DiagnosticArray, DIAGNOSTICS_TOPIC, polled_callback,
                                                     STATUS_DEPTH, raw=True, callback_group=PolledGroup())

    def _on_status(self, data: bytes) -> None:
        stamp_ns, statuses = read_statuses(data)
        for status in statuses:
            if status.name in self.fqn and status.level != STALE:
                if status.values.get("state") == "active":
                    self.last[status.name] = time.monotonic()
                else:
                    self.last.pop(status.name, None)
                self.stale.discard(status.name)
                self.stamp_ns = max(self.stamp_ns, stamp_ns)

    def exited(self, name: str, how: str) -> None:
        """The process of node ``name`` ended (``how``: 'was killed by SIGKILL', ...)."""
        for fqn, short in self.fqn.items():
            if short == name:
                self._publish(fqn, f"process {how}: no status")

    def tick(self) -> None:
        """Take the statuses received, then publish STALE for every node silent for
        :data:`STALE_AFTER_S` (wall time)."""
        for data in take_all(self.subscription):
            self._on_status(data)
        now = time.monotonic()
        for fqn, seen in self.last.items():
            if fqn not in self.stale and now - seen > STALE_AFTER_S:
                self._publish(fqn, f"no status for {now - seen:.1f} s")

    def _publish(self, fqn: str, reason: str) -> None:
        if fqn in self.stale:
            return
        self.stale.add(fqn)
        values = {"wall_time_s": f"{time.time():.3f}"}
        self.publisher.publish(status_message(fqn, STALE, reason, values, self.stamp_ns))
