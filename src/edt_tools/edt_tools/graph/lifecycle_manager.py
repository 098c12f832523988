"""The ordered bring-up and the reverse shutdown of the graph's managed nodes.

Through the standard lifecycle services of each node (``<node>/get_state``, ``<node>/change_state``):
:meth:`LifecycleManager.bring_up` configures every node in :data:`BRING_UP_ORDER`, then activates
them in the same order (the plant last: its first step starts sim time); :meth:`shut_down`
deactivates them in the reverse order and then shuts them down in reverse. A node that refuses a
transition stops the bring-up with :class:`BringUpError`, one line naming the node and the reason
(the reason its status on ``/diagnostics`` gives). Used by ``edt transfer``'s supervisor, the
tests' graphs and the ``lifecycle_manager`` executable (the launch file, the container's compose
file), which brings the named nodes up at its start and down in reverse on SIGINT or SIGTERM.
"""

import sys
import time
from collections.abc import Callable

from diagnostic_msgs.msg import DiagnosticArray
from edt_ros.diagnostics import DIAGNOSTICS_TOPIC
from edt_ros.diagnostics_cdr import read_statuses
from edt_ros.ros_common import PolledGroup, polled_callback, take_all
from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rclpy.node import Node

from edt_tools.graph.stale_monitor import STATUS_DEPTH

BRING_UP_ORDER = ("guidance", "current_controller", "plant")
"""The order of configuration and activation (shutdown: the reverse). The plant is last: once it is
active and its readers are there it publishes step 0."""
SERVICE_WAIT_S = 60.0
"""How long a node's lifecycle services are waited for [s]."""
ANSWER_WAIT_S = 30.0
"""How long one transition is waited for [s]."""

RESEND_S = 5.0
"""A request without an answer after this long is sent again [s]."""

Spin = Callable[[Callable[[], bool], float], bool]
"""``spin(predicate, limit_s)``: spin the manager's node until ``predicate()`` (True) or the limit."""


GOAL_STATES = {Transition.TRANSITION_CONFIGURE: State.PRIMARY_STATE_INACTIVE,
               Transition.TRANSITION_ACTIVATE: State.PRIMARY_STATE_ACTIVE,
               Transition.TRANSITION_DEACTIVATE: State.PRIMARY_STATE_INACTIVE}


class BringUpError(RuntimeError):
    """A node refused a transition (or never answered); the message names it and the reason."""


class LifecycleManager:
    """Drives the lifecycle of the nodes ``names`` (in ``namespace``) from ``node``."""

    def __init__(self, node: Node, namespace: str, names: tuple[str, ...], spin: Spin) -> None:
        self.node = node
        self.names = names
        self.spin = spin
        ns = "/" + namespace.strip("/") if namespace.strip("/") else ""
        self.fqn = {name: f"{ns}/{name}" for name in names}
        self.get = {name: node.create_client(GetState, f"{self.fqn[name]}/get_state") for name in names}
        self.change = {name: node.create_client(ChangeState, f"{self.fqn[name]}/change_state")
                       for name in names}
        self._reasons: dict[str, str] = {}
        self.limit_s = ANSWER_WAIT_S
        """How long one answer is waited for [s] (a shutdown waits less for a hung node)."""
        # polled: the statuses are taken when a reason is asked for (a status a step would otherwise
        # wake the caller's executor for every message)
        self.subscription = node.create_subscription(DiagnosticArray, DIAGNOSTICS_TOPIC, polled_callback,
                                                     STATUS_DEPTH, raw=True, callback_group=PolledGroup())

    @property
    def reasons(self) -> dict[str, str]:
        """The latest reason on /diagnostics of each node, from the statuses received so far."""
        for data in take_all(self.subscription):
            for status in read_statuses(data)[1]:
                for name, fqn in self.fqn.items():
                    if status.name == fqn:
                        self._reasons[name] = status.message
        return self._reasons

    def _call(self, client, request, what: str):
        """The answer to ``request``, sent again every :data:`RESEND_S` while none comes (a request
        sent before the server's reader matched is lost)."""
        if not self.spin(client.service_is_ready, min(SERVICE_WAIT_S, 2 * self.limit_s)):
            raise BringUpError(f"{what}: no lifecycle service after {SERVICE_WAIT_S:g} s")
        deadline = time.monotonic() + self.limit_s
        while time.monotonic() < deadline:
            future = client.call_async(request)
            if self.spin(future.done, min(RESEND_S, max(0.0, deadline - time.monotonic()))) \
                    and future.result() is not None:
                return future.result()
            client.remove_pending_request(future)
        raise BringUpError(f"{what}: no answer after {self.limit_s:g} s")

    def state(self, name: str) -> int:
        """The lifecycle state id of node ``name`` (``lifecycle_msgs/State``)."""
        return self._call(self.get[name], GetState.Request(), f"node {name}").current_state.id

    def transition(self, name: str, transition_id: int, label: str) -> None:
        """Ask node ``name`` for one transition; :class:`BringUpError` naming it and the reason
        if it refuses."""
        request = ChangeState.Request(transition=Transition(id=transition_id))
        self.reasons.pop(name, None)
        before = self.state(name)
        if self._call(self.change[name], request, f"node {name}").success:
            return
        if self.state(name) == GOAL_STATES.get(transition_id) != before:
            return  # a request sent again after its first one was done
        self.spin(lambda: name in self.reasons, 2.0)  # its status says why
        reason = self.reasons.get(name, "refused (no reason on /diagnostics)")
        raise BringUpError(f"node {name}: {label} failed: {reason}")

    def bring_up(self, names: tuple[str, ...] | None = None) -> None:
        """Configure ``names`` (default all) in order, then activate them in order; a node already
        past a step is left there."""
        names = self.names if names is None else names
        for name in names:
            if self.state(name) == State.PRIMARY_STATE_UNCONFIGURED:
                self.transition(name, Transition.TRANSITION_CONFIGURE, "configure")
        for name in names:
            if self.state(name) == State.PRIMARY_STATE_INACTIVE:
                self.transition(name, Transition.TRANSITION_ACTIVATE, "activate")

    def pause(self, name: str) -> None:
        self.transition(name, Transition.TRANSITION_DEACTIVATE, "deactivate")

    def resume(self, name: str) -> None:
        self.transition(name, Transition.TRANSITION_ACTIVATE, "activate")

    def shut_down(self, alive: Callable[[str], bool] = lambda _name: True) -> list[str]:
        """Deactivate the nodes in reverse order, then shut them down in reverse; the nodes that
        could not be asked (dead, or not answering), each with the reason."""
        problems = []
        order = [name for name in reversed(self.names) if alive(name)]
        shutdown = {State.PRIMARY_STATE_UNCONFIGURED: Transition.TRANSITION_UNCONFIGURED_SHUTDOWN,
                    State.PRIMARY_STATE_INACTIVE: Transition.TRANSITION_INACTIVE_SHUTDOWN,
                    State.PRIMARY_STATE_ACTIVE: Transition.TRANSITION_ACTIVE_SHUTDOWN}
        states = {}
        for name in order:
            try:
                states[name] = self.state(name)
                if states[name] == State.PRIMARY_STATE_ACTIVE:
                    self.transition(name, Transition.TRANSITION_DEACTIVATE, "deactivate")
                    states[name] = State.PRIMARY_STATE_INACTIVE
            except BringUpError as err:
                problems.append(str(err))
        for name in order:
            if states.get(name) in shutdown:
                try:
                    self.transition(name, shutdown[states[name]], "shutdown")
                except BringUpError as err:
                    problems.append(str(err))
        return problems


KEEP_UP_S = 1.0
"""How often the executable asks each node's state, to bring a restarted one up again [s]."""


def keep_up(manager: LifecycleManager) -> None:
    """Bring up again every node found unconfigured (a restarted process); one that does not answer
    is left for the next round."""
    for name in manager.names:
        try:
            if manager.state(name) == State.PRIMARY_STATE_UNCONFIGURED:
                manager.bring_up((name,))
                print(f"[INFO] lifecycle_manager: {name} brought up again", file=sys.stderr, flush=True)
        except BringUpError as err:
            print(f"[WARN] lifecycle_manager: {err}", file=sys.stderr, flush=True)


def main() -> None:
    """``ros2 run edt_tools lifecycle_manager --ros-args -p node_names:=[...]``: bring the nodes up
    in order, keep them up until SIGINT or SIGTERM (a restarted one, found unconfigured, is brought
    up again), then shut them down in reverse. Exit 1 with one line if a node refuses its bring-up."""
    import rclpy
    from edt_ros.ros_common import stop_on_signals
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    rclpy.init(args=sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    stop = stop_on_signals()
    node = Node("lifecycle_manager")
    names = tuple(node.declare_parameter("node_names", list(BRING_UP_ORDER)).value)
    # a recorder's readers of the transition events first (at most this long), so that the bag
    # holds the whole bring-up; 0: do not wait (no recorder)
    record_wait_s = float(node.declare_parameter("record_wait_s", 10.0).value)
    executor = SingleThreadedExecutor()
    executor.add_node(node)

    def spin(predicate, limit_s: float) -> bool:
        deadline = time.monotonic() + limit_s
        while not predicate():
            if stop.is_set() or time.monotonic() > deadline:
                return False
            executor.spin_once(timeout_sec=0.05)
        return True

    manager = LifecycleManager(node, node.get_namespace(), names, spin)
    code = 0
    try:
        spin(lambda: all(node.count_subscribers(f"{fqn}/transition_event") >= 1
                         for fqn in manager.fqn.values()), record_wait_s)
        manager.bring_up()
        print(f"[INFO] lifecycle_manager: {', '.join(names)} active", file=sys.stderr, flush=True)
        manager.limit_s = 2.0  # a dead node holds the round up only briefly
        while not stop.is_set():
            executor.spin_once(timeout_sec=KEEP_UP_S)
            keep_up(manager)
        stop.clear()
        for problem in manager.shut_down():
            print(f"[WARN] lifecycle_manager: {problem}", file=sys.stderr, flush=True)
    except BringUpError as err:
        print(f"[FATAL] lifecycle_manager: bring-up stopped: {err}", file=sys.stderr, flush=True)
        code = 1
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    raise SystemExit(code)
