"""The ``edt`` command line: plan, simulate (and, with ROS, transfer) a tether transfer."""

import argparse
import dataclasses
import math
import sys
from collections.abc import Callable

from edt_guidance.core.planner import GUIDANCE_MODES, GuidanceRequestError, parse_overdrive
from edt_guidance.core.segments import SegmentSchedule

from edt_tools import limits, results
from edt_tools.campaign_cli import add_run_arguments, note_nominal, run_scenario_of
from edt_tools.campaign_store import StoreError
from edt_tools.limits import bounded_repr, printable
from edt_tools.output_paths import OutputPathError, check_file
from edt_tools.scenario import Scenario, ScenarioError, load_scenario


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (the usage is in ``--help``), exit 2."""

    def error(self, message: str) -> None:
        print(f"{self.prog}: error: {printable(message)} (see {self.prog} --help)", file=sys.stderr)
        sys.exit(2)


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {bounded_repr(text)}") from None
    if not math.isfinite(value) or value <= 0.0:
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {bounded_repr(text)}")
    return value


def _segments(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer, got {bounded_repr(text)}") from None
    if not 1 <= value <= limits.MAX_SEGMENTS:
        raise argparse.ArgumentTypeError(f"must be in [1, {limits.MAX_SEGMENTS}], got {bounded_repr(value)}")
    return value


def add_scenario_arguments(parser: argparse.ArgumentParser) -> None:
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--scenario", metavar="NAME", help="a shipped scenario")
    group.add_argument("--config", metavar="FILE", help="a scenario YAML file")
    parser.add_argument("--json", metavar="FILE|-", help="write the JSON result (- for stdout)")


def _overdrive(text: str) -> float:
    try:
        return parse_overdrive(text if text.strip().lower() in ("inf", "+inf", "infinity")
                               else float(text))
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number >= 1 or inf, got {bounded_repr(text)}") from None


def add_guidance_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--guidance", choices=GUIDANCE_MODES,
                        help="guidance mode: paper (Fig. 2) or precise (default: the scenario's)")
    parser.add_argument("--overdrive", type=_overdrive, metavar="K",
                        help="current clip(K law): K >= 1, inf for the sign law (default: the "
                             "scenario's, 1 = the paper's law)")


def add_flight_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--segments", type=_segments, metavar="N",
                        help="guidance segments (default: the scenario's)")
    parser.add_argument("--control-period", type=_positive_float, metavar="S",
                        help="sampled current held for S seconds (default: continuous)")
    add_guidance_arguments(parser)


def scenario_of(args: argparse.Namespace) -> Scenario:
    if getattr(args, "run", None) is not None:
        scenario = run_scenario_of(args)
    else:
        scenario = load_scenario(name=args.scenario, path=args.config)
    mode, overdrive = getattr(args, "guidance", None), getattr(args, "overdrive", None)
    if mode is None and overdrive is None:
        return scenario
    options = dataclasses.replace(scenario.options,
                                  mode=scenario.options.mode if mode is None else mode,
                                  overdrive=scenario.options.overdrive if overdrive is None
                                  else overdrive)
    return dataclasses.replace(scenario, options=options)


def check_flight(scenario: Scenario, segments: int, control_period_s: float | None) -> None:
    """Refuse, before anything is flown, a flight outside the documented bounds (``limits``): a
    control period against the orbit periods, a planned time of flight or a number of control
    steps too large; a request the guidance cannot serve raises its GuidanceRequestError."""
    from edt_guidance.core.segments import plan_segment

    veh = scenario.vehicle
    try:
        if control_period_s is not None:
            limits.check_control_period(control_period_s, (scenario.initial[0], scenario.target.elements[0]),
                                        "--control-period")
        plan = plan_segment(0, segments, scenario.initial, scenario.target, veh.current_limit_a, veh.mass_kg,
                            veh.tether_length_km, scenario.options)
        limits.check_flight_size(plan.solution.tof_s, control_period_s, "change")
    except GuidanceRequestError:
        raise
    except ValueError as err:
        raise ScenarioError(str(err)) from None


def check_json(args: argparse.Namespace) -> None:
    if args.json is not None:
        check_file("--json", args.json)


def cmd_plan(args: argparse.Namespace) -> int:
    scenario = scenario_of(args)
    check_json(args)
    veh = scenario.vehicle
    schedule = SegmentSchedule(scenario.target, scenario.segments, veh.current_limit_a, veh.mass_kg,
                               veh.tether_length_km, scenario.options)
    plan = schedule.update(0, scenario.initial)
    x_a = plan.solution.x_a.tolist()
    data = results.base_json(scenario, scenario.segments, None)
    data.pop("control_period_s")
    data.update(results.guidance_json(scenario.options))
    data["laws"] = [{"t_start_s": 0.0, "duration_s": plan.duration_s, "tof_s": plan.solution.tof_s,
                     "X_A": x_a, "overdrive": results.overdrive_json(plan.overdrive),
                     "kind": plan.kind}]
    data["X_A"] = x_a
    data["tof_s"] = plan.solution.tof_s
    if args.json:
        results.write_json(data, args.json)
    if args.json != "-":
        print(f"scenario {scenario.name}: first current law (Eq. 11), {scenario.options.mode} "
              f"guidance, overdrive {scenario.options.overdrive:g}")
        print(results.law_table(x_a))
        print(f"  TOF {results.hours_minutes(plan.solution.tof_s)} "
              f"(first segment {results.hours_minutes(plan.duration_s)} of {plan.count}"
              + (f", {plan.revolutions} revolutions)" if plan.revolutions else ")"))
    return 0


def cmd_simulate(args: argparse.Namespace) -> int:
    from edt_tools.flight import fly

    scenario = scenario_of(args)
    check_json(args)
    check_flight(scenario, args.segments or scenario.segments, args.control_period)
    if args.seed is not None and args.run is None:
        raise ScenarioError("--seed: needs --run K (the seed of a campaign's run)")
    if args.run is None:
        note_nominal(scenario, "simulate")
    result = fly(scenario, segments=args.segments, control_period_s=args.control_period)
    data = results.base_json(scenario, result.segments, result.control_period_s)
    data.update(results.guidance_json(scenario.options))
    data["laws"] = [{"t_start_s": law.t_start_s, "duration_s": law.duration_s, "tof_s": law.tof_s,
                     "X_A": law.x_a, "overdrive": results.overdrive_json(law.overdrive),
                     "kind": law.kind} for law in result.laws]
    data["X_A"] = result.laws[0].x_a
    data["tof_s"] = result.flight_time_s
    data["final"] = results.elements_json(result.final)
    data["error"] = results.errors_json(result.errors)
    data["error_kind"] = result.error_kind
    data["max_abs_current_A"] = result.max_abs_current_a
    data["ohmic_energy_A2s"] = result.ohmic_energy_a2s
    data["wall_s"] = result.wall_s
    if hasattr(result, "extra_json"):  # the realistic plant: environment, mean errors, power
        data.update(result.extra_json())
    if args.json:
        results.write_json(data, args.json)
    if args.json != "-":
        print(results.result_table(data))
        if hasattr(result, "extra_json"):
            from edt_tools.realistic_flight import summary_lines

            print("\n".join(summary_lines(result)))
    return 0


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


def main(argv: list[str] | None = None) -> int:
    from edt_tools.bound_command import add_bound_parser
    from edt_tools.campaign import add_campaign_parser
    from edt_tools.report import add_report_parser
    from edt_tools.transfer import add_transfer_parser

    def extra(sub: argparse._SubParsersAction) -> None:
        add_transfer_parser(sub)
        add_report_parser(sub)
        add_bound_parser(sub)
        add_campaign_parser(sub)

    parser = build_parser(extra)
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ScenarioError, GuidanceRequestError, OutputPathError, StoreError) as err:
        print(f"edt {args.command}: error: {printable(str(err))}", file=sys.stderr)
        return 2
    except results.OutputError as err:
        print(f"edt {args.command}: error: {printable(str(err))}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"edt {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
