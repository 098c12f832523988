"""What every edt node shares: topic names, QoS profiles and the process entry point."""

import contextlib
import faulthandler
import signal
import sys
import threading
import time
from collections.abc import Callable

import rclpy
from rclpy.callback_groups import CallbackGroup
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.subscription import Subscription

from edt_ros.ros_parameters import ParameterError

ELEMENTS_TOPIC = "elements"
ELEMENTS_TRUTH_TOPIC = "elements_truth"
"""The truth's elements, published beside the measured ones when the plant has a navigation sensor."""
CURRENT_TOPIC = "tether_current"
LIBRATION_TOPIC = "libration"
"""The measured libration of each step (``LibrationState``), when the plant's tether librates."""
LAW_TOPIC = "current_law"
TRANSFER_ACTION = "transfer"

STEP_QOS = QoSProfile(history=HistoryPolicy.KEEP_ALL, depth=1000,
                      reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
"""Per-step topics (elements, tether current): reliable and keep-all, so that a subscriber that
falls behind (the recorder) slows the lockstep loop down instead of losing messages."""

LAW_HISTORY = 16
"""Laws the guidance's writer keeps for late readers [-]."""

LATEST_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                        reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
"""A per-step topic read by polling: only the latest message is kept."""

LAW_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=LAW_HISTORY,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""The current law: latched, so that a controller that starts late still gets the latest law. The
writer keeps the last ``LAW_HISTORY`` laws, so that a reader whose match comes late (a recorder
discovered after the first segments began, on a loaded machine) still gets every law in order;
the laws before the latest never cover a pending step, so a late controller flies the latest."""


class PolledGroup(CallbackGroup):
    """Callback group whose subscriptions the executor never waits on: the node takes their
    messages itself (:func:`take_all`), so a message does not wake the process.

    Only executors that ask ``can_execute`` honour it (``SingleThreadedExecutor``,
    ``MultiThreadedExecutor``); the events executor takes every message itself, unless the node
    is a :class:`PollingNode`. Give polled subscriptions :func:`polled_callback`, which fails
    loudly if an executor ever runs one.
    """

    def can_execute(self, entity) -> bool:
        return False

    def beginning_execution(self, entity) -> bool:
        return False

    def ending_execution(self, entity) -> None:
        pass


class PollingNode(Node):
    """A node with polled subscriptions (:class:`PolledGroup`) that every executor leaves alone.

    Executors find a node's subscriptions through ``Node.subscriptions``; this one leaves out the
    polled ones, so that an executor that ignores callback groups (the events executor) neither
    takes their messages nor calls :func:`polled_callback`. Under ``SingleThreadedExecutor`` it
    changes nothing (that one filters them out with ``can_execute``).
    """

    @property
    def subscriptions(self):
        return (sub for sub in self._subscriptions if not isinstance(sub.callback_group, PolledGroup))


def polled_callback(_msg) -> None:
    """The callback of a polled subscription: an executor that calls it would lose the message."""
    raise RuntimeError("a polled subscription was executed: make its node a PollingNode, or spin "
                       "it with an executor that honours PolledGroup (SingleThreadedExecutor)")


def take_all(subscription: Subscription) -> list:
    """Every message waiting in a polled subscription's reader, oldest first."""
    return [msg for msg, _gid in take_all_with_gid(subscription)]


def take_all_with_gid(subscription: Subscription) -> list[tuple[object, bytes]]:
    """Every (message, writer GID) waiting in a polled subscription's reader, oldest first."""
    taken = []
    with subscription.handle:  # what the executors do to take a message
        while (item := subscription.handle.take_message(subscription.msg_type, subscription.raw)):
            taken.append((item[0], bytes(item[1]["publisher_gid"]["data"])))
    return taken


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

    SIGINT or SIGTERM ends the spin; before the node goes, each of its publishers waits (at most
    ``FLUSH_TIMEOUT_S`` in all) until every matched reader acknowledged what it sent, so that a
    reader that lost a packet (a loaded machine: a full socket buffer) still gets it resent and
    the recorder's bag holds every message. rclpy's own handler would shut the context down at
    once, and with it the writers.

    Every node runs on the events executor here; a polled node is a :class:`PollingNode`, which
    it leaves alone. It wakes a node for a fraction of the CPU of ``SingleThreadedExecutor``, whose
    every wake rebuilds a wait set of all the node's entities (the guidance's action server and
    parameter services): that CPU is taken from the lockstep pair on a 2-core machine.
    """
    rclpy.init(args=sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    stop = stop_on_signals()
    node = None
    try:
        try:
            node = factory()
        except ParameterError as err:
            print(f"[FATAL] refusing to start: parameter {err}", file=sys.stderr)
            return 2
        executor = executor_factory()
        executor.add_node(node)
        spin_until(executor, stop)
        flush_publishers(node, FLUSH_TIMEOUT_S)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


CONTEXT_CHECK_SPINS = 64
"""``spin_until`` asks ``rclpy.ok()`` (a lock and a handle) once in this many spins."""


def spin_until(executor: rclpy.executors.Executor, stop: threading.Event) -> None:
    """``spin_once`` until ``stop`` is set or the context is shut down.

    spin_once in a loop: EventsExecutor.spin() does not run steady-clock timers here. A lockstep
    step is several spins, so the context is asked only every :data:`CONTEXT_CHECK_SPINS`.
    """
    spins = 0
    while not stop.is_set():
        executor.spin_once(timeout_sec=0.1)
        spins += 1
        if spins % CONTEXT_CHECK_SPINS == 0 and not rclpy.ok():
            return


STOP_DEADLINE_S = 20
"""Longest a node process lasts once SIGINT or SIGTERM asked it to stop [s] (:func:`stop_on_signals`)."""


def stop_on_signals() -> threading.Event:
    """An event set by SIGINT or SIGTERM, in place of rclpy's handler (which would shut the context
    down at once, and with it the writers before they flushed).

    The first signal also arms ``alarm(STOP_DEADLINE_S)``: a process still there then is ended by
    the kernel (SIGALRM's default action), whether it is stuck in the middleware or not, so that a
    node never outlives its orchestrator (PR_SET_PDEATHSIG sends it SIGTERM) by more than that.
    ``faulthandler`` is enabled: a process that the orchestrator ends with SIGABRT for not stopping
    in time (``edt_tools.graph.processes.Graph.stop``) writes the Python stack of every thread to
    its log first.
    """
    faulthandler.enable()
    stop = threading.Event()

    def request(_signum: int, _frame) -> None:
        if not stop.is_set():
            signal.alarm(STOP_DEADLINE_S)
        stop.set()

    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, request)
    return stop


FLUSH_TIMEOUT_S = 2.0
"""Longest wait at shutdown for readers to acknowledge (a dead reader is waited for this long)."""


def flush_publishers(node: Node, timeout_s: float) -> None:
    """Wait until the readers of the node's publishers acknowledged all, within ``timeout_s``."""
    deadline = time.monotonic() + timeout_s
    for publisher in node.publishers:
        left_s = deadline - time.monotonic()
        if left_s <= 0.0:
            return
        with contextlib.suppress(Exception):  # a publisher of a destroyed or invalid entity
            publisher.wait_for_all_acked(Duration(nanoseconds=int(left_s * 1e9)))
