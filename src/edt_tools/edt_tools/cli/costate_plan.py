"""``edt plan --law costate``: the first segment of the costate guidance (costates, bound, duration)."""

import numpy as np
from edt_core.guidance.aware.options import AwareOptions
from edt_core.guidance.costate.planner import CostatePlan, plan_costate
from edt_core.guidance.onboard_model import MovingTarget, PlantModel
from edt_core.physics.plant import TetherPlant

from edt_tools.flight import result_format
from edt_tools.inputs.scenario import Scenario

ROW_NAMES: tuple[str, ...] = ("a", "e", "omega", "i", "Omega")
NODAL_ROW_NAMES: tuple[str, ...] = ("a", "e cos omega", "e sin omega", "i", "Omega")


def first_costate_plan(scenario: Scenario) -> CostatePlan:
    """The first main segment as the flight plans it, on the onboard model from the start state."""
    ob = scenario.onboard.vehicle
    model = PlantModel.build(scenario.onboard.environment, ob.mass_kg, ob.tether_length_km,
                             ob.current_limit_a, ob.resistance_ohm, ob.power_limit_w)
    plant = TetherPlant(scenario.initial, scenario.vehicle, environment=scenario.environment)
    target = MovingTarget(np.asarray(scenario.target.elements, dtype=float),
                          drift=scenario.onboard.environment.gravity == "j2")
    return plan_costate(0, scenario.segments, plant.state, 0.0, target, model,
                        AwareOptions(free=scenario.free), scenario.options.overdrive)


def costate_plan_json(scenario: Scenario, plan: CostatePlan) -> dict:
    """The JSON of ``edt plan`` for the costate law."""
    data = result_format.base_json(scenario, scenario.segments, None)
    data.pop("control_period_s")
    data.update(result_format.guidance_json(scenario.options))
    data.update({"costates": plan.costates.tolist(), "nodal": plan.nodal, "tof_s": plan.tof_s,
                 "duration_s": plan.duration_s, "revolutions": plan.revolutions})
    return data


def costate_plan_lines(scenario: Scenario, plan: CostatePlan) -> list[str]:
    """The text of ``edt plan`` for the costate law."""
    names = NODAL_ROW_NAMES if plan.nodal else ROW_NAMES
    lines = [f"scenario {scenario.name}: first costate law, K {scenario.options.overdrive:g} "
             "(s = lambda . b per ampere, rates in km, rad, s)"]
    lines += [f"  lambda[{name}] {value: .6e}" for name, value in zip(names, plan.costates, strict=True)]
    lines.append(f"  TOF {result_format.hours_minutes(plan.tof_s)} (first segment "
                 f"{result_format.hours_minutes(plan.duration_s)} of {scenario.segments}, "
                 f"{plan.revolutions} revolutions)")
    return lines
