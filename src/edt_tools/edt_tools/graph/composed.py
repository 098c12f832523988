"""The graph in one process: plant, guidance, current controller and recorder on one executor.

The rclpy counterpart of a component container. The node classes are those that run alone
(``ros2 run edt_sim plant``, ...); only how they start differs. It takes the same parameter
files as the separate nodes, each node reading its own ``/**/<node>`` section::

    ros2 run edt_tools composed --ros-args -r __ns:=/edt --params-file plant.yaml \\
        --params-file guidance.yaml --params-file current_controller.yaml --params-file recorder.yaml

``--nodes plant,guidance,current_controller`` leaves the recorder out (no bag). The topics stay
on DDS with the nodes' QoS: Fast DDS hands a sample to a reader of the same process without the
network, and ``ros2 bag record`` or any other process still subscribes to the graph.

``--executor events`` (default; rclpy's events executor, ``single`` for ``SingleThreadedExecutor``):
the recorder's and the guidance's polled subscriptions stay out of it (``PollingNode``) and are
taken by their own wall-clock timers; the recorder's poll runs on a timer the container adds.

The plant, the guidance and the controller are managed nodes and start unconfigured: a manager
brings them up through their lifecycle services (``edt transfer --compose``, or
``edt_tools lifecycle_manager``). With ``--autostart`` the process brings them up itself, in the
manager's order (``lifecycle_manager.BRING_UP_ORDER``), and a node that refuses its parameters
ends the process with exit 2 and one line naming the node and the parameter.

SIGINT or SIGTERM takes the other nodes off the executor (no step advances after it), then the
recorder takes what its readers hold (its polled topics and its health topics' callbacks) until
every publisher's readers acknowledged every sample (at most ``FLUSH_TIMEOUT_S``), so the bag is
complete; the bag is closed and the process exits 0.
"""

import argparse
import contextlib
import sys
import time
from collections.abc import Callable

import rclpy
from edt_ros.managed_node import bring_up
from edt_ros.ros_common import FLUSH_TIMEOUT_S, fast_executor, spin_until, stop_on_signals
from edt_ros.ros_parameters import ParameterError
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import remove_ros_args

NODE_ORDER = ("plant", "guidance", "current_controller", "recorder")
"""The nodes of the graph, in the order they are created (the managed ones unconfigured)."""

EXECUTORS: dict[str, Callable[[], rclpy.executors.Executor]] = {
    "events": fast_executor,
    "single": SingleThreadedExecutor,
}

ACK_WAIT = Duration(nanoseconds=10_000_000)
"""How long each publisher is asked to wait for acknowledgements per round of the final drain."""


def node_factory(name: str) -> Callable[[], Node]:
    """The class of node ``name``, the one its own executable builds."""
    if name == "plant":
        from edt_sim.plant_node import PlantNode
        return PlantNode
    if name == "guidance":
        from edt_guidance.guidance_node import GuidanceNode
        return GuidanceNode
    if name == "current_controller":
        from edt_guidance.controller_node import ControllerNode
        return ControllerNode
    from edt_tools.graph.recorder_node import RecorderNode
    return RecorderNode


def node_list(text: str) -> tuple[str, ...]:
    """'plant,guidance' -> the named nodes in creation order; ArgumentTypeError if one is unknown."""
    names = {v.strip() for v in text.split(",") if v.strip()}
    unknown = sorted(names - set(NODE_ORDER))
    if unknown or not names:
        raise argparse.ArgumentTypeError(f"unknown node(s) {', '.join(unknown) or '(none given)'}; "
                                         f"choose from {', '.join(NODE_ORDER)}")
    return tuple(n for n in NODE_ORDER if n in names)


class OneLineParser(argparse.ArgumentParser):
    """Bad arguments: exit 2 with one line that names the argument and the reason (no usage)."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message}\n")


def parse_args(argv: list[str]) -> argparse.Namespace:
    parser = OneLineParser(prog="composed", description=__doc__.splitlines()[0])
    parser.add_argument("--nodes", type=node_list, default=NODE_ORDER,
                        help=f"comma-separated nodes to run (default: {','.join(NODE_ORDER)})")
    parser.add_argument("--executor", choices=tuple(EXECUTORS), default="events",
                        help="executor of all the nodes (default: events)")
    parser.add_argument("--autostart", action="store_true",
                        help="configure and activate the managed nodes in process, in the manager's order")
    return parser.parse_args(argv)


def all_acked(publishers: list) -> bool:
    acked = True
    for publisher in publishers:
        with contextlib.suppress(Exception):  # a publisher of a destroyed or invalid entity
            acked = publisher.wait_for_all_acked(ACK_WAIT) and acked
    return acked


def drain(executor: rclpy.executors.Executor, nodes: dict[str, Node],
          timeout_s: float = FLUSH_TIMEOUT_S) -> None:
    """After the spin: the recorder alone stays on ``executor`` (no step advances) and takes what
    its readers hold, the polled topics and the health topics' callbacks, until the readers of
    every publisher (the recorder's among them) acknowledged every sample and nothing more came,
    within ``timeout_s``."""
    recorder = nodes.get("recorder")
    for name, node in nodes.items():
        if name != "recorder":
            executor.remove_node(node)
    publishers = [pub for name, node in nodes.items() if name != "recorder" for pub in node.publishers]
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        before = recorder.written if recorder is not None else 0
        if recorder is not None:
            executor.spin_once(timeout_sec=0.0)
            recorder.poll()
        if all_acked(publishers) and (recorder is None or recorder.written == before):
            break
    if recorder is not None:
        recorder.poll()


def run(argv: list[str]) -> int:
    """Create the nodes, spin them on one executor until a signal, drain, close; the exit code."""
    args = parse_args(remove_ros_args(argv)[1:])
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    nodes: dict[str, Node] = {}
    try:
        from edt_tools.graph.lifecycle_manager import BRING_UP_ORDER

        # the recorder, which creates the bag, after the managed nodes are up (with --autostart),
        # so that a node that refuses its parameters leaves no file behind
        for name in (n for n in args.nodes if n != "recorder"):
            nodes[name] = node_factory(name)()
        for name in (n for n in BRING_UP_ORDER if n in nodes and args.autostart):
            try:
                bring_up(nodes[name])
            except ParameterError as err:
                print(f"[FATAL] refusing to start: {name}: parameter {err}", file=sys.stderr)
                return 2
        if "recorder" in args.nodes:
            try:
                nodes["recorder"] = node_factory("recorder")()
            except ParameterError as err:
                print(f"[FATAL] refusing to start: recorder: parameter {err}", file=sys.stderr)
                return 2
        executor = EXECUTORS[args.executor]()
        for node in nodes.values():
            executor.add_node(node)
        recorder = nodes.get("recorder")
        if recorder is not None:
            recorder.create_timer(recorder.poll_period_s, recorder.poll_and_flush,
                                  clock=Clock(clock_type=ClockType.STEADY_TIME))
        # after the executor is created: the events executor installs handlers of its own that
        # shut the context down at once
        stop = stop_on_signals()
        spin_until(executor, stop)
        drain(executor, nodes)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        recorder = nodes.get("recorder")
        if recorder is not None:
            recorder.close_and_report()
        for node in nodes.values():
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


def main() -> None:
    raise SystemExit(run(sys.argv))
