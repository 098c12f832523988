"""The time to go the guidance predicts (the action's feedback and the guidance's status)."""

import math

from edt_core.onboard.flight_software import flight_software
from edt_core.physics.plant import TetherPlant
from edt_core.physics.sim_time import NS_PER_S
from edt_tools.flight.engine import scenario_request
from edt_tools.inputs.scenario import scenario_from_dict


def _guidance(segments: int):
    scenario = scenario_from_dict({
        "name": "raise_10_km",
        "vehicle": {"mass_kg": 1000, "tether_length_km": 15, "current_limit_A": 5},
        "initial": {"a_km": 6878.0, "e": 0.02, "i_deg": 30, "raan_deg": 0, "argp_deg": 30, "nu_deg": 0},
        "change": {"a_km": 10.0},
        "guidance": {"segments": segments},
    })
    plant = TetherPlant(scenario.initial, scenario.vehicle, environment=scenario.environment)
    guidance = flight_software(scenario.onboard, scenario_request(scenario, segments), 10.0).guidance
    return guidance, plant


def test_time_to_go_is_the_plans_whole_flight_time_then_what_follows_the_segment() -> None:
    guidance, plant = _guidance(3)
    assert math.isnan(guidance.predicted_remaining_s(0)), "no law, no prediction"
    law = guidance.update(0, plant.state, plant.elements)
    assert law is not None and law.index == 0 and law.count == 3
    assert math.isclose(guidance.predicted_remaining_s(0), law.tof_s, rel_tol=1e-12)
    half_ns = law.end_ns // 2
    assert math.isclose(guidance.predicted_remaining_s(half_ns),
                        law.tof_s - half_ns / NS_PER_S, rel_tol=1e-12)
    assert math.isclose(guidance.predicted_remaining_s(law.end_ns), law.tof_s - law.duration_s,
                        rel_tol=1e-12)


def test_the_last_segment_ends_the_flight() -> None:
    guidance, plant = _guidance(1)
    law = guidance.update(0, plant.state, plant.elements)
    assert law is not None and law.count == 1
    assert math.isclose(guidance.predicted_remaining_s(0), law.duration_s, rel_tol=1e-12)
    assert guidance.predicted_remaining_s(law.end_ns) == 0.0
