"""The process main of the fault tests' helper nodes (lossy_relay.py, rogue_publisher.py)."""

import sys
import time
from collections.abc import Callable

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node


def run_helper(factory: Callable[[], Node]) -> None:
    """Spin the node ``factory`` makes until SIGINT, calling its ``write_stats`` every 0.5 s and at
    the end (the test reads the figures after the node stopped)."""
    rclpy.init(args=sys.argv)
    node = factory()
    last = 0.0
    try:
        while rclpy.ok():
            if time.monotonic() - last > 0.5:
                node.write_stats()
                last = time.monotonic()
            rclpy.spin_once(node, timeout_sec=0.2)
    except (KeyboardInterrupt, ExternalShutdownException):  # SIGINT, whichever rclpy saw first
        pass
    finally:
        node.write_stats()
        node.destroy_node()
        rclpy.try_shutdown()
