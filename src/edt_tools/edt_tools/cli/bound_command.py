"""``edt bound``: the least flight time any current within the limits could achieve (an LP)."""

import argparse
import math
import time

import numpy as np
from edt_core.guidance.costate.least_tof import VARIANTS, BoundGrid, TimeBound, time_bound
from edt_core.guidance.onboard_model import MovingTarget, PlantModel
from edt_core.guidance.request import CHANGE_NAMES, GuidanceRequestError
from edt_core.physics.elements import elements_from_degrees
from edt_core.physics.plant import TetherPlant

from edt_tools.cli.arguments import _segments, add_scenario_arguments, check_json
from edt_tools.flight import result_format
from edt_tools.inputs.scenario import Scenario, ScenarioError, load_scenario

VARIANT_LABELS: dict[str, str] = {
    "bound": "current free in u and the Earth's rotation, both limits",
    "bound_u_only": "current a function of u only, both limits",
    "bound_no_power_limit": "current free in u and the Earth's rotation, |I| <= I_max only",
    "bound_u_only_no_power_limit": "current a function of u only, |I| <= I_max only",
}
NODAL_KEYS: tuple[str, ...] = ("a_km", "ex", "ey", "i_deg", "raan_deg")
MIN_N_U = 16
MIN_N_THETA = 4
"""Coarsest grid: fewer nodes miss the law's 2u harmonic or the Earth's rotation, and the LP then
finds no current for a change that finer grids reach."""
MAX_GRID_NODES = 131_072
"""Most grid nodes (n_u x n_theta): the LP's time and memory grow faster than the node count
(docs/faults.md has the measurements)."""


def check_grid(n_u: int, n_theta: int) -> None:
    """Refuse a grid too coarse to mean anything or too large to solve in seconds."""
    if n_u < MIN_N_U:
        raise ScenarioError(f"--n-u: must be at least {MIN_N_U} (coarser grids miss the 2u harmonic), "
                            f"got {n_u}")
    if n_theta < MIN_N_THETA:
        raise ScenarioError(f"--n-theta: must be at least {MIN_N_THETA} (coarser grids miss the Earth's "
                            f"rotation), got {n_theta}")
    if n_u * n_theta > MAX_GRID_NODES:
        raise ScenarioError(f"--n-u x --n-theta: {n_u} x {n_theta} = {n_u * n_theta} grid nodes, more than "
                            f"{MAX_GRID_NODES} (the LP's time and memory grow with the grid)")


def check_change(scenario: Scenario) -> None:
    """Refuse, as ``edt plan`` does, a scenario whose target is its initial orbit (the elements a
    ``change:`` was added to: the mean ones where ``change_from`` says so)."""
    base = np.asarray(scenario.initial[:5], dtype=float)
    if scenario.change_base is not None:
        base = elements_from_degrees(*scenario.change_base, 0.0)[:5]
    delta = np.asarray(scenario.target.elements[:5], dtype=float) - base
    delta[2:] = (delta[2:] + math.pi) % (2.0 * math.pi) - math.pi
    if not np.any(delta != 0.0):
        raise GuidanceRequestError("change", "empty request: every element change is zero")


def add_bound_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bound", help="the least TOF of any current within the limits (LP bound)")
    add_scenario_arguments(p)
    p.add_argument("--n-u", type=_segments, default=BoundGrid.n_u, metavar="N",
                   help=f"argument-of-latitude nodes of the grid (default {BoundGrid.n_u})")
    p.add_argument("--n-theta", type=_segments, default=BoundGrid.n_theta, metavar="N",
                   help=f"Earth rotation angles of the grid (default {BoundGrid.n_theta})")
    p.set_defaults(func=cmd_bound)


def scenario_bound(scenario: Scenario, grid: BoundGrid) -> TimeBound:
    """The bounds of a scenario's transfer on its plant (the truth: its limits and field)."""
    plant = TetherPlant(scenario.initial, scenario.vehicle, environment=scenario.environment)
    target = MovingTarget(np.asarray(scenario.target.elements, dtype=float),
                          drift=scenario.environment.gravity == "j2")
    return time_bound(plant.state, 0.0, target, PlantModel.of(plant), scenario.free, grid)


def _change_json(delta: np.ndarray, keep: tuple[int, ...], nodal: bool) -> dict[str, float]:
    keys = NODAL_KEYS if nodal else CHANGE_NAMES
    out = {}
    for k in keep:
        out[keys[k]] = math.degrees(delta[k]) if keys[k].endswith("_deg") else float(delta[k])
    return out


def bound_json(scenario: Scenario, bound: TimeBound, wall_s: float) -> dict:
    """The JSON result of ``edt bound``."""
    veh = scenario.vehicle
    main = bound.variants["bound"]
    data = {"scenario": scenario.name}
    data.update({f"{name}_h": bound.variants[name].tof_s / 3600.0 for name, _, _ in VARIANTS})
    data["grid"] = {"n_u": bound.grid.n_u, "n_theta": bound.grid.n_theta}
    keys = NODAL_KEYS if bound.nodal else CHANGE_NAMES
    data["variants"] = {name: {
        "tof_h": v.tof_s / 3600.0, "iterations": v.iterations,
        "mean_power_W": v.mean_power_w, "peak_power_W": v.peak_power_w,
        "energy_kWh": v.energy_j / 3.6e6, "at_band_end_share": v.at_band_end_share,
        "costates": {keys[k]: float(c) for k, c in zip(bound.keep, v.costates, strict=True)},
    } for name, v in bound.variants.items()}
    data["form"] = "e-vector (nodal)" if bound.nodal else "elements"
    data["targeted"] = [keys[k] for k in bound.keep]
    data["change"] = _change_json(main.posed.delta, bound.keep, bound.nodal)
    data["elements_start"] = result_format.elements_json(bound.mean_start[:5], with_nu=False)
    data["elements_mid"] = result_format.elements_json(main.posed.mid, with_nu=False)
    data["current_limit_A"] = veh.current_limit_a
    data["power_limit_W"] = veh.power_limit_w if veh.power_limit_w < math.inf else None
    data["resistance_ohm"] = veh.resistance_ohm
    data["wall_s"] = wall_s
    return data


def cmd_bound(args: argparse.Namespace) -> int:
    check_grid(args.n_u, args.n_theta)
    scenario = load_scenario(name=args.scenario, path=args.config)
    check_change(scenario)
    check_json(args)
    wall0 = time.perf_counter()
    bound = scenario_bound(scenario, BoundGrid(n_u=args.n_u, n_theta=args.n_theta))
    data = bound_json(scenario, bound, time.perf_counter() - wall0)
    if args.json:
        result_format.write_json(data, args.json)
    if args.json != "-":
        print(f"scenario {scenario.name}: least flight time within the limits (LP on a "
              f"{args.n_u} x {args.n_theta} grid in u and the Earth's rotation, at the "
              "mid-transfer elements)")
        for name, _, _ in VARIANTS:
            v = bound.variants[name]
            print(f"  {v.tof_s / 3600.0:9.1f} h  {VARIANT_LABELS[name]} (optimum: mean power "
                  f"{v.mean_power_w / 1e3:.2f} kW, peak {v.peak_power_w / 1e3:.2f} kW, "
                  f"energy {v.energy_j / 3.6e6:.0f} kWh)")
        print(f"  targeted ({data['form']}): {', '.join(data['targeted'])}")
    return 0
