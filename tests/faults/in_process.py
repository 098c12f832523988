"""Product nodes in the test's own process: a private rclpy Context and an explicit executor."""

import os
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from support.ros_domains import unique_domain


def trusting(node_name: str, *parameters: str) -> list[Parameter]:
    """Overrides that make a product node accept the test node ``node_name``'s writers as the
    graph's own (its ``*_publisher`` parameters, edt_ros.trusted_publishers)."""
    return [Parameter(name, value=node_name) for name in parameters]


class InProcess:
    """A private rclpy Context with an explicit executor; node classes bound to it."""

    def __init__(self) -> None:
        self.domain = unique_domain()
        self.namespace = f"/edt_bad_{os.getpid()}_{self.domain}"
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=self.domain)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.nodes: list[Node] = []

    def bind(self, node_class, overrides: list[Parameter] | None = None):
        """A managed product node created in this context and namespace, configured and activated
        (``edt_ros.managed_node.bring_up``: ParameterError with the reason if it refuses)."""
        from edt_ros.managed_node import bring_up

        node = node_class(context=self.context, namespace=self.namespace,
                          parameter_overrides=list(overrides or []))
        self.add(node)
        bring_up(node)
        return node

    def add(self, node: Node) -> Node:
        self.nodes.append(node)
        self.executor.add_node(node)
        return node

    def node(self, name: str) -> Node:
        return self.add(Node(name, namespace=self.namespace, context=self.context))

    def spin_until(self, predicate, timeout_s: float, what: str) -> None:
        deadline = time.monotonic() + timeout_s
        while not predicate():
            assert time.monotonic() < deadline, f"timed out waiting for {what}"
            self.executor.spin_once(timeout_sec=0.02)

    def spin_for(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.02)

    def close(self) -> None:
        self.executor.shutdown()
        for node in self.nodes:
            node.destroy_node()
        rclpy.try_shutdown(context=self.context)
