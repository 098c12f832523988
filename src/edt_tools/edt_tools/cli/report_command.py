"""``edt report BAG_DIR`` and ``ros2 run edt_tools report``: the command of the report of a recorded
transfer (its arguments, the exit codes); the report itself is :mod:`edt_tools.report.transfer_report`."""

import argparse
import sys
import time

from edt_tools.cli.arguments import OneLineParser
from edt_tools.flight.result_format import hours_minutes
from edt_tools.inputs.limits import printable
from edt_tools.inputs.output_paths import OutputPathError, check_lengths
from edt_tools.report.plot_defaults import DEFAULT_MAX_POINTS

# edt_tools.report.transfer_report (rclpy, rosbags, matplotlib) is imported when a report is made,
# so that the other commands start without it


def add_report_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("bag", metavar="BAG_DIR", help="bag written by `edt transfer --bag` or `ros2 bag record`")
    p.add_argument("--out", metavar="DIR", help="output folder (default: BAG_DIR_report next to the bag)")
    p.add_argument("--run-dir", metavar="DIR",
                   help="node parameter files of the run (default: a 'run' folder next to the bag)")
    p.add_argument("--namespace", metavar="NS", help="the graph's namespace when the bag holds several")
    p.add_argument("--title", default="", help="title of the plots and the summary")
    p.add_argument("--max-points", type=int, default=DEFAULT_MAX_POINTS, metavar="N",
                   help=f"points per plotted curve (default {DEFAULT_MAX_POINTS}; the numbers use all)")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")


def add_report_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("report", help="plots and a Markdown summary of a recorded transfer")
    add_report_arguments(p)
    p.set_defaults(func=cmd_report)


def cmd_report(args: argparse.Namespace) -> int:
    from edt_tools.report.transfer_report import ReportError, errors_table, write_report

    wall0 = time.perf_counter()
    try:
        check_lengths("BAG_DIR", args.bag)
        s, files = write_report(args.bag, args.out, args.run_dir, args.title, args.namespace,
                                max(16, args.max_points))
    except (ReportError, OutputPathError, ValueError) as err:  # bad input: nothing written
        print(f"edt report: error: {printable(str(err))}", file=sys.stderr)
        return 2
    except OSError as err:
        print(f"edt report: error: {printable(str(err))}", file=sys.stderr)
        return 1
    if not args.quiet:
        print(errors_table(s))
        print(f"flight time {hours_minutes(s.flight_time_s)}   steps {s.steps}   "
              f"report {files['summary']} ({time.perf_counter() - wall0:.1f} s)")
    return 0


def main(argv: list[str] | None = None) -> None:
    """``ros2 run edt_tools report BAG_DIR [--out DIR]`` (the same as ``edt report``)."""
    from edt_tools.report import transfer_report

    parser = OneLineParser(prog="report", description=transfer_report.__doc__.split("\n\n")[0])
    add_report_arguments(parser)
    raise SystemExit(cmd_report(parser.parse_args(argv)))
