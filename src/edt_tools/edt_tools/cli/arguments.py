"""The ``edt`` command line's shared arguments and pre-flight checks (every subcommand uses them;
``cli`` registers the subcommands, so this module imports none of them)."""

import argparse
import dataclasses
import math
import sys

from edt_core.bounded_text import bounded_repr
from edt_core.guidance.request import GUIDANCE_MODES, GuidanceRequestError, LawKind, parse_overdrive
from edt_core.guidance.request_checks import MAX_SEGMENTS

from edt_tools.inputs import limits
from edt_tools.inputs.limits import printable
from edt_tools.inputs.output_paths import check_file
from edt_tools.inputs.scenario import Scenario, ScenarioError, load_scenario


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (the usage is in ``--help``), exit 2; an
    option is never taken from a prefix of its name (``--run`` is not ``--run-dir``)."""

    def __init__(self, *args, **kwargs) -> None:
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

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
    if not 1 <= value <= MAX_SEGMENTS:
        raise argparse.ArgumentTypeError(f"must be in [1, {MAX_SEGMENTS}], got {bounded_repr(value)}")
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
    parser.add_argument("--law", choices=[kind.value for kind in LawKind],
                        help="main segments' current law: eq11 (the paper's) or costate (precise "
                             "guidance; default: the scenario's)")


def add_flight_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--segments", type=_segments, metavar="N",
                        help="guidance segments (default: the scenario's)")
    parser.add_argument("--control-period", type=_positive_float, metavar="S",
                        help="sampled current held for S seconds (default: continuous)")
    add_guidance_arguments(parser)


def scenario_of(args: argparse.Namespace) -> Scenario:
    """The scenario the arguments name (run K of its campaign with ``--run``), with the guidance
    options given on the command line."""
    if getattr(args, "run", None) is not None:
        from edt_tools.cli.single_run import run_scenario_of

        scenario = run_scenario_of(args)
    else:
        scenario = load_scenario(name=args.scenario, path=args.config)
    given = {"mode": getattr(args, "guidance", None), "overdrive": getattr(args, "overdrive", None),
             "law": getattr(args, "law", None)}
    given = {k: v for k, v in given.items() if v is not None}
    if not given:
        return scenario
    options = dataclasses.replace(scenario.options, **given)
    return dataclasses.replace(scenario, options=options)


def check_flight(scenario: Scenario, segments: int, control_period_s: float | None) -> None:
    """Refuse, before anything is flown, a flight outside the documented bounds (``limits``): a
    control period against the orbit periods, a planned time of flight or a number of control
    steps too large; a request the guidance cannot serve raises its GuidanceRequestError."""
    from edt_core.guidance.paper.segments import plan_segment

    veh = scenario.vehicle
    if scenario.navigation is not None and control_period_s is None:
        raise ScenarioError("navigation: needs --control-period (the sensor feeds the sampled controller)")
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
