"""``--run K --seed S`` of ``edt simulate``: fly run K of a campaign alone, exactly as the campaign
flew it (the same dispersed scenario, :func:`edt_tools.campaign.run.run_scenario`)."""

import argparse
import sys
from collections.abc import Callable

from edt_tools.campaign.run import run_scenario
from edt_tools.inputs.dispersions import MAX_RUNS, check_seed
from edt_tools.inputs.scenario import Scenario, ScenarioError, load_scenario_data, scenario_from_dict


def int_arg(check: Callable[[int, str], int]) -> Callable[[str], int]:
    """An argparse type: an integer passed through ``check(value, where)`` (ValueError: refused)."""
    def parse(text: str) -> int:
        try:
            return check(int(text), "value")
        except ValueError as err:
            raise argparse.ArgumentTypeError(str(err).removeprefix("value: ")) from None
    return parse


def _run_index(value: int, where: str) -> int:
    if not 0 <= value < MAX_RUNS:
        raise ValueError(f"{where}: must be in [0, {MAX_RUNS - 1}] (runs count from 0), got {value}")
    return value


def add_run_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--run", type=int_arg(_run_index), metavar="K",
                        help="fly run K (from 0) of the scenario's dispersions (default: the nominal case)")
    parser.add_argument("--seed", type=int_arg(check_seed), metavar="S",
                        help="the campaign seed of --run (default: the dispersions block's)")


def run_scenario_of(args: argparse.Namespace) -> Scenario:
    """Run ``args.run``'s dispersed scenario of the campaign of ``args.seed``."""
    data, stem = load_scenario_data(name=args.scenario, path=args.config)
    nominal = scenario_from_dict(data, default_name=stem)
    if nominal.dispersions is None:
        raise ScenarioError("--run: the scenario has no dispersions block")
    seed = args.seed if args.seed is not None else nominal.dispersions.seed
    return run_scenario(data, stem, seed, args.run)[0]


def note_nominal(scenario: Scenario, command: str) -> None:
    """Say (one line on stderr) that a scenario with a dispersions block flies its nominal case."""
    if scenario.dispersions is not None:
        print(f"edt {command}: the scenario has a dispersions block: flying the nominal case "
              "(edt simulate --run K --seed S flies run K of a campaign)", file=sys.stderr)
