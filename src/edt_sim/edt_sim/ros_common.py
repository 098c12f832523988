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

STEP_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                      reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
"""Per-step topics (elements, tether current): reliable, and a deep history so that a recorder
that falls behind for a while loses nothing."""

LAW_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""The current law: latched, so that a controller that starts late still gets the latest law."""


def run_node(factory: Callable[[], Node]) -> int:
    """Create and spin a node; a node that refuses its parameters exits 2 with the reason."""
    rclpy.init(args=sys.argv)
    node = None
    try:
        try:
            node = factory()
        except ParameterError as err:
            print(f"[FATAL] refusing to start: parameter {err}", file=sys.stderr)
            return 2
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
