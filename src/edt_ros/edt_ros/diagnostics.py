"""A node's health on ``/diagnostics``: one ``DiagnosticStatus`` (level, message, named values).

Built from ``diagnostic_msgs`` directly (no diagnostic_updater) and published as CDR bytes
(``edt_ros.diagnostics_cdr``). A node keeps one :class:`NodeStatus`; it sets the level and the
reason as they change (:meth:`NodeStatus.set`, which publishes at once on a change of level or
reason) and gives its named values through a callback. The status is also published once per
:data:`HEARTBEAT_S` of wall time, so that a monitor tells a live node whose sim time stands still
(a plant waiting for a command) from a dead one (:data:`STALE_AFTER_S`), and on every
:meth:`NodeStatus.tick` at least ``period_s`` of sim time after the last one. A node ticks once per
lockstep step, so a step longer than ``period_s`` gives one periodic status, not one per
``period_s`` it spans. The header stamp is the node's latest sim time [ns]; the value
``wall_time_s`` the wall clock (Unix time, s) when it was sent, so that a recorded status says when
it showed.
"""

import time
from collections.abc import Callable

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.node import Node

from edt_ros.diagnostics_cdr import status_cdr
from edt_ros.ros_parameters import ParameterSpec

DIAGNOSTICS_TOPIC = "/diagnostics"
OK, WARN, ERROR, STALE = (DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR,
                          DiagnosticStatus.STALE)
LEVEL_NAMES = {OK: "OK", WARN: "WARN", ERROR: "ERROR", STALE: "STALE"}
HEARTBEAT_S = 1.0
"""Wall time between two statuses of a node that has nothing new to say [s]."""
STALE_AFTER_S = 3.0
"""A node without a status for this long (wall time) is STALE to a monitor [s]."""
HARDWARE_ID = "edt"
DIAGNOSTICS_PERIOD = ParameterSpec(
    "diagnostics_period_s", 1.0, "Sim time between two statuses on /diagnostics besides those on a "
    "change of level and the wall-time heartbeat (at most one a step); 0: every step [s]", 0.0, 86400.0,
    True)


def level_byte(level) -> bytes:
    """A level as the message field takes it (``bytes`` of one octet)."""
    return level if isinstance(level, bytes) else bytes([int(level)])


def status_message(name: str, level, message: str, values: dict[str, object], stamp_ns: int) -> bytes:
    """The CDR bytes of one ``DiagnosticArray`` holding the status of ``name`` (values shown with
    ``str``; ``edt_ros.diagnostics_cdr``)."""
    return status_cdr(name, level_byte(level)[0], message, HARDWARE_ID,
                      {k: _text(v) for k, v in values.items()}, stamp_ns)


def _text(value: object) -> str:
    if isinstance(value, float):
        return f"{value:.9g}"
    return str(value)


class NodeStatus:
    """The status a node publishes on ``/diagnostics`` under its fully qualified name."""

    def __init__(self, node: Node, values: Callable[[], dict[str, object]], period_s: float = 1.0) -> None:
        self.node = node
        self.name = node.get_fully_qualified_name()
        self.values = values
        self.publisher = node.create_publisher(DiagnosticArray, DIAGNOSTICS_TOPIC, 10)
        self.level = OK
        self.message = "unconfigured"
        self.state = "unconfigured"
        """The node's lifecycle state (``managed_node`` sets it at each transition)."""
        self.stamp_ns = 0
        self.period_ns = int(round(period_s * 1e9))
        self.next_ns = 0
        self.last_wall = 0.0

    def set(self, level, message: str) -> None:
        """The node's level and its reason; published at once if either changed."""
        level = level_byte(level)
        if level == self.level and message == self.message:
            return
        self.level, self.message = level, message
        self.publish()

    def tick(self, stamp_ns: int) -> None:
        """The node's sim time moved to ``stamp_ns``: a status if ``period_s`` of it has passed."""
        self.stamp_ns = stamp_ns
        if stamp_ns >= self.next_ns:
            self.publish()

    def heartbeat(self) -> None:
        """A wall-time timer's call: a status if none went out for :data:`HEARTBEAT_S`."""
        if time.monotonic() - self.last_wall >= HEARTBEAT_S:
            self.publish()

    def publish(self) -> None:
        try:
            values = self.values()
        except AttributeError:  # a node not configured yet has no flight state to show
            values = {}
        values = {"state": self.state, **values, "wall_time_s": f"{time.time():.3f}"}
        self.last_wall = time.monotonic()
        if self.period_ns:
            self.next_ns = self.stamp_ns - self.stamp_ns % self.period_ns + self.period_ns
        try:
            self.publisher.publish(status_message(self.name, self.level, self.message, values, self.stamp_ns))
        except RuntimeError:  # a context shutting down: the status is lost with the node
            pass
