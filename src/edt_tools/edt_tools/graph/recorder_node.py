"""The recorder node: every message of the edt topics, raw CDR, into a rosbag2 MCAP bag.

On a bare machine (no rosbag2) this does what ``ros2 bag record -s mcap`` does for the edt
topics, with ``rosbags``. Each message is stored as received (no deserialisation); its bag
timestamp is the simulation time of its header stamp, read from the CDR bytes, so the same
flight gives the same bag. On SIGINT/SIGTERM the queued messages are drained and the bag closed.

A recorder that is killed (``kill -9``) cannot write the MCAP summary and footer, nor
``metadata.yaml``; so that the bag stays readable up to the kill, the pending chunk is closed and
flushed to the file every ``flush_period_s`` of wall time (``edt_tools.bag_io.reader.read_bag``
reads such a truncated bag, ``reindex_bag`` rewrites it complete).

The subscriptions are polled (``ros_common.PolledGroup``): every ``poll_period_s`` the recorder
takes all that arrived, so a message does not wake it and the lockstep loop keeps the CPU. The
process spins the events executor, which leaves a ``PollingNode``'s polled subscriptions alone
and sleeps between polls for less CPU than ``SingleThreadedExecutor``'s wait set.
"""

import struct
import sys
import time
from pathlib import Path

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from edt_core.physics.sim_time import NS_PER_S
from edt_ros.diagnostics import DIAGNOSTICS_TOPIC
from edt_ros.ros_common import (
    CURRENT_TOPIC,
    ELEMENTS_TOPIC,
    ELEMENTS_TRUTH_TOPIC,
    LAW_QOS,
    LAW_TOPIC,
    LIBRATION_TOPIC,
    STEP_QOS,
    PolledGroup,
    PollingNode,
    fast_executor,
    polled_callback,
    stop_on_signals,
    take_all,
)
from edt_ros.ros_parameters import ParameterError, ParameterSpec, declare_parameters
from lifecycle_msgs.msg import TransitionEvent
from rclpy.qos import HistoryPolicy, QoSProfile
from rosbags.rosbag2 import StoragePlugin, Writer

from edt_msgs.msg import CurrentLaw, LibrationState, OrbitalElements, TetherCurrent
from edt_tools.bag_io.typestore import edt_typestore
from edt_tools.graph.parameters import MANAGED_NODES

RECORD_LAW_QOS = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=LAW_QOS.reliability,
                            durability=LAW_QOS.durability)
"""The laws as the nodes publish them (reliable, latched) but keep-all on this side: with the
nodes' keep-last-1 history, a law that arrives before the recorder took the one before it would
replace it in the reader, and the bag would miss a segment's law."""
TOPICS = ((ELEMENTS_TOPIC, OrbitalElements, STEP_QOS), (CURRENT_TOPIC, TetherCurrent, STEP_QOS),
          (LAW_TOPIC, CurrentLaw, RECORD_LAW_QOS))
RECORD_EVENT_QOS = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=LAW_QOS.reliability)
"""The statuses and the lifecycle transition events: reliable, volatile, every one kept."""
HEALTH_TOPICS = ((DIAGNOSTICS_TOPIC, DiagnosticArray, RECORD_EVENT_QOS),
                 *((f"{name}/transition_event", TransitionEvent, RECORD_EVENT_QOS) for name in MANAGED_NODES))
"""The nodes' health: their statuses and their lifecycle transitions."""
TRUTH_TOPICS = ((ELEMENTS_TRUTH_TOPIC, OrbitalElements, STEP_QOS),)
"""Recorded with ``record_truth``: the truth beside the measured elements (a navigation sensor)."""
LIBRATION_TOPICS = ((LIBRATION_TOPIC, LibrationState, STEP_QOS),)
"""Recorded with ``record_libration``: the measured libration (a librating tether)."""

PARAMETERS = [
    ParameterSpec("bag_path", "", "Directory of the bag to create (must not exist)", read_only=True),
    ParameterSpec("flush_period_s", 0.25,
                  "Wall time between flushes of the written messages to the file (what a kill loses) [s]",
                  0.01, 60.0),
    ParameterSpec("poll_period_s", 0.01, "Wall time between takes of the received messages [s]",
                  0.001, 1.0, True),
    ParameterSpec("record_libration", False, "Also record libration (the plant's tether librates) [-]",
                  read_only=True),
    ParameterSpec("record_truth", False, "Also record elements_truth (the plant's navigation sensor "
                  "gives the flight software measured elements) [-]", read_only=True),
]


def header_stamp_ns(data: bytes) -> int:
    """Header stamp of a CDR message whose first field is a std_msgs/Header [ns]."""
    sec, nanosec = struct.unpack_from("<iI", data, 4)
    return sec * NS_PER_S + nanosec





class RecorderNode(PollingNode):
    """Subscribes raw to the edt topics and writes a bag."""

    def __init__(self) -> None:
        # No /clock subscription: bag timestamps are the messages' own sim-time header stamps.
        super().__init__("recorder")
        values = declare_parameters(self, PARAMETERS)
        path = Path(values["bag_path"])
        if not values["bag_path"]:
            raise ParameterError("bag_path: must be given")
        if path.exists():
            raise ParameterError(f"bag_path: {path} exists already (a bag is never overwritten)")
        path.parent.mkdir(parents=True, exist_ok=True)
        self.writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
        self.writer.open()
        self.flush_period_s = values["flush_period_s"]
        self.poll_period_s = values["poll_period_s"]
        self.last_flush = time.monotonic()
        self.unflushed = 0
        store = edt_typestore()
        self.counts: dict[str, int] = {}
        self.polled = []
        group = PolledGroup()
        self.latest_ns = 0
        """The latest sim time the recorder wrote [ns]: the bag time of a transition event."""
        for topic, msg_type, qos in (TOPICS + (TRUTH_TOPICS if values["record_truth"] else ())
                                     + (LIBRATION_TOPICS if values["record_libration"] else ())):
            name = self.resolve_topic_name(topic)
            connection = self.writer.add_connection(name, f"edt_msgs/msg/{msg_type.__name__}",
                                                    typestore=store)
            self.counts[name] = 0
            sub = self.create_subscription(msg_type, topic, polled_callback, qos, raw=True,
                                           callback_group=group)
            self.polled.append((sub, connection, name))
        # the nodes' health, written as it arrives (a few messages a second), so that the bag holds
        # the transitions of the graph's nodes in the order they happened
        for topic, msg_type, qos in HEALTH_TOPICS:
            name = self.resolve_topic_name(topic)
            package = msg_type.__module__.split(".")[0]
            connection = self.writer.add_connection(name, f"{package}/msg/{msg_type.__name__}",
                                                    typestore=store)
            self.counts[name] = 0
            self.create_subscription(msg_type, topic, self._writer_of(connection, name, msg_type), qos,
                                     raw=True)

    def _writer_of(self, connection, name: str, msg_type):
        """The callback that writes a health message: a status at its header stamp, a transition
        event (stamped with the node's own clock, wall or sim) 1 ns after the last one written, at
        the sim time the bag had reached."""
        def write(data: bytes) -> None:
            if self.writer is None:
                return
            if msg_type is TransitionEvent:
                self.latest_ns += 1
                stamp = self.latest_ns
            else:
                stamp = header_stamp_ns(data)
            self.writer.write(connection, stamp, data)
            self.counts[name] += 1
            self.unflushed += 1

        return write

    def poll(self) -> int:
        """Write every message received since the last poll; return how many."""
        written = 0
        for sub, connection, name in self.polled:
            for data in take_all(sub):
                stamp = header_stamp_ns(data)
                self.latest_ns = max(self.latest_ns, stamp)
                self.writer.write(connection, stamp, data)
                self.counts[name] += 1
                written += 1
        self.unflushed += written
        return written

    def poll_and_flush(self) -> None:
        """One poll and a flush if due: what the recorder's main loop (or a container's timer,
        every ``poll_period_s``) does."""
        self.poll()
        self.maybe_flush()

    def maybe_flush(self) -> None:
        """Close the pending MCAP chunk and flush the file, at most every ``flush_period_s``."""
        now = time.monotonic()
        if not self.unflushed or now - self.last_flush < self.flush_period_s:
            return
        self.last_flush = now
        self.unflushed = 0
        storage = getattr(self.writer, "storage", None)  # rosbags' McapWriter
        if storage is None or not hasattr(storage, "close_chunk"):
            return
        if storage.chunk.bio.tell():
            storage.close_chunk()
        storage.bio.flush()

    @property
    def written(self) -> int:
        """How many messages the bag holds so far (every topic, the health topics too)."""
        return sum(self.counts.values())

    def close(self) -> None:
        if self.writer is not None:
            self.writer.close()
            self.writer = None

    def close_and_report(self) -> None:
        """Close the bag and print how many messages of each topic it holds."""
        self.close()
        counts = ", ".join(f"{topic} {n}" for topic, n in self.counts.items())
        print(f"[INFO] recorder: bag closed: {counts}", file=sys.stderr, flush=True)


def main() -> None:
    rclpy.init(args=sys.argv, signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    stop = stop_on_signals()
    try:
        node = RecorderNode()
    except ParameterError as err:
        print(f"[FATAL] refusing to start: parameter {err}", file=sys.stderr)
        rclpy.try_shutdown()
        raise SystemExit(2) from None
    executor = fast_executor()  # a PollingNode: the executor leaves the polled subscriptions alone
    executor.add_node(node)
    try:
        while not stop.is_set():
            executor.spin_once(timeout_sec=node.poll_period_s)  # services; otherwise a sleep
            node.poll_and_flush()
        # drain what DDS already delivered (the polled topics and the health topics' callbacks):
        # stop when nothing arrives for 0.3 s
        idle_since = time.monotonic()
        while time.monotonic() - idle_since < 0.3:
            before = node.written
            executor.spin_once(timeout_sec=node.poll_period_s)
            node.poll()
            if node.written > before:
                idle_since = time.monotonic()
    finally:
        node.close_and_report()
        node.destroy_node()
        rclpy.try_shutdown()
    raise SystemExit(0)
