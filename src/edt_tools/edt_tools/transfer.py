"""``edt transfer``: fly a scenario through the ROS 2 node graph, in separate processes.

Starts the recorder (with ``--bag``), the guidance, the current controller and the plant, sends
the ``Transfer`` goal, shows progress from the action feedback, and prints and writes the same
result as ``edt simulate`` plus the bag, the number of control steps and steps per second.
All DDS traffic stays on this machine (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``).
"""

import argparse
import math
import os
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from edt_tools import results
from edt_tools.graph_processes import Graph, last_error_line
from edt_tools.progress import Progress
from edt_tools.scenario import Scenario

DEFAULT_CONTROL_PERIOD_S = 10.0


class TransferError(RuntimeError):
    """The graph could not fly the transfer; the message names the node or the reason."""


def node_parameters(scenario: Scenario, control_period_s: float, bag: Path | None,
                    expected_subscribers: int) -> dict[str, dict]:
    """The parameters of each node for this scenario (the ROS 2 YAML parameter-file layout)."""
    a, e, i, raan, argp, nu = (float(v) for v in scenario.initial_deg)
    veh = scenario.vehicle
    out = {
        "plant": {"initial_a_km": a, "initial_e": e, "initial_inclination_deg": i,
                  "initial_raan_deg": raan, "initial_argp_deg": argp, "initial_nu_deg": nu,
                  "mass_kg": veh.mass_kg, "tether_length_km": veh.tether_length_km,
                  "current_limit_a": veh.current_limit_a, "control_period_s": control_period_s,
                  "expected_subscribers": expected_subscribers},
        "guidance": {"mass_kg": veh.mass_kg, "tether_length_km": veh.tether_length_km,
                     "matrix": scenario.options.matrix,
                     "grid_step_deg": math.degrees(scenario.options.grid_step_rad)},
        "current_controller": {},
    }
    if bag is not None:
        out["recorder"] = {"bag_path": str(bag)}
    return out


def write_parameter_files(params: dict[str, dict], folder: Path) -> dict[str, Path]:
    paths = {}
    for node, values in params.items():
        path = folder / f"{node}.params.yaml"
        path.write_text(yaml.safe_dump({"/**": {"ros__parameters": values}}, sort_keys=False))
        paths[node] = path
    return paths


def graph_environment() -> dict[str, str]:
    env = dict(os.environ)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env.setdefault("FASTDDS_BUILTIN_TRANSPORTS", "UDPv4")
    env.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
    return env


def fly_graph(scenario: Scenario, segments: int, control_period_s: float, bag: Path | None,
              run_dir: Path, namespace: str = "/edt", quiet: bool = False,
              log_level: str = "info", timeout_s: float = 3600.0) -> dict:
    """Fly through the graph; return the JSON result. Raises TransferError naming the failure."""
    import rclpy
    from edt_sim.ros_common import LAW_QOS, LAW_TOPIC, TRANSFER_ACTION
    from rclpy.action import ActionClient
    from rclpy.node import Node

    from edt_msgs.action import Transfer
    from edt_msgs.msg import CurrentLaw

    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    run_dir.mkdir(parents=True, exist_ok=True)
    names = (["recorder"] if bag is not None else []) + ["guidance", "current_controller", "plant"]
    params = node_parameters(scenario, control_period_s, bag, expected_subscribers=len(names) - 1)
    files = write_parameter_files(params, run_dir)
    graph = Graph(log_dir=run_dir, namespace=namespace, env=graph_environment())
    context = rclpy.Context()
    rclpy.init(context=context)
    node = Node("edt_transfer", namespace=namespace, context=context)
    laws: list[CurrentLaw] = []
    node.create_subscription(CurrentLaw, LAW_TOPIC, laws.append, LAW_QOS)
    client = ActionClient(node, Transfer, TRANSFER_ACTION)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    progress = Progress(quiet=quiet)
    codes: dict[str, int] = {}
    try:
        for name in names:
            graph.start(name, files[name], log_level)

        def spin_until(predicate, what: str, limit_s: float) -> None:
            deadline = time.monotonic() + limit_s
            while not predicate():
                dead = graph.dead()
                if dead:
                    n = dead[0]
                    raise TransferError(f"node {n.name} exited with code {n.process.returncode}: "
                                        f"{last_error_line(n.log_path)}")
                if time.monotonic() > deadline:
                    raise TransferError(f"timed out after {limit_s:.0f} s waiting for {what}")
                executor.spin_once(timeout_sec=0.05)

        spin_until(client.server_is_ready, "the guidance's Transfer action server", 60.0)
        goal = Transfer.Goal(is_change=False, segments=segments,
                             current_limit_a=scenario.vehicle.current_limit_a,
                             control_period_s=control_period_s)
        (goal.a_km, goal.e, goal.inclination_rad, goal.raan_rad, goal.argp_rad) = (
            float(v) for v in scenario.target.elements)
        state: dict = {}

        def on_feedback(msg) -> None:
            fb = msg.feedback
            progress.update(fb.elapsed_s, fb.predicted_total_s, fb.segment_index, fb.segment_count)

        deadline = time.monotonic() + 60.0
        while True:  # the guidance may not have the plant's first elements yet
            send = client.send_goal_async(goal, feedback_callback=on_feedback)
            spin_until(send.done, "the goal to be accepted", 60.0)
            handle = send.result()
            if not handle.accepted:
                raise TransferError("guidance rejected the goal")
            wall0 = time.perf_counter()
            get = handle.get_result_async()
            spin_until(get.done, "the transfer result", timeout_s)
            result = get.result().result
            if result.error_code != Transfer.Result.PLANT_LOST or time.monotonic() > deadline:
                break
            time.sleep(0.1)
        wall_s = time.perf_counter() - wall0
        state["result"] = result
        progress.close()
        executor.spin_once(timeout_sec=0.1)
    finally:
        codes = graph.stop_all()
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    bad = {n: c for n, c in codes.items() if c != 0}
    if result.error_code != Transfer.Result.SUCCESS:
        raise TransferError(f"transfer failed (error code {result.error_code}): {result.message}")
    if bad:
        name, code = next(iter(bad.items()))
        raise TransferError(f"node {name} exited with code {code}: "
                            f"{last_error_line(graph.nodes[name].log_path)}")
    fe = result.final_elements
    final = np.array([fe.a_km, fe.e, fe.inclination_rad, fe.raan_rad, fe.argp_rad, fe.true_anomaly_rad])
    errors = np.array([result.error_a_km, result.error_e, result.error_inclination_rad,
                       result.error_raan_rad, result.error_argp_rad])
    data = results.base_json(scenario, segments, control_period_s)
    active = [law for law in laws if law.active]
    data["laws"] = [{"t_start_s": law.segment_start.sec + law.segment_start.nanosec * 1e-9,
                     "duration_s": law.segment_duration_s, "tof_s": law.tof_s, "X_A": list(law.x_a)}
                    for law in active]
    data["X_A"] = list(active[0].x_a) if active else []
    data["tof_s"] = result.flight_time_s
    data["final"] = results.elements_json(final)
    data["error"] = results.errors_json(errors)
    data["max_abs_current_A"] = result.max_abs_current_a
    data["wall_s"] = wall_s
    steps = int(round(result.flight_time_s / control_period_s))
    data["bag"] = str(bag) if bag is not None else None
    data["steps"] = steps
    data["steps_per_s"] = steps / wall_s if wall_s > 0 else None
    return data


def add_transfer_parser(sub: argparse._SubParsersAction) -> None:
    from edt_tools.cli import _positive_float, add_flight_arguments, add_scenario_arguments

    p = sub.add_parser("transfer", help="fly the transfer through the ROS 2 node graph")
    add_scenario_arguments(p)
    add_flight_arguments(p)
    p.set_defaults(control_period=None)
    p.add_argument("--bag", metavar="DIR", help="record the edt topics to a rosbag2 MCAP bag in DIR")
    p.add_argument("--run-dir", metavar="DIR", help="node logs and parameter files (default: a temp dir)")
    p.add_argument("--namespace", default="/edt", help="ROS namespace of the graph (default /edt)")
    p.add_argument("--log-level", default="info", choices=("debug", "info", "warn", "error", "fatal"))
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument("--timeout", type=_positive_float, default=3600.0, metavar="S",
                   help="wall-clock limit of the flight [s]")
    p.set_defaults(func=cmd_transfer)


def cmd_transfer(args: argparse.Namespace) -> int:
    import sys

    from edt_tools.cli import scenario_of

    scenario = scenario_of(args)
    segments = args.segments or scenario.segments
    period = args.control_period or DEFAULT_CONTROL_PERIOD_S
    bag = Path(args.bag).resolve() if args.bag else None
    if bag is not None and bag.exists():
        print(f"edt transfer: error: --bag: {bag} exists already (a bag is never overwritten)",
              file=sys.stderr)
        return 2
    run_dir = Path(args.run_dir) if args.run_dir else Path(tempfile.mkdtemp(prefix="edt_transfer_"))
    try:
        data = fly_graph(scenario, segments, period, bag, run_dir, args.namespace, args.quiet,
                         args.log_level, args.timeout)
    except TransferError as err:
        print(f"edt transfer: error: {err} (logs in {run_dir})", file=sys.stderr)
        return 1
    if args.json:
        results.write_json(data, args.json)
    if args.json != "-":
        print(results.result_table(data))
        print(f"steps {data['steps']}   {data['steps_per_s']:.0f} steps/s"
              + (f"   bag {data['bag']}" if data["bag"] else ""))
    return 0
