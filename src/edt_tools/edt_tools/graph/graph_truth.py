"""What the graph's nodes can model of a scenario: a flight through the graph is refused, before any
process starts, when the truth (or the flight software's onboard model) that its nodes would build
from their parameters is not the scenario's.

The check is a round trip (``parameters.graph_overlay``): the scenario's node parameters
(``parameters.scenario_overlay`` on the shipped files) are turned back into the vehicle and the
environment the nodes build (``edt_ros.environment_parameters.onboard_from_parameters``: the plant's
truth, the guidance's and the controller's onboard model), and every scenario key that matters to
the flight is compared with the scenario's.
A key the parameters do not carry comes back as its default and is named; so is an option the
nodes do not fly at all (the librating tether and its envelope).
"""

from typing import Any

from edt_core.onboard.flight_software import Onboard
from edt_core.physics.environment import Environment
from edt_core.physics.plant import Vehicle
from edt_ros.environment_parameters import onboard_from_parameters

from edt_tools.inputs.scenario import Scenario, ScenarioError


def model_terms(vehicle: Vehicle, environment: Environment) -> dict[str, Any]:
    """The scenario keys of a vehicle in an environment that change a flight, with their values
    (the tether's conductor and the space weather only with a plasma, the drag only with an
    atmosphere: without them no flight reads them)."""
    terms: dict[str, Any] = {
        "vehicle.mass_kg": vehicle.mass_kg, "vehicle.tether_length_km": vehicle.tether_length_km,
        "vehicle.current_limit_A": vehicle.current_limit_a,
        "vehicle.tether_resistance_ohm": vehicle.resistance_ohm,
        "vehicle.power_limit_W": vehicle.power_limit_w,
        "environment.gravity": environment.gravity, "environment.field": environment.field,
        "environment.tilt_deg": environment.tilt_deg, "environment.longitude_deg": environment.longitude_deg,
        "environment.igrf_degree": environment.igrf_degree, "environment.epoch_utc": environment.epoch_utc,
        "environment.plasma": environment.plasma, "environment.ionosphere": environment.ionosphere,
        "environment.atmosphere": environment.atmosphere}
    if environment.has_plasma:
        terms["environment.space_weather"] = environment.space_weather
        terms["vehicle.tether"] = vehicle.conductor
    if environment.atmosphere != "none":
        terms["vehicle.drag_area_m2"] = vehicle.drag_area_m2
        terms["vehicle.drag_coefficient"] = vehicle.drag_coefficient
    return terms


def _first_difference(wanted: Onboard, built: Onboard, prefix: str) -> str | None:
    want = model_terms(wanted.vehicle, wanted.environment)
    got = model_terms(built.vehicle, built.environment)
    for key, value in want.items():
        if got.get(key) != value:
            return f"{prefix}{key}: {value!r}, but the graph's nodes would fly {got.get(key)!r}"
    return None


def graph_problem(scenario: Scenario, params: dict[str, dict[str, Any]]) -> str | None:
    """Why the graph cannot fly ``scenario`` as the in-process engine does with the node parameters
    ``params`` (node -> its values, the shipped ones included), one line naming the key, or None.
    The truth first, then the flight software's onboard model."""
    if scenario.libration is not None:
        return ("environment.libration: the graph's plant node does not integrate the librating "
                "tether (fly it in process: edt simulate)")
    if scenario.envelope is not None:
        return ("libration: the graph's current controller does not shape the current to the "
                "envelope (fly it in process: edt simulate)")
    truth = onboard_from_parameters(params["plant"])
    problem = _first_difference(Onboard(scenario.vehicle, scenario.environment), truth, "")
    if problem is not None:
        return f"{problem} (the plant's truth would be weaker than the scenario's)"
    for node in ("guidance", "current_controller"):
        onboard = onboard_from_parameters(params[node])
        problem = _first_difference(scenario.onboard, onboard, "onboard: ")
        if problem is not None:
            return f"{problem} (the {node} node's model would not be the scenario's)"
    return None


def check_graph_scenario(scenario: Scenario, params: dict[str, dict[str, Any]]) -> None:
    """ScenarioError (exit 2) when the graph cannot fly ``scenario`` as it is (:func:`graph_problem`)."""
    problem = graph_problem(scenario, params)
    if problem is not None:
        raise ScenarioError(problem)
