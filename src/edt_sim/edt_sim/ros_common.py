"""What every edt node shares: topic names, QoS profiles and the process entry point."""

import sys
from collections.abc import Callable

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from edt_sim.ros_parameters import ParameterError

ELEMENTS_TOPIC = "elements"
CURRENT_TOPIC = "tether_current"
LAW_TOPIC = "current_law"
TRANSFER_ACTION = "transfer"

STEP_QOS = QoSProfile(history=HistoryPolicy.KEEP_ALL, depth=1000,
                      reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
"""Per-step topics (elements, tether current): reliable and keep-all, so that a subscriber that
falls behind (the recorder) slows the lockstep loop down instead of losing messages."""

LAW_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""The current law: latched, so that a controller that starts late still gets the latest law."""


def fast_executor(context: rclpy.context.Context | None = None) -> rclpy.executors.Executor:
    """rclpy's events executor (several times the lockstep rate of the default one), if present."""
    try:
        from rclpy.experimental import EventsExecutor
    except ImportError:
        return SingleThreadedExecutor(context=context)
    return EventsExecutor(context=context)


def run_node(factory: Callable[[], Node],
             executor_factory: Callable[[], rclpy.executors.Executor] = fast_executor) -> int:
    """Create and spin a node; a node that refuses its parameters exits 2 with the reason.

    The guidance passes ``SingleThreadedExecutor``: under the events executor the action
    server's waiting ``execute`` coroutine is re-run on every spin and burns a core.
    """
    rclpy.init(args=sys.argv)
    node = None
    try:
        try:
            node = factory()
        except ParameterError as err:
            print(f"[FATAL] refusing to start: parameter {err}", file=sys.stderr)
            return 2
        executor = executor_factory()
        executor.add_node(node)
        # spin_once in a loop: EventsExecutor.spin() does not run steady-clock timers here
        while rclpy.ok():
            try:
                executor.spin_once(timeout_sec=0.1)
            except Exception:
                if rclpy.ok():
                    raise
                # a callback that ran while SIGINT shut the context down: a normal stop
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
