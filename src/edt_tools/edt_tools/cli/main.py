"""The ``edt`` command line: plan, simulate (and, with ROS, transfer) a tether transfer."""

import argparse
import sys
from collections.abc import Callable

from edt_core.guidance.paper.segments import SegmentSchedule
from edt_core.guidance.request import GuidanceRequestError, LawKind

from edt_tools.campaign.store import StoreError
from edt_tools.cli.arguments import (
    OneLineParser,
    add_flight_arguments,
    add_guidance_arguments,
    add_scenario_arguments,
    check_flight,
    check_json,
    scenario_of,
)
from edt_tools.cli.escaped_output import escape_stdout
from edt_tools.cli.exit_status import missed_exit
from edt_tools.cli.single_run import add_run_arguments, note_nominal
from edt_tools.flight import result_format
from edt_tools.flight.result import main_and_landing_s
from edt_tools.inputs.limits import printable
from edt_tools.inputs.output_paths import OutputPathError
from edt_tools.inputs.scenario import ScenarioError


def cmd_plan(args: argparse.Namespace) -> int:
    scenario = scenario_of(args)
    check_json(args)
    if scenario.options.law == LawKind.COSTATE:
        from edt_tools.cli.costate_plan import costate_plan_json, costate_plan_lines, first_costate_plan

        plan = first_costate_plan(scenario)
        if args.json:
            result_format.write_json(costate_plan_json(scenario, plan), args.json)
        if args.json != "-":
            print("\n".join(costate_plan_lines(scenario, plan)))
        return 0
    veh = scenario.vehicle
    schedule = SegmentSchedule(scenario.target, scenario.segments, veh.current_limit_a, veh.mass_kg,
                               veh.tether_length_km, scenario.options)
    plan = schedule.update(0, scenario.initial)
    x_a = plan.solution.x_a.tolist()
    data = result_format.base_json(scenario, scenario.segments, None)
    data.pop("control_period_s")
    data.update(result_format.guidance_json(scenario.options))
    data["laws"] = [{"t_start_s": 0.0, "duration_s": plan.duration_s, "tof_s": plan.solution.tof_s,
                     "X_A": x_a, "overdrive": result_format.overdrive_json(plan.overdrive),
                     "kind": plan.kind}]
    data["X_A"] = x_a
    data["tof_s"] = plan.solution.tof_s
    if args.json:
        result_format.write_json(data, args.json)
    if args.json != "-":
        print(f"scenario {scenario.name}: first current law (Eq. 11), {scenario.options.mode} "
              f"guidance, overdrive {scenario.options.overdrive:g}")
        print(result_format.law_table(x_a))
        print(f"  TOF {result_format.hours_minutes(plan.solution.tof_s)} "
              f"(first segment {result_format.hours_minutes(plan.duration_s)} of {plan.count}"
              + (f", {plan.revolutions} revolutions)" if plan.revolutions else ")"))
    return 0


def cmd_simulate(args: argparse.Namespace) -> int:
    from edt_tools.flight.engine import fly

    scenario = scenario_of(args)
    check_json(args)
    check_flight(scenario, args.segments or scenario.segments, args.control_period)
    if args.seed is not None and args.run is None:
        raise ScenarioError("--seed: needs --run K (the seed of a campaign's run)")
    if args.run is None:
        note_nominal(scenario, "simulate")
    result = fly(scenario, segments=args.segments, control_period_s=args.control_period)
    data = result_format.base_json(scenario, result.segments, result.control_period_s)
    data.update(result_format.guidance_json(scenario.options))
    data["laws"] = [{"t_start_s": law.t_start_s, "duration_s": law.duration_s, "tof_s": law.tof_s,
                     "X_A": law.x_a, "overdrive": result_format.overdrive_json(law.overdrive),
                     "kind": law.kind, "law": law.law_kind} for law in result.laws]
    data["X_A"] = result.laws[0].x_a
    data["tof_s"] = result.flight_time_s
    data["main_segments_s"], data["landing_s"] = main_and_landing_s(result.laws, result.flight_time_s)
    data["final"] = result_format.elements_json(result.final)
    data["error"] = result_format.errors_json(result.errors)
    data["error_kind"] = result.error_kind
    data["max_abs_current_A"] = result.max_abs_current_a
    data["ohmic_energy_A2s"] = result.ohmic_energy_a2s
    data["wall_s"] = result.wall_s
    data["missed"] = result.missed or None
    if result.libration is not None:
        data["libration"] = result.libration
    if hasattr(result, "extra_json"):  # the realistic plant: environment, mean errors, power
        data.update(result.extra_json())
    if args.json:
        result_format.write_json(data, args.json)
    if args.json != "-":
        print(result_format.result_table(data))
        if hasattr(result, "extra_json"):
            from edt_tools.flight.realistic_result import summary_lines

            print("\n".join(summary_lines(result)))
    return missed_exit("simulate", result.missed)


def build_parser(extra: Callable[[argparse._SubParsersAction], None] | None = None
                 ) -> argparse.ArgumentParser:
    parser = OneLineParser(prog="edt", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p_plan = sub.add_parser("plan", help="the first current law and the TOF")
    add_scenario_arguments(p_plan)
    add_guidance_arguments(p_plan)
    p_plan.set_defaults(func=cmd_plan)
    p_sim = sub.add_parser("simulate", help="fly the whole transfer in-process")
    add_scenario_arguments(p_sim)
    add_flight_arguments(p_sim)
    add_run_arguments(p_sim)
    p_sim.set_defaults(func=cmd_simulate)
    if extra is not None:
        extra(sub)
    return parser


def command_parser(parser: argparse.ArgumentParser, command: str) -> argparse.ArgumentParser:
    """The subcommand ``command``'s parser."""
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices[command]


def main(argv: list[str] | None = None) -> int:
    from edt_tools.cli.bound_command import add_bound_parser
    from edt_tools.cli.campaign_command import add_campaign_parser
    from edt_tools.cli.report_command import add_report_parser
    from edt_tools.cli.transfer_command import add_transfer_parser

    def extra(sub: argparse._SubParsersAction) -> None:
        add_transfer_parser(sub)
        add_report_parser(sub)
        add_bound_parser(sub)
        add_campaign_parser(sub)

    escape_stdout()
    parser = build_parser(extra)
    args, unknown = parser.parse_known_args(argv)
    if unknown:  # said by the command's own parser, so the line names the command
        command_parser(parser, args.command).error(f"unrecognized arguments: {' '.join(unknown)}")
    try:
        return args.func(args)
    except (ScenarioError, GuidanceRequestError, OutputPathError, StoreError) as err:
        print(f"edt {args.command}: error: {printable(str(err))}", file=sys.stderr)
        return 2
    except result_format.OutputError as err:
        print(f"edt {args.command}: error: {printable(str(err))}", file=sys.stderr)
        return 1
    except OSError as err:  # a write the checks could not foresee (a full disk): one line
        outputs = [f"{flag} {value}" for flag, value in (("--out", getattr(args, "out", None)),
                                                       ("--json", getattr(args, "json", None)),
                                                       ("--bag", getattr(args, "bag", None)))
                   if value and value != "-"]
        where = (f"{err.filename}: " if err.filename else
                 f"writing {', '.join(outputs)}: " if outputs else "")
        print(f"edt {args.command}: error: {printable(where + (err.strerror or str(err)))}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"edt {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
