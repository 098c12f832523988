"""Messages of a topic accepted only from the graph's own writer of it (docs/faults.md, rogue publishers).

Identity: the writer's GID (each DDS writer's unique id, carried with every sample as
``MessageInfo['publisher_gid']``) pinned to the first writer of the topic that belongs to the
expected node (its name, in the reading node's namespace, resolved through graph introspection,
``get_publishers_info_by_topic``). Messages of the pinned writer are delivered; those of any other
writer are counted, logged once per writer (warning) and dropped. A GID, once judged foreign, stays
foreign (GIDs are never reused).

Re-pinning: when the pinned writer leaves the graph (a supervised restart replaced the node; after
a ``kill -9``, once its 5 s lease ran out) the next writer of the expected node is pinned. Until a
sample's writer can be attributed (its node not announced yet, or a second writer of the expected
node while the pinned one is still in the graph: the restart case) the sample is held, not
dropped, for at most ``HOLD_LIMIT_S``; it is delivered, in order, once its writer is pinned.
A second writer of the expected node that outlives the hold beside the pinned one is an impostor.

This protects the graph from other nodes of the domain (a stray graph, a test tool, a mistake);
it does not authenticate: a node that takes the expected name before the real one starts gets
pinned. Authentication is SROS2's job (docker/compose.secure.yaml, docs/container.md).
"""

import inspect
import time
from collections.abc import Callable
from enum import Enum

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.subscription import Subscription

from edt_ros.ros_parameters import ParameterSpec

HOLD_LIMIT_S = 10.0
"""Longest wait for a writer to be attributed [s]: twice the graph's 5 s participant lease."""
RETRY_PERIOD_S = 0.05
"""Wall time between attempts to attribute held samples [s]."""


def publisher_parameter(name: str, node_name: str, topic: str) -> ParameterSpec:
    """The read-only parameter naming the node whose writer of ``topic`` is trusted."""
    return ParameterSpec(name, node_name, f"Node (in this namespace) whose {topic} messages are "
                         "accepted; others are counted, logged once and ignored", read_only=True)


class Verdict(Enum):
    ACCEPT = "accept"
    REJECT = "reject"
    UNKNOWN = "unknown"


def publisher_gid(info: dict) -> bytes:
    """The writer GID of a sample's ``MessageInfo``."""
    return bytes(info["publisher_gid"]["data"])


class PublisherPin:
    """Which writer of ``topic`` speaks for node ``publisher_name`` (in the reader's namespace)."""

    def __init__(self, node: Node, topic: str, publisher_name: str) -> None:
        self.node = node
        self.topic = node.resolve_topic_name(topic)
        self.publisher_name = publisher_name
        self.namespace = node.get_namespace()
        self.pinned: bytes | None = None
        self.foreign: set[bytes] = set()
        self.rejected = 0
        self.held: list[tuple[float, bytes, object]] = []

    def verdict(self, gid: bytes) -> Verdict:
        if gid == self.pinned:
            return Verdict.ACCEPT
        if gid in self.foreign:
            return Verdict.REJECT
        writers = {bytes(info.endpoint_gid): info
                   for info in self.node.get_publishers_info_by_topic(self.topic)}
        info = writers.get(gid)
        if info is None or info.node_name.startswith("_NODE_"):  # rmw's _NODE_NAME_UNKNOWN_
            return Verdict.UNKNOWN
        if info.node_name != self.publisher_name or info.node_namespace != self.namespace:
            return self.reject(gid, f"{info.node_namespace.rstrip('/')}/{info.node_name}")
        if self.pinned is not None and self.pinned in writers:
            return Verdict.UNKNOWN  # the pinned writer is still there: a restart, or an impostor
        if self.pinned is not None:
            self.node.get_logger().info(f"{self.topic}: re-pinned to the new writer of {self.publisher_name}")
        self.pinned = gid
        return Verdict.ACCEPT

    def reject(self, gid: bytes, who: str) -> Verdict:
        self.foreign.add(gid)
        self.node.get_logger().warning(
            f"{self.topic}: ignoring messages of {who} (writer {gid.hex()}): only "
            f"{self.namespace.rstrip('/')}/{self.publisher_name} is accepted")
        return Verdict.REJECT

    def filter(self, samples: list[tuple[object, bytes]]) -> list:
        """The messages of ``samples`` ((message, gid), oldest first) and of the held ones that are
        now attributed to the pinned writer, in order; unattributed ones are held."""
        now = time.monotonic()
        queue = [*self.held, *((now, gid, msg) for msg, gid in samples)]
        self.held = []
        accepted = []
        for since, gid, msg in queue:
            verdict = self.verdict(gid)
            if verdict is Verdict.UNKNOWN and now - since > HOLD_LIMIT_S:
                verdict = self.reject(gid, "an unattributed or second writer")
            if verdict is Verdict.ACCEPT:
                accepted.append(msg)
            elif verdict is Verdict.UNKNOWN:
                self.held.append((since, gid, msg))
            else:
                self.rejected += 1
        return accepted


class _WithInfo:
    """A subscription callback that gets (message, info) under every executor.

    rclpy picks the two-argument form from the callback's signature; this rclpy's EventsExecutor
    then passes the (message, info) tuple as one argument, the other executors as two.
    """

    __signature__ = inspect.Signature([
        inspect.Parameter("msg", inspect.Parameter.POSITIONAL_ONLY),
        inspect.Parameter("info", inspect.Parameter.POSITIONAL_ONLY)])

    def __init__(self, callback: Callable[[object, dict], None]) -> None:
        self.callback = callback

    def __call__(self, *args) -> None:
        msg, info = args if len(args) == 2 else args[0]
        self.callback(msg, info)


def trusted_subscription(node: Node, msg_type, topic: str, qos: QoSProfile, publisher_name: str,
                         callback: Callable[[object], None],
                         raw: bool = False) -> tuple[Subscription, PublisherPin]:
    """A subscription whose ``callback`` gets only the messages of ``publisher_name``'s writer
    (with ``raw``, their serialized CDR bytes)."""
    pin = PublisherPin(node, topic, publisher_name)
    retrying = False  # the retry timer runs only while messages are held

    def deliver(samples: list) -> None:
        nonlocal retrying
        for msg in pin.filter(samples):
            callback(msg)
        if pin.held:
            timer.reset()
            retrying = True
        elif retrying:
            timer.cancel()
            retrying = False

    def on_sample(msg, info: dict) -> None:
        gid = publisher_gid(info)
        if gid == pin.pinned and not pin.held:  # every step's case: no list, no filter, no timer call
            callback(msg)
        else:
            deliver([(msg, gid)])

    timer = node.create_timer(RETRY_PERIOD_S, lambda: deliver([]),
                              clock=Clock(clock_type=ClockType.STEADY_TIME))
    timer.cancel()
    subscription = node.create_subscription(msg_type, topic, _WithInfo(on_sample), qos, raw=raw)
    return subscription, pin
