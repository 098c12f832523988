"""The graph's round trip of a scenario's truth (``edt_tools.graph.graph_truth``): every shipped
scenario comes back from its node parameters as it is (so ``edt transfer`` flies it), and a truth
or onboard key that the parameters lose is named."""

import pytest
from edt_tools.graph.graph_truth import graph_problem
from edt_tools.graph.parameters import run_parameters, scenario_overlay
from edt_tools.inputs.scenario import load_scenario, shipped_scenarios

PERIOD_S = 10.0


def _parameters(scenario) -> dict:
    return run_parameters(scenario_overlay(scenario, PERIOD_S))


@pytest.mark.parametrize("name", shipped_scenarios())
def test_a_shipped_scenario_flies_through_the_graph(name: str) -> None:
    scenario = load_scenario(name)
    assert graph_problem(scenario, _parameters(scenario)) is None


@pytest.mark.parametrize(("node", "parameter", "value", "key"), [
    ("plant", "env_ionosphere", "none", "environment.ionosphere: "),
    ("plant", "env_atmosphere", "none", "environment.atmosphere: "),
    ("plant", "env_f107_sfu", 100.0, "environment.space_weather: "),
    ("plant", "tether_thickness_mm", 0.1, "vehicle.tether: "),
    ("plant", "drag_area_m2", 0.0, "vehicle.drag_area_m2: "),
    ("plant", "tether_resistance_ohm", 250.0, "vehicle.tether_resistance_ohm: "),
    ("guidance", "env_ionosphere", "none", "onboard: environment.ionosphere: "),
    ("current_controller", "emitter_drop_v", 0.0, "onboard: vehicle.tether: "),
    ("plant", "libration_enabled", False, "environment.libration: "),
    ("plant", "tip_mass_kg", 10.0, "environment.libration: "),
    ("plant", "libration_pitch_rad", 0.0, "environment.libration: "),
    ("current_controller", "envelope_pitch_limit_rad", 0.0, "libration: "),
    ("current_controller", "envelope_roll_limit_rad", 0.1, "libration: "),
])
def test_a_key_the_parameters_lose_is_named(node: str, parameter: str, value, key: str) -> None:
    scenario = load_scenario("landsat_libration" if "libration" in key else "landsat_plasma")
    params = _parameters(scenario)
    params[node][parameter] = value
    problem = graph_problem(scenario, params)
    assert problem is not None and problem.startswith(key), problem
