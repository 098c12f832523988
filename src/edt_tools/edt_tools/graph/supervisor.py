"""The node processes of one ``edt transfer``: started, watched while the orchestrator waits,
restarted, brought up through their lifecycle, and shut down in order at the end.

Every wait of the orchestrator spins through :meth:`Supervisor.wait`, which meanwhile looks at
the processes: a dead node named in :attr:`Supervision.restart` is marked STALE on
``/diagnostics`` (``stale_monitor``), started again ``restart_delay_s`` later (at most
``max_restarts`` times) and configured and activated again (``lifecycle_manager``); any other
dead node ends the flight with a :class:`TransferError` that names it.
"""

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from rclpy.node import Node

from edt_tools.graph.lifecycle_manager import BringUpError, LifecycleManager
from edt_tools.graph.processes import COMPOSED, Graph, NodeProcess, describe_exit, last_error_line
from edt_tools.graph.spinning import spin_until
from edt_tools.graph.stale_monitor import StaleMonitor
from edt_tools.graph.transfer_errors import TransferError

RECORDER_WAIT_S = 60.0
"""How long the recorder's readers of the transition events are waited for [s]."""
SHUTDOWN_ANSWER_S = 5.0
"""How long the shutdown waits for one lifecycle answer (a hung node holds it up briefly) [s]."""


@dataclass(frozen=True)
class Supervision:
    """What the supervisor does when a node process dies during the flight.

    A dead node named in ``restart`` is started again ``restart_delay_s`` later (at most
    ``max_restarts`` times each). After a guidance restart the goal is sent again for the
    segments that remain: the interrupted segment is re-planned from the elements the new
    guidance sees (meanwhile the controller flies the last law to its segment end, then 0 A).
    A restarted controller gets the latched law and the plant re-publishes the step it waits on.
    Any other dead node (the plant holds the orbit state, the recorder the bag) ends the flight
    with a :class:`TransferError` that names it.
    """

    restart: tuple[str, ...] = ("guidance", "current_controller")
    restart_delay_s: float = 0.5
    max_restarts: int = 3


class Supervisor:
    """Spins ``executor`` (of ``node``) for the orchestrator while it watches the processes of
    ``graph``; ``managed`` are the lifecycle nodes in their bring-up order. ``log.warning`` gets
    each notice (a node died, a shutdown problem); ``check()`` runs at every turn of a wait (a
    stop signal raises from it)."""

    def __init__(self, node: Node, executor, graph: Graph, managed: tuple[str, ...],
                 supervision: Supervision, log, check: Callable[[], None] = lambda: None) -> None:
        self.node = node
        self.executor = executor
        self.graph = graph
        self.managed = managed
        self.supervision = supervision
        self.log = log
        self.check = check
        self.on_tick: Callable[[], None] | None = None
        """Called at every turn of a wait, after the processes were looked at."""
        self.before_restart: dict[str, Callable[[], None]] = {}
        """Called just before the process of the node it is keyed by starts again."""
        self.monitor = StaleMonitor(node, graph.namespace, managed)
        self.manager: LifecycleManager | None = None
        self.restarts: dict[str, int] = {}
        """How many times each node was started again."""
        self.down_since: dict[str, float] = {}
        """When each dead node waiting for its restart was found dead (monotonic) [s]."""
        self.to_bring_up: list[str] = []
        self.bringing_up = False

    def start(self, names: list[str], files: dict[str, Path], log_level: str, compose: bool) -> None:
        """Start the nodes ``names`` (each from its parameter file), or all in one process."""
        if compose:
            self.graph.start_composed(names, [files[name] for name in names], log_level)
        else:
            for name in names:
                self.graph.start(name, files[name], log_level)

    def bring_up(self, recorder: bool) -> None:
        """Configure and activate the managed nodes in order; with ``recorder``, once the
        recorder reads their transition events (the bag holds the whole bring-up)."""
        if recorder:
            ns = "/" + self.graph.namespace.strip("/")
            self.wait_for(lambda: all(self.node.count_subscribers(f"{ns}/{n}/transition_event") >= 1
                                      for n in self.managed), "the recorder", RECORDER_WAIT_S)
        self.manager = LifecycleManager(self.node, self.graph.namespace, self.managed, self.wait)
        self._bring_up(None)

    def wait(self, predicate: Callable[[], bool], limit_s: float) -> bool:
        """Spin until ``predicate()`` (True) or for ``limit_s`` (False), supervising meanwhile."""
        return spin_until(self.executor, predicate, limit_s, self._turn)

    def wait_for(self, predicate: Callable[[], bool], what: str, limit_s: float) -> None:
        """:meth:`wait`, and a :class:`TransferError` naming ``what`` at the limit."""
        if not self.wait(predicate, limit_s):
            raise TransferError(f"timed out after {limit_s:.0f} s waiting for {what}")

    def tick(self) -> None:
        """Look at the processes once: a dead node is marked, restarted and brought up (or ends
        the flight); a silent one is marked STALE."""
        for process in self.graph.dead():
            self._dead(process)
        self.monitor.tick()
        if self.to_bring_up and self.manager is not None and not self.bringing_up:
            self._bring_up_restarted()

    def shut_down(self) -> dict[str, int]:
        """The managed nodes down through their lifecycle in the reverse order (no supervision
        any more), then every process stopped; their exit codes."""
        if self.manager is not None:
            self.manager.spin = self._spin
            self.manager.limit_s = SHUTDOWN_ANSWER_S
            for problem in self.manager.shut_down(self._alive):
                self.log.warning(f"shutdown: {problem}")
        return self.graph.stop_all()

    def _turn(self) -> None:
        self.check()
        self.tick()
        if self.on_tick is not None:
            self.on_tick()

    def _spin(self, predicate: Callable[[], bool], limit_s: float) -> bool:
        return spin_until(self.executor, predicate, limit_s)

    def _alive(self, name: str) -> bool:
        process = self.graph.nodes.get(name) or self.graph.nodes.get(COMPOSED)
        return process is not None and process.alive()

    def _dead(self, node: NodeProcess) -> None:
        sup = self.supervision
        how = describe_exit(node.process.returncode)
        if node.name not in sup.restart or self.restarts.get(node.name, 0) >= sup.max_restarts:
            self.monitor.exited(node.name, how)
            raise TransferError(f"node {node.name} {how}: {last_error_line(node.log_path)}")
        now = time.monotonic()
        if node.name not in self.down_since:
            self.down_since[node.name] = now
            self.monitor.exited(node.name, how)
            self.log.warning(f"node {node.name} {how}; restarting it in {sup.restart_delay_s:g} s")
        elif now - self.down_since[node.name] >= sup.restart_delay_s:
            del self.down_since[node.name]
            if node.name in self.before_restart:
                self.before_restart[node.name]()
            self.graph.restart(node.name)
            self.to_bring_up.append(node.name)
            self.restarts[node.name] = self.restarts.get(node.name, 0) + 1

    def _bring_up(self, names: tuple[str, ...] | None) -> None:
        try:
            self.manager.bring_up(names)
        except BringUpError as err:
            raise TransferError(f"bring-up stopped: {err}") from None

    def _bring_up_restarted(self) -> None:
        """A restarted node comes up unconfigured: configure and activate it."""
        self.bringing_up = True
        try:
            while self.to_bring_up:
                self._bring_up((self.to_bring_up.pop(0),))
        finally:
            self.bringing_up = False
