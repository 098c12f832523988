"""What the graph's nodes can model of a scenario: a flight through the graph is refused, before any
process starts, when the truth (or the flight software's onboard model) that its nodes would build
from their parameters is not the scenario's.

The check is a round trip (``parameters.graph_overlay``): the scenario's node parameters
(``parameters.scenario_overlay`` on the shipped files) are turned back into the vehicle and the
environment the nodes build (``edt_ros.environment_parameters.onboard_from_parameters``: the plant's
truth, the guidance's and the controller's onboard model), and every scenario key that matters to
the flight is compared with the scenario's.
A key the parameters do not carry comes back as its default and is named; so do the librating
tether, its attitude sensor and the controller's envelope.
"""

from typing import Any

from edt_core.onboard.flight_software import Onboard
from edt_core.physics.attitude_sensor import AttitudeSensorConfig
from edt_core.physics.environment import Environment
from edt_core.physics.plant import Vehicle
from edt_ros.environment_parameters import onboard_from_parameters
from edt_ros.libration_parameters import libration_from_parameters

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


def _libration_difference(scenario: Scenario, params: dict[str, dict[str, Any]]) -> str | None:
    """The librating tether, its attitude sensor and the controller's envelope, as the nodes would
    build them, against the scenario's."""
    plant, controller = params["plant"], params["current_controller"]
    built = libration_from_parameters(plant)
    if built != scenario.libration:
        return f"environment.libration: {scenario.libration!r}, but the graph's plant would fly {built!r}"
    if scenario.libration is not None and scenario.navigation is not None:
        wanted = scenario.attitude_sensor or AttitudeSensorConfig()
        got = AttitudeSensorConfig(plant["libration_angle_sigma_rad"], plant["libration_rate_sigma_rad_s"],
                                   plant["libration_period_s"], wanted.seed)
        if got != wanted:
            return f"navigation.libration_*: {wanted!r}, but the graph's plant would measure with {got!r}"
    envelope = scenario.envelope
    wanted_limits = (0.0,) if envelope is None else (envelope.pitch_limit_rad, envelope.roll_limit_rad)
    got_limits = tuple(controller[k] for k in ("envelope_pitch_limit_rad", "envelope_roll_limit_rad"))
    if got_limits[:len(wanted_limits)] != wanted_limits:
        return f"libration: {wanted_limits!r} rad, but the graph's controller would keep {got_limits!r}"
    return None


def graph_problem(scenario: Scenario, params: dict[str, dict[str, Any]]) -> str | None:
    """Why the graph cannot fly ``scenario`` as the in-process engine does with the node parameters
    ``params`` (node -> its values, the shipped ones included), one line naming the key, or None.
    The truth first, then the flight software's onboard model."""
    truth = onboard_from_parameters(params["plant"])
    problem = (_first_difference(Onboard(scenario.vehicle, scenario.environment), truth, "")
               or _libration_difference(scenario, params))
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
