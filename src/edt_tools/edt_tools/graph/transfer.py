"""``edt transfer``'s flight: a scenario flown through the ROS 2 node graph, in separate processes (the
command, its arguments and checks: :mod:`edt_tools.cli.transfer_command`).

Starts the recorder (with ``--bag``), the guidance, the current controller and the plant, brings
the managed ones up in order through their lifecycle services (``lifecycle_manager``: a node that
refuses its configuration stops the bring-up with one line naming it and the reason), sends the
``Transfer`` goal, shows progress from the action feedback, and prints and writes the same
result as ``edt simulate`` plus the bag, the number of control steps and steps per second.
All DDS traffic stays on this machine (:mod:`edt_tools.graph.dds_network`).

Faults (:class:`Supervision`, docs/faults.md): a guidance or controller process that dies is
marked STALE on ``/diagnostics`` (``stale_monitor``), started again, brought up, and, for the
guidance, the goal is sent again for the remaining segments; at the end the nodes are shut down
through their lifecycle in the reverse order before their processes are stopped; a dead
plant or recorder ends the run with an error that names it. A request the guidance cannot serve
is refused before any process starts.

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
from dataclasses import dataclass, field
from pathlib import Path

from edt_tools.graph import goals, ros_domains
from edt_tools.graph.dds_network import DISCOVERY_RANGE_ENV, discovery_range, with_discovery_range
from edt_tools.graph.parameters import run_parameters, scenario_overlay, shipped_file, write_parameter_file
from edt_tools.graph.processes import COMPOSED, Graph, describe_exit, last_error_line, with_fast_dds_profile
from edt_tools.graph.progress import Progress
from edt_tools.graph.stop_signals import Stopped, StopSignals
from edt_tools.inputs.scenario import Scenario

SERVER_ENDPOINTS = (("rt", "status", True), ("rt", "feedback", True), ("rq", "send_goalRequest", False),
                    ("rr", "send_goalReply", True), ("rq", "get_resultRequest", False),
                    ("rr", "get_resultReply", True))
"""The DDS topics (prefix, suffix after ``<action>/_action/``, publisher?) of the Transfer action
server's endpoints that the client uses: its status and feedback writers, and the request readers
and reply writers of its send_goal and get_result services."""


class TransferError(RuntimeError):
    """The graph could not fly the transfer; the message names the node or the reason."""

    exit_code = 1


class TransferRefusedError(TransferError):
    """The transfer was not started: its domain is in use (or invalid); nothing ran."""

    exit_code = 2


@dataclass(frozen=True)
class Supervision:
    """What :func:`fly_graph` does when a node process dies during the flight.

    A dead node named in ``restart`` is started again ``restart_delay_s`` later (at most
    ``max_restarts`` times each). After a guidance restart the goal is sent again for the
    segments that remain: the interrupted segment is re-planned from the elements the new
    guidance sees (meanwhile the controller flies the last law to its segment end, then 0 A).
    A restarted controller gets the latched law and the plant re-publishes the step it waits on.
    Any other dead node (the plant holds the orbit state, the recorder the bag) ends the flight
    with a :class:`TransferError` that names it.
    """

    restart: tuple[str, ...] = ("guidance", "current_controller")
    restart_delay_s: float = 0.5
    max_restarts: int = 3


@dataclass
class FlightView:
    """What the ``on_progress`` hook of :func:`fly_graph` sees (called about every 50 ms)."""

    graph: Graph
    laws: list = field(default_factory=list)
    """Every CurrentLaw received, in order."""
    feedback: object | None = None
    """The latest Transfer feedback (sim time in ``elapsed_s``)."""
    restarts: dict[str, int] = field(default_factory=dict)
    goals_sent: int = 0


def remaining_segments(laws: list, segments: int) -> int:
    """Segments to ask for when the goal is sent again: the interrupted one and those after it."""
    active = [law for law in laws if law.active]
    if not active:
        return segments
    return max(1, int(active[-1].segment_count) - int(active[-1].segment_index))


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


def _fly_graph(scenario: Scenario, segments: int, control_period_s: float, bag: Path | None,
               run_dir: Path, namespace: str, quiet: bool, log_level: str, timeout_s: float,
               supervision: Supervision | None, on_progress: Callable[[FlightView], None] | None,
               overrides: dict[str, dict] | None, domain_id: int, stops: StopSignals,
               compose: bool = False) -> dict:
    """:func:`fly_graph` in domain ``domain_id``, stopping at the first signal ``stops`` notes."""
    import rclpy
    from edt_ros.ros_common import ELEMENTS_TRUTH_TOPIC, LAW_QOS, LAW_TOPIC, TRANSFER_ACTION
    from rclpy.action import ActionClient
    from rclpy.node import Node
    from rclpy.qos import HistoryPolicy, QoSProfile

    from edt_msgs.action import Transfer

    flown_to_the_end = (Transfer.Result.SUCCESS, Transfer.Result.MISSED)  # final elements, a result
    from edt_msgs.msg import CurrentLaw, OrbitalElements
    from edt_tools.graph.lifecycle_manager import BRING_UP_ORDER, BringUpError, LifecycleManager
    from edt_tools.graph.send_goal import goal_of
    from edt_tools.graph.stale_monitor import StaleMonitor
    from edt_tools.graph.transfer_result import transfer_json

    run_dir.mkdir(parents=True, exist_ok=True)
    # started in this order: controller, plant, guidance, recorder flew orbit raising separated at about
    # 870 steps/s instead of 1,400 (a writer sends to its readers in the order they matched)
    names = (["recorder"] if bag is not None else []) + ["guidance", "current_controller", "plant"]
    params = node_parameters(scenario, control_period_s, bag, expected_subscribers=len(names) - 1)
    for name, values in (overrides or {}).items():
        params.setdefault(name, {}).update(values)
    files = write_parameter_files(params, run_dir)
    env = graph_environment()
    env["ROS_DOMAIN_ID"] = str(domain_id)
    graph = Graph(log_dir=run_dir, namespace=namespace, env=env)
    sup = supervision or Supervision()
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    node = Node("edt_transfer", namespace=namespace, context=context)
    laws: list[CurrentLaw] = []
    view = FlightView(graph, laws)
    # every law in order (keep-all here: with the nodes' keep-last 1, a law could replace the one
    # before it unread, and a resent goal would ask for the wrong segments)
    node.create_subscription(CurrentLaw, LAW_TOPIC, laws.append,
                             QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=LAW_QOS.reliability,
                                        durability=LAW_QOS.durability))
    truth: list[OrbitalElements] = []
    if scenario.navigation is not None:  # the flight software sees measured elements; the truth here
        node.create_subscription(OrbitalElements, ELEMENTS_TRUTH_TOPIC, lambda m: truth.__setitem__(
            slice(None), [m]), QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                                          reliability=LAW_QOS.reliability))
    client = ActionClient(node, Transfer, TRANSFER_ACTION)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    progress = Progress(quiet=quiet)
    codes: dict[str, int] = {}
    managed = tuple(name for name in BRING_UP_ORDER if name in names)
    monitor = StaleMonitor(node, namespace, managed)
    manager = None
    to_bring_up: list[str] = []

    def quiet_spin(predicate, limit_s: float) -> bool:
        deadline = time.monotonic() + limit_s
        while not predicate():
            if time.monotonic() > deadline:
                return False
            executor.spin_once(timeout_sec=0.05)
        return True

    def alive(name: str) -> bool:
        process = graph.nodes.get(name) or graph.nodes.get(COMPOSED)
        return process is not None and process.alive()

    try:
        if compose:
            graph.start_composed(names, [files[name] for name in names], log_level)
        else:
            for name in names:
                graph.start(name, files[name], log_level)

        action = node.resolve_topic_name(TRANSFER_ACTION)

        def server_endpoints() -> dict[str, set[bytes]]:
            """GIDs of the action servers' endpoints this client talks to, per DDS topic: a
            restarted guidance adds new ones (a killed one's stay in discovery for its lease)."""
            out = {}
            for prefix, suffix, publisher in SERVER_ENDPOINTS:
                topic = f"{prefix}{action}/_action/{suffix}"
                infos = (node.get_publishers_info_by_topic if publisher
                         else node.get_subscriptions_info_by_topic)(topic, no_mangle=True)
                out[topic] = {bytes(i.endpoint_gid) for i in infos}
            return out

        def new_server(known: dict[str, set[bytes]]) -> bool:
            """Every endpoint of a server that was not there before is discovered."""
            return all(gids - known.get(topic, set()) for topic, gids in server_endpoints().items())

        down_since: dict[str, float] = {}
        pending = {"resend": False}
        known: dict[str, set[bytes]] = {}

        def supervise() -> None:
            for n in graph.dead():
                if n.name not in sup.restart or view.restarts.get(n.name, 0) >= sup.max_restarts:
                    monitor.exited(n.name, describe_exit(n.process.returncode))
                    raise TransferError(f"node {n.name} {describe_exit(n.process.returncode)}: "
                                        f"{last_error_line(n.log_path)}")
                now = time.monotonic()
                if n.name not in down_since:
                    down_since[n.name] = now
                    monitor.exited(n.name, describe_exit(n.process.returncode))
                    print(f"edt transfer: node {n.name} {describe_exit(n.process.returncode)}; "
                          f"restarting it in {sup.restart_delay_s:g} s", file=sys.stderr)
                elif now - down_since[n.name] >= sup.restart_delay_s:
                    del down_since[n.name]
                    if n.name == "guidance":  # what is in discovery before the new server exists
                        for topic, gids in server_endpoints().items():
                            known.setdefault(topic, set()).update(gids)
                    graph.restart(n.name)
                    to_bring_up.append(n.name)
                    view.restarts[n.name] = view.restarts.get(n.name, 0) + 1
                    pending["resend"] = pending["resend"] or n.name == "guidance"

        def spin_until(predicate, what: str, limit_s: float, must: bool = True) -> bool:
            """Spin until ``predicate()``; False (or, if ``must``, TransferError) at the limit."""
            deadline = time.monotonic() + limit_s
            while not predicate():
                stops.check()
                supervise()
                monitor.tick()
                if to_bring_up and manager is not None and not bringing_up:
                    bring_up_restarted()
                if on_progress is not None:
                    on_progress(view)
                if time.monotonic() > deadline:
                    if must:
                        raise TransferError(f"timed out after {limit_s:.0f} s waiting for {what}")
                    return False
                executor.spin_once(timeout_sec=0.05)
            return True

        def wait(predicate, limit_s: float) -> bool:
            return spin_until(predicate, "", limit_s, must=False)

        bringing_up = False

        def bring_up_restarted() -> None:
            """A restarted node comes up unconfigured: configure and activate it."""
            nonlocal bringing_up
            bringing_up = True
            try:
                while to_bring_up:
                    manager.bring_up((to_bring_up.pop(0),))
            except BringUpError as err:
                raise TransferError(f"bring-up stopped: {err}") from None
            finally:
                bringing_up = False

        if bag is not None:  # the recorder's readers of the transition events, before the first one
            ns = "/" + namespace.strip("/")
            spin_until(lambda: all(node.count_subscribers(f"{ns}/{n}/transition_event") >= 1
                                   for n in managed), "the recorder", 60.0)
        manager = LifecycleManager(node, namespace, managed, wait)
        try:
            manager.bring_up()
        except BringUpError as err:
            raise TransferError(f"bring-up stopped: {err}") from None

        def resent(n: int) -> None:
            view.goals_sent += 1
            print(f"edt transfer: no answer to the goal after {goals.ANSWER_S:g} s; sending it again "
                  f"(request {n})", file=sys.stderr)

        spin_until(client.server_is_ready, "the guidance's Transfer action server", 60.0)
        goal = goal_of(scenario, segments, control_period_s)

        def on_feedback(msg) -> None:
            fb = msg.feedback
            view.feedback = fb
            progress.update(fb.elapsed_s, fb.predicted_total_s, fb.segment_index, fb.segment_count)

        def restarted() -> bool:
            return pending["resend"]

        deadline = time.monotonic() + 60.0
        flight_deadline = time.monotonic() + timeout_s
        wall0 = None
        result = None
        while result is None:
            if pending["resend"]:  # a restarted guidance: the goal again, for what remains
                pending["resend"] = False
                spin_until(lambda: new_server(known), "the restarted guidance's Transfer action server", 60.0)
                goal.segments = remaining_segments(laws, segments)
                deadline = time.monotonic() + 60.0
                print(f"edt transfer: goal sent again to the restarted guidance "
                      f"({goal.segments} segment(s) left)", file=sys.stderr)
            view.goals_sent += 1
            try:
                handle = goals.send_goal(client, goal, wait, 60.0, feedback=on_feedback, stop=restarted,
                                         on_resend=resent)
            except goals.NoAnswerError as err:
                raise TransferError(f"the guidance did not answer the goal: {err}") from None
            if handle is None:
                continue
            if not handle.accepted:
                raise TransferError("guidance rejected the goal")
            if wall0 is None:
                wall0 = time.perf_counter()
            laws_before = len(laws)
            try:
                response = goals.get_result(
                    handle, wait, max(0.0, flight_deadline - time.monotonic()), stop=restarted,
                    ended=lambda n=laws_before: any(not law.active for law in laws[n:]))
            except goals.NoAnswerError:
                raise TransferError(f"timed out after {timeout_s:.0f} s waiting for the transfer result") \
                    from None
            if response is None:
                continue
            reply = response.result
            # the guidance may not have the plant's first elements yet; a status that is not
            # terminal is no answer (a goal the server no longer knows, e.g. after a restart)
            no_answer = response.status not in goals.TERMINAL
            if (no_answer or reply.error_code == Transfer.Result.PLANT_LOST) \
                    and time.monotonic() < deadline:
                time.sleep(0.1)
                continue
            if no_answer:
                raise TransferError(f"the guidance gave no result (goal status {response.status})")
            result = reply
        wall_s = time.perf_counter() - wall0
        progress.close()
        executor.spin_once(timeout_sec=0.1)
        if scenario.navigation is not None and result.error_code in flown_to_the_end:
            step = result.final_elements.step
            spin_until(lambda: bool(truth) and truth[0].step == step,
                       f"the truth's elements of the final step {step}", 10.0)
    except BaseException:
        progress.close()
        raise
    finally:
        if manager is not None:  # down in reverse through the lifecycle, then the processes
            manager.spin = quiet_spin
            manager.limit_s = 5.0
            for problem in manager.shut_down(alive):
                print(f"edt transfer: shutdown: {problem}", file=sys.stderr)
        codes = graph.stop_all()
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    bad = {n: c for n, c in codes.items() if c != 0}
    if result.error_code not in flown_to_the_end:
        raise TransferError(f"transfer failed (error code {result.error_code}): {result.message}")
    if bad:
        name, code = next(iter(bad.items()))
        raise TransferError(f"node {name} exited with code {code}: "
                            f"{last_error_line(graph.nodes[name].log_path)}")
    # measured on the truth: with navigation the plant's elements_truth, not the flight software's
    fe = truth[0] if scenario.navigation is not None else result.final_elements
    return transfer_json(scenario, segments, control_period_s, result, laws, fe, Transfer.Result.MISSED,
                         view.restarts, wall_s, bag)

