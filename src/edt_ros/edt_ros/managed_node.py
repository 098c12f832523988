"""What the graph's managed (lifecycle) nodes share: checked configuration, entities made in
``on_configure`` and destroyed in ``on_cleanup``, and the lifecycle state on ``/diagnostics``.

A node is a :class:`ManagedFrame` over a lifecycle node: the frame declares the node's
``PARAMETERS`` in its constructor (:func:`edt_ros.ros_parameters.declare_unchecked`), makes its
status and its wall-time heartbeat, and builds the node's flight state in ``on_configure``
through :func:`configure` (the node's ``build``): the values are checked there, and a bad one
fails the transition with one logged line and an ERROR status naming the parameter, its type and
the reason. A manager (``edt_tools.graph.lifecycle_manager``) drives the
transitions through the standard ``change_state`` service; :func:`bring_up` does the same in
process (tests, tools).
"""

from collections.abc import Callable
from typing import Any

from rclpy.clock import Clock, ClockType
from rclpy.lifecycle import LifecycleNodeMixin, LifecycleState, TransitionCallbackReturn
from rclpy.node import Node
from rclpy.parameter import Parameter

from edt_ros.diagnostics import ERROR, OK, NodeStatus, level_byte
from edt_ros.ros_common import PollingNode
from edt_ros.ros_parameters import ParameterError, ParameterSpec, checked_values, declare_unchecked

SUCCESS, FAILURE = TransitionCallbackReturn.SUCCESS, TransitionCallbackReturn.FAILURE


def parameter_type_name(specs: list[ParameterSpec], name: str) -> str:
    """The declared type of parameter ``name`` ('double', 'integer', ...), or '?'."""
    types = {spec.name: spec.type.name.lower() for spec in specs}
    return types.get(name, "?")


class ManagedPollingNode(LifecycleNodeMixin, PollingNode):
    """A managed node with polled subscriptions (``ros_common.PollingNode``)."""

    def __init__(self, node_name: str, **node_args) -> None:
        PollingNode.__init__(self, node_name, **node_args)
        LifecycleNodeMixin.__init__(self)


class Entities:
    """The publishers, subscriptions and timers a node made between :meth:`mark` and :meth:`keep`,
    destroyed by :meth:`destroy` (``on_cleanup``)."""

    def __init__(self, node: Node) -> None:
        self.node = node
        self.before: tuple[set, set, set] = (set(), set(), set())
        self.made: tuple[list, list, list] = ([], [], [])

    def _now(self) -> tuple[list, list, list]:
        node = self.node
        return list(node.publishers), list(Node.subscriptions.fget(node)), list(node.timers)

    def mark(self) -> None:
        self.before = tuple(set(map(id, group)) for group in self._now())

    def keep(self) -> None:
        self.made = tuple([e for e in group if id(e) not in before]
                          for group, before in zip(self._now(), self.before, strict=True))

    def destroy(self) -> None:
        publishers, subscriptions, timers = self.made
        for timer in timers:
            self.node.destroy_timer(timer)
        for sub in subscriptions:
            self.node.destroy_subscription(sub)
        for pub in publishers:
            self.node.destroy_publisher(pub)
        self.made = ([], [], [])


def configure(node: Node, status: NodeStatus, entities: Entities, specs: list[ParameterSpec],
              declare_problem: str | None,
              build: Callable[[dict[str, Any]], None]) -> TransitionCallbackReturn:
    """``on_configure``: check the parameters, then ``build(values)``; FAILURE (one error line, an
    ERROR status 'parameter <name> (<type>): <reason>') on a bad value."""
    entities.mark()
    try:
        if declare_problem is not None:
            raise ParameterError(declare_problem)
        build(checked_values(node, specs))
    except ParameterError as err:
        entities.keep()
        entities.destroy()
        name, _, why = str(err).partition(":")
        reason = f"parameter {name} ({parameter_type_name(specs, name)}):{why}"
        node.get_logger().error(f"configure failed: {reason}")
        status.state = "unconfigured"
        status.set(ERROR, reason)
        return FAILURE
    entities.keep()
    status.state = "inactive"
    status.set(OK, "configured")
    return SUCCESS


HEARTBEAT_TICK_S = 0.25
"""Wall-time period of the timer that keeps a status going out while sim time stands still [s]."""


class ManagedFrame:
    """What every flight-software node adds to its lifecycle node (first among its bases): its
    ``PARAMETERS`` declared, its status on ``/diagnostics`` (the node's ``status_values``) with a
    wall-time heartbeat, the entities ``on_configure`` makes (the node's ``build``, given the
    checked values) and the shutdown. ``sim_time``: the node runs on ``/clock``."""

    PARAMETERS: list[ParameterSpec] = []

    def __init__(self, node_name: str, sim_time: bool = False, **node_args) -> None:
        if sim_time:
            node_args["parameter_overrides"] = [Parameter("use_sim_time", value=True),
                                                *node_args.get("parameter_overrides", [])]
        super().__init__(node_name, **node_args)
        self.declare_problem = declare_unchecked(self, self.PARAMETERS)
        self.active = False
        self.status = NodeStatus(self, self.status_values)
        self.entities = Entities(self)
        self.wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(HEARTBEAT_TICK_S, self.status.heartbeat, clock=self.wall)

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        return configure(self, self.status, self.entities, self.PARAMETERS, self.declare_problem,
                         self.build)

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.active = False
        return moved(self.status, "finalized", "shut down")


def moved(status: NodeStatus, state: str, message: str, level=OK) -> TransitionCallbackReturn:
    """A transition done: the status shows the new state (published at once)."""
    status.state = state
    status.level, status.message = level_byte(level), message
    status.publish()
    return SUCCESS


def bring_up(node) -> None:
    """Configure and activate ``node`` in process; :class:`ParameterError` with the status's reason
    if it refuses."""
    if node.trigger_configure() != SUCCESS:
        raise ParameterError(node.status.message.removeprefix("parameter "))
    if node.trigger_activate() != SUCCESS:
        raise RuntimeError(f"{node.get_name()}: activation failed: {node.status.message}")


__all__ = ["SUCCESS", "FAILURE", "Entities", "LifecycleState", "ManagedFrame", "ManagedPollingNode",
           "bring_up", "configure", "moved"]
