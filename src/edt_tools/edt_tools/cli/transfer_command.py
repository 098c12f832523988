"""``edt transfer``: the command of a flight through the ROS 2 node graph (its arguments, the checks
of bad input before any process or file exists, the result printed and written, ``--report``);
the flight itself is :func:`edt_tools.graph.transfer.fly_graph`."""

import argparse
import sys
import tempfile
from pathlib import Path

from edt_core.bounded_text import bounded_repr

from edt_tools.cli.arguments import (
    _positive_float,
    add_flight_arguments,
    add_scenario_arguments,
    check_flight,
    check_json,
    scenario_of,
)
from edt_tools.cli.exit_status import missed_exit
from edt_tools.cli.single_run import note_nominal
from edt_tools.flight import result_format
from edt_tools.graph import ros_domains
from edt_tools.graph.dds_network import NETWORKS, enter_private_network
from edt_tools.inputs.limits import printable
from edt_tools.inputs.output_paths import check_directory
from edt_tools.inputs.scenario import ScenarioError

DEFAULT_CONTROL_PERIOD_S = 10.0
"""The graph's control period when neither the scenario nor --control-period sets one [s]."""
# edt_tools.graph.transfer (rclpy through the node parameters) is imported when a transfer flies,
# so that the other commands start without it


def _domain_id(text: str) -> int:
    try:
        return ros_domains.requested_domain(int(text))
    except (ValueError, ros_domains.DomainUnavailableError) as err:
        raise argparse.ArgumentTypeError(f"must be an integer {ros_domains.VALID_IDS.start}-"
                                         f"{ros_domains.VALID_IDS.stop - 1}, got {text[:20]!r}") from err


def add_transfer_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("transfer", help="fly the transfer through the ROS 2 node graph")
    add_scenario_arguments(p)
    add_flight_arguments(p)
    p.set_defaults(control_period=None)
    p.add_argument("--bag", metavar="DIR", help="record the edt topics to a rosbag2 MCAP bag in DIR")
    p.add_argument("--run-dir", metavar="DIR", help="node logs and parameter files (default: a temp dir)")
    p.add_argument("--namespace", default="/edt", help="ROS namespace of the graph (default /edt)")
    p.add_argument("--domain-id", type=_domain_id, metavar="N",
                   help="ROS domain of the graph, refused if in use (default: ROS_DOMAIN_ID if set, "
                        "else a free one)")
    p.add_argument("--network", default="private", choices=NETWORKS,
                   help="private: the graph in a network namespace of its own with only loopback "
                        "(ros2_ws/isolated.sh; where none is allowed, the host's under LOCALHOST "
                        "discovery); host: the host's network, for ROS tools in other shells "
                        "(default private)")
    p.add_argument("--log-level", default="info", choices=("debug", "info", "warn", "error", "fatal"))
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument("--compose", action="store_true",
                   help="every node in one process on one executor (edt_tools/composed)")
    p.add_argument("--timeout", type=_positive_float, default=3600.0, metavar="S",
                   help="wall-clock limit of the flight [s]")
    p.add_argument("--report", metavar="DIR",
                   help="then write plots and summary.md of the bag to DIR (see `edt report`); "
                        "records to DIR/bag unless --bag is given, node logs in DIR/run")
    p.set_defaults(func=transfer_then_report)


def check_transfer_outputs(args: argparse.Namespace) -> tuple[Path | None, Path | None]:
    """Every output of ``edt transfer`` checked writable before anything starts (``--json``,
    ``--report``, a new ``--bag``, ``--run-dir``): (the bag, the run directory) as absolute paths."""
    check_json(args)
    if getattr(args, "report", None) is not None:
        check_directory("--report", args.report)
    bag = check_directory("--bag", args.bag, new=True) if args.bag is not None else None
    run_dir = check_directory("--run-dir", args.run_dir) if args.run_dir is not None else None
    return bag, run_dir


def check_namespace(namespace: str) -> None:
    """A namespace rclpy accepts (a relative one is taken under ``/``); else a ScenarioError
    naming ``--namespace``."""
    from rclpy.exceptions import InvalidNamespaceException
    from rclpy.validate_namespace import validate_namespace


    try:
        validate_namespace(namespace if namespace.startswith("/") else "/" + namespace)
    except InvalidNamespaceException as err:
        reason = str(err).splitlines()[0].removeprefix("Invalid namespace: namespace ").rstrip(":")
        raise ScenarioError(f"--namespace: {reason}, got {bounded_repr(namespace)}") from None


def cmd_transfer(args: argparse.Namespace) -> int:
    from edt_tools.graph.parameters import graph_overlay
    from edt_tools.graph.transfer import TransferError, fly_graph

    scenario = scenario_of(args)
    segments = args.segments or scenario.segments
    period = args.control_period or DEFAULT_CONTROL_PERIOD_S
    # bad input is refused here, before any process or file exists: the outputs, the bounds and
    # a request the guidance cannot serve
    check_namespace(args.namespace)
    bag, run_dir = check_transfer_outputs(args)
    check_flight(scenario, segments, period)
    graph_overlay(scenario, period)  # a truth the nodes cannot model is refused, never flown weaker
    enter_private_network(sys.argv[1:], args.network)
    note_nominal(scenario, "transfer")
    run_dir = run_dir or Path(tempfile.mkdtemp(prefix="edt_transfer_"))
    try:
        data = fly_graph(scenario, segments, period, bag, run_dir, args.namespace, args.quiet,
                         args.log_level, args.timeout, domain_id=args.domain_id, compose=args.compose)
    except TransferError as err:
        print(f"edt transfer: error: {printable(str(err))} (logs in {run_dir})", file=sys.stderr)
        return err.exit_code
    if args.json:
        try:
            result_format.write_json(data, args.json)
        except result_format.OutputError as err:  # a full disk: the result is kept in the run directory
            kept = run_dir / "result.json"
            result_format.write_json(data, str(kept))
            print(f"edt transfer: error: {printable(str(err))}; the result is in {kept}", file=sys.stderr)
            return 1
    if args.json != "-":
        print(result_format.result_table(data))
        print(f"steps {data['steps']}   {data['steps_per_s']:.0f} steps/s"
              + (f"   bag {data['bag']}" if data["bag"] else ""))
    return missed_exit("transfer", data["missed"] or "")


def transfer_then_report(args: argparse.Namespace) -> int:
    """``edt transfer ... --report DIR``: fly, then report the bag (recorded to DIR/bag unless
    ``--bag`` is given; node logs and parameter files in DIR/run unless ``--run-dir`` is)."""
    if not args.report:
        return cmd_transfer(args)
    out = Path(args.report)
    if args.bag is None:
        args.bag = str(out / "bag")
    if args.run_dir is None:
        args.run_dir = str(out / "run")
    code = cmd_transfer(args)
    if code != 0:
        return code
    from edt_tools.report.transfer_report import ReportError, write_report

    title = args.scenario or Path(args.config).stem
    try:
        s, files = write_report(Path(args.bag).resolve(), out, args.run_dir, title, args.namespace)
    except (ReportError, OSError, ValueError) as err:
        print(f"edt transfer: error: --report: {printable(str(err))}", file=sys.stderr)
        return 1
    print(f"report {files['summary']}", file=sys.stderr if args.json == "-" else sys.stdout)
    return 0
