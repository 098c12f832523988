"""``edt transfer``'s flight: a scenario flown through the ROS 2 node graph, in separate processes (the
command, its arguments and checks: :mod:`edt_tools.cli.transfer_command`).

Starts the recorder (with ``--bag``), the guidance, the current controller and the plant, brings
the managed ones up in order through their lifecycle services (``lifecycle_manager``: a node that
refuses its configuration stops the bring-up with one line naming it and the reason), sends the
``Transfer`` goal (:mod:`edt_tools.graph.transfer_client`), shows progress from the action
feedback, and prints and writes the same result as ``edt simulate`` plus the bag, the number of
control steps and steps per second (:mod:`edt_tools.graph.transfer_result`). All DDS traffic stays
on this machine (:mod:`edt_tools.graph.dds_network`).

Faults (:mod:`edt_tools.graph.supervisor`, docs/faults.md): a guidance or controller process that
dies is marked STALE on ``/diagnostics``, started again, brought up, and, for the guidance, the
goal is sent again for the remaining segments; at the end the nodes are shut down through their
lifecycle in the reverse order before their processes are stopped; a dead plant or recorder ends
the run with an error that names it. A request the guidance cannot serve is refused before any
process starts.

Isolation and signals (:func:`fly_graph`, docs/faults.md): each transfer flies in a ROS domain of
its own, taken under a lock (:mod:`edt_tools.graph.ros_domains`); one told to fly in a domain that
another transfer or graph uses is refused (exit 2). SIGINT, SIGTERM and SIGHUP stop the nodes in
order (:mod:`edt_tools.graph.stop_signals`), close the bag, and end with exit 130, 143 or 129.
"""

import contextlib
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from pathlib import Path

from edt_tools.graph import ros_domains
from edt_tools.graph.dds_network import DISCOVERY_RANGE_ENV, discovery_range, with_discovery_range
from edt_tools.graph.parameters import run_parameters, scenario_overlay, shipped_file, write_parameter_file
from edt_tools.graph.processes import Graph, with_fast_dds_profile
from edt_tools.graph.progress import Progress
from edt_tools.graph.stop_signals import Stopped, StopSignals
from edt_tools.graph.supervisor import Supervision, Supervisor
from edt_tools.graph.transfer_client import TransferClient
from edt_tools.graph.transfer_errors import TransferError, TransferRefusedError
from edt_tools.inputs.scenario import Scenario

__all__ = ["FlightView", "Supervision", "TransferError", "TransferRefusedError", "fly_graph",
           "graph_environment", "node_parameters", "write_parameter_files"]

ANSWER_LIMIT_S = 60.0
"""How long the guidance's action server, and its answer to a goal, are waited for [s]."""
TRUTH_WAIT_S = 10.0
"""How long the truth's elements of the final step are waited for [s]."""


@dataclass
class FlightView:
    """What the ``on_progress`` hook of :func:`fly_graph` sees (called about every 50 ms)."""

    client: TransferClient
    supervisor: Supervisor

    @property
    def graph(self) -> Graph:
        return self.supervisor.graph

    @property
    def laws(self) -> list:
        """Every CurrentLaw received, in order."""
        return self.client.laws

    @property
    def feedback(self):
        """The latest Transfer feedback (sim time in ``elapsed_s``)."""
        return self.client.feedback

    @property
    def restarts(self) -> dict[str, int]:
        return self.supervisor.restarts

    @property
    def goals_sent(self) -> int:
        return self.client.goals_sent


class StderrNotices:
    """The client's and the supervisor's notices as ``edt transfer`` prints them: each warning
    on a line of stderr; info (a goal sent again while the plant starts) not at all."""

    def warning(self, text: str) -> None:
        print(f"edt transfer: {text}", file=sys.stderr)

    def info(self, text: str) -> None:
        pass


def show_feedback(progress: Progress, fb) -> None:
    """A ``Transfer`` feedback on the progress bar."""
    progress.update(fb.elapsed_s, fb.predicted_total_s, fb.segment_index, fb.segment_count)


class LatestMessage:
    """The latest message of one topic (:attr:`msg`, None until the first)."""

    def __init__(self, node, msg_type, topic: str, qos) -> None:
        self.msg = None
        node.create_subscription(msg_type, topic, self._on_message, qos)

    def _on_message(self, msg) -> None:
        self.msg = msg


def node_parameters(scenario: Scenario, control_period_s: float, bag: Path | None,
                    expected_subscribers: int) -> dict[str, dict]:
    """The parameters of each node for this run: the shipped parameter file of the node
    (``share/<package>/config/<node>.yaml``) with the scenario's values on top
    (:func:`edt_tools.graph.parameters.scenario_overlay`)."""
    overlays = scenario_overlay(scenario, control_period_s)
    overlays["plant"]["expected_subscribers"] = expected_subscribers
    # the commands' readers: plant, guidance and the recorder, as many as the elements' readers
    overlays["current_controller"]["expected_subscribers"] = expected_subscribers
    if bag is not None:
        overlays["recorder"] = {"bag_path": str(bag)}
    if scenario.navigation is not None:
        # the truth's readers: this process (the final errors) and the recorder
        overlays["plant"]["expected_truth_subscribers"] = 1 + (bag is not None)
        if bag is not None:
            overlays["recorder"]["record_truth"] = True
    if scenario.libration is not None:  # the libration's readers: the controller and the recorder
        overlays["plant"]["expected_libration_subscribers"] = 1 + (bag is not None)
        if bag is not None:
            overlays["recorder"]["record_libration"] = True
    return run_parameters(overlays)


def write_parameter_files(params: dict[str, dict], folder: Path) -> dict[str, Path]:
    """One ROS 2 parameter file per node (``<node>.params.yaml``, keyed ``/**/<node>``)."""
    paths = {}
    for node, values in params.items():
        comment = (f"Run parameters of {node}: {shipped_file(node)} with the scenario's values "
                   "on top (written by edt transfer).")
        paths[node] = write_parameter_file(folder / f"{node}.params.yaml", node, values, comment)
    return paths


def graph_environment() -> dict[str, str]:
    env = with_discovery_range(dict(os.environ))
    env.setdefault("FASTDDS_BUILTIN_TRANSPORTS", "UDPv4")
    env.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
    return env


def fly_graph(scenario: Scenario, segments: int, control_period_s: float, bag: Path | None,
              run_dir: Path, namespace: str = "/edt", quiet: bool = False,
              log_level: str = "info", timeout_s: float = 3600.0,
              supervision: Supervision | None = None,
              on_progress: Callable[[FlightView], None] | None = None,
              overrides: dict[str, dict] | None = None, domain_id: int | None = None,
              compose: bool = False) -> dict:
    """Fly through the graph; return the JSON result. Raises TransferError naming the failure.

    ``supervision`` says which dead nodes are restarted (default :class:`Supervision`);
    ``on_progress`` is called with a :class:`FlightView` about every 50 ms (fault injection in
    the tests); ``overrides`` sets node parameters on top of the run's; ``compose`` runs every node
    in one process (``edt_tools/composed``; a dead one is not restarted: it ends the flight).

    ``domain_id`` (else ``ROS_DOMAIN_ID`` if set) is the ROS domain of the graph and of this
    process's client; TransferRefusedError if another transfer holds it or a graph is seen in it
    (:func:`edt_tools.graph.ros_domains.graph_in_use`). Without one, the graph gets a free domain.
    A SIGINT, SIGTERM or SIGHUP stops the nodes in order, prints one line that says so and where
    the bag is, and raises SystemExit(128 + the signal's number).
    """
    os.environ[DISCOVERY_RANGE_ENV] = discovery_range()
    # this process's participants too: the look for another graph is quicker with its announcements
    os.environ.update(with_fast_dds_profile(dict(os.environ)))
    try:
        requested = ros_domains.requested_domain(domain_id)
        claim = ros_domains.claim_transfer_domain(requested)
    except ros_domains.DomainUnavailableError as err:
        raise TransferRefusedError(str(err)) from None
    try:
        with claim, StopSignals() as stops:
            if requested is not None:
                reason = ros_domains.graph_in_use(requested, namespace, interrupted=stops.check)
                if reason is not None:
                    raise TransferRefusedError(f"domain {requested}: {reason}; give another "
                                               "--domain-id, or none to get a free one")
            return _fly_graph(scenario, segments, control_period_s, bag, run_dir, namespace, quiet,
                              log_level, timeout_s, supervision, on_progress, overrides, claim.domain,
                              stops, compose)
    except Stopped as stop:
        with contextlib.suppress(OSError):  # a hung-up terminal
            print(f"edt transfer: {stop_summary(stop, bag, run_dir)}", file=sys.stderr, flush=True)
        raise SystemExit(stop.exit_code) from None


def stop_summary(stop: Stopped, bag: Path | None, run_dir: Path) -> str:
    """What a stop signal did, on one line: the nodes stopped, and where the bag is and whether
    its recorder closed it."""
    if bag is None:
        where = "no bag"
    elif (bag / "metadata.yaml").is_file():
        where = f"bag {bag} closed"
    elif bag.exists():
        where = f"bag {bag} not closed (edt report reads it up to the recorder's last flush)"
    else:
        where = "no bag was started"
    return f"{stop}: every node stopped; {where}; logs in {run_dir}"


def run_graph(scenario: Scenario, control_period_s: float, bag: Path | None, run_dir: Path,
              namespace: str, overrides: dict[str, dict] | None,
              domain_id: int) -> tuple[Graph, list[str], dict[str, Path]]:
    """The graph of this run (no process started yet), the names of its nodes in the order they
    start, and their parameter files, written to ``run_dir``."""
    run_dir.mkdir(parents=True, exist_ok=True)
    # the plant last, the recorder first: a writer sends to its readers in the order they matched
    # (docs/performance.md)
    names = (["recorder"] if bag is not None else []) + ["guidance", "current_controller", "plant"]
    params = node_parameters(scenario, control_period_s, bag, expected_subscribers=len(names) - 1)
    for name, values in (overrides or {}).items():
        params.setdefault(name, {}).update(values)
    files = write_parameter_files(params, run_dir)
    env = graph_environment()
    env["ROS_DOMAIN_ID"] = str(domain_id)
    return Graph(log_dir=run_dir, namespace=namespace, env=env), names, files


def _fly_graph(scenario: Scenario, segments: int, control_period_s: float, bag: Path | None,
               run_dir: Path, namespace: str, quiet: bool, log_level: str, timeout_s: float,
               supervision: Supervision | None, on_progress: Callable[[FlightView], None] | None,
               overrides: dict[str, dict] | None, domain_id: int, stops: StopSignals,
               compose: bool = False) -> dict:
    """:func:`fly_graph` in domain ``domain_id``, stopping at the first signal ``stops`` notes."""
    import rclpy
    from edt_ros.ros_common import ELEMENTS_TRUTH_TOPIC, LAW_QOS
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.qos import HistoryPolicy, QoSProfile

    from edt_msgs.msg import OrbitalElements
    from edt_tools.graph.lifecycle_manager import BRING_UP_ORDER
    from edt_tools.graph.transfer_goal import goal_of
    from edt_tools.graph.transfer_result import check_flown, flown, transfer_json

    graph, names, files = run_graph(scenario, control_period_s, bag, run_dir, namespace, overrides, domain_id)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    node = Node("edt_transfer", namespace=namespace, context=context)
    truth = None
    if scenario.navigation is not None:  # the flight software sees measured elements; the truth here
        truth = LatestMessage(node, OrbitalElements, ELEMENTS_TRUTH_TOPIC, QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=1, reliability=LAW_QOS.reliability))
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    progress = Progress(quiet=quiet)
    notices = StderrNotices()
    managed = tuple(name for name in BRING_UP_ORDER if name in names)
    supervisor = Supervisor(node, executor, graph, managed, supervision or Supervision(), notices,
                            check=stops.check)
    client = TransferClient(node, supervisor.wait, notices, on_feedback=partial(show_feedback, progress),
                            follow_laws=True)
    supervisor.before_restart["guidance"] = client.server_restarting
    view = FlightView(client, supervisor)
    if on_progress is not None:
        supervisor.on_tick = partial(on_progress, view)
    try:
        supervisor.start(names, files, log_level, compose)
        supervisor.bring_up(recorder=bag is not None)
        client.wait_for_server(ANSWER_LIMIT_S)
        goal = goal_of(scenario, segments, control_period_s)
        result = client.fly(goal, timeout_s, answer_limit_s=ANSWER_LIMIT_S, retry_s=ANSWER_LIMIT_S)
        wall_s = time.perf_counter() - client.accepted_at
        progress.close()
        executor.spin_once(timeout_sec=0.1)
        if truth is not None and flown(result):
            step = result.final_elements.step
            supervisor.wait_for(lambda: truth.msg is not None and truth.msg.step == step,
                                f"the truth's elements of the final step {step}", TRUTH_WAIT_S)
    except BaseException:
        progress.close()
        raise
    finally:  # down in reverse through the lifecycle, then the processes
        codes = supervisor.shut_down()
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    check_flown(result, codes, graph)
    # measured on the truth: with navigation the plant's elements_truth, not the flight software's
    fe = truth.msg if truth is not None else result.final_elements
    return transfer_json(scenario, segments, control_period_s, result, client.laws, fe, supervisor.restarts,
                         wall_s, bag)
