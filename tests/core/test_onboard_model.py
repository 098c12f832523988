"""The truth apart from the flight software's model (the scenario's ``onboard:`` block).

The plant flies ``vehicle:`` and ``environment:``; the guidance and the controller use the
``onboard:`` model. Truths used here, outside the code under test:
- the first law is planned from the initial state, which both truths share, so it can depend only
  on the onboard model: two flights on different truths with the same onboard model must start
  with the same law to the last bit, and a flight whose onboard model differs must not;
- the Earth's dipole is IGRF's degree-1 term, so an onboard tilted dipole at the geomagnetic pole
  (polarity reversed from the paper's, tilt 180 - 9.7 deg) is a close but wrong model: the miss on
  the truth is larger than the matched flight's, and far smaller than the change flown.
"""

import copy

import numpy as np
import pytest
from edt_tools.flight.engine import fly
from edt_tools.graph.parameters import scenario_overlay
from edt_tools.inputs.scenario import ScenarioError, scenario_from_dict
from numpy.testing import assert_array_equal

PERIOD_S = 10.0
RAISE_KM = 10.0
EARTH_DIPOLE = {"field": "tilted_dipole", "tilt_deg": 170.3, "longitude_deg": 107.3}
TRUTH = {
    "name": "onboard_case",
    "vehicle": {"mass_kg": 1000, "tether_length_km": 15, "current_limit_A": 5, "tether_resistance_ohm": 280},
    "initial": {"a_km": 6878.0, "e": 0.02, "i_deg": 30, "raan_deg": 0, "argp_deg": 30, "nu_deg": 0},
    "change": {"a_km": RAISE_KM},
    "environment": {"gravity": "j2", "field": "igrf", "igrf_degree": 13,
                    "epoch_utc": "2003-01-01T00:00:00Z", "plasma": "corotating"},
    "guidance": {"segments": 1, "mode": "precise", "free": ["argp", "raan"]},
}


def scenario(truth_env: dict | None = None, onboard: dict | None = None):
    data = copy.deepcopy(TRUTH)
    if truth_env is not None:
        data["environment"] = dict(data["environment"], **truth_env)
        data["environment"].pop("igrf_degree", None)
    if onboard is not None:
        data["onboard"] = onboard
    return scenario_from_dict(data)


@pytest.fixture(scope="module")
def flights():
    return {"matched": fly(scenario(), control_period_s=PERIOD_S),
            "believes a dipole": fly(scenario(onboard=EARTH_DIPOLE), control_period_s=PERIOD_S),
            "dipole truth": fly(scenario(truth_env=EARTH_DIPOLE), control_period_s=PERIOD_S)}


def test_the_first_law_depends_on_the_onboard_model_only(flights) -> None:
    believes, dipole_truth, matched = (flights[k] for k in ("believes a dipole", "dipole truth", "matched"))
    assert_array_equal(believes.laws[0].x_a, dipole_truth.laws[0].x_a)
    assert not np.allclose(believes.laws[0].x_a, matched.laws[0].x_a, rtol=1e-6, atol=0)


def test_a_wrong_model_misses_on_the_truth(flights) -> None:
    believes, matched = flights["believes a dipole"], flights["matched"]
    assert believes.error_kind == matched.error_kind == "mean"
    assert abs(matched.errors[0]) < 1e-5  # the matched flight lands (the goal 0.01 km)
    assert 10 * abs(matched.errors[0]) < abs(believes.errors[0]) < 0.05 * RAISE_KM, believes.errors
    assert not np.array_equal(believes.final, matched.final)
    # the errors are the truth's: the same truth, the same target
    assert_array_equal(believes.scenario.target.elements, matched.scenario.target.elements)


def test_without_an_onboard_block_the_model_is_the_truth() -> None:
    s = scenario()
    assert s.onboard_override is None
    assert s.onboard.vehicle == s.vehicle and s.onboard.environment == s.environment


def test_onboard_keys_it_leaves_out_take_the_truths_values() -> None:
    s = scenario(onboard={"tether_resistance_ohm": 250.0, "igrf_degree": 3})
    assert s.onboard.vehicle.tether_resistance_ohm == 250.0
    assert s.onboard.vehicle.mass_kg == s.vehicle.mass_kg
    assert s.onboard.environment.igrf_degree == 3
    assert s.onboard.environment.gravity == s.environment.gravity == "j2"
    assert s.environment.igrf_degree == 13


@pytest.mark.parametrize("block, message", [
    ({"field": "map"}, "onboard.field: must be one of"),
    ({"tether_resistance_ohm": -1.0}, "onboard.tether_resistance_ohm: must be >= 0"),
    ({"mass_kg": 0.0}, "onboard.mass_kg: must be > 0"),
    ({"nu_deg": 3.0}, "onboard.nu_deg: unknown key"),
    ({"tilt_deg": 5.0}, "onboard.tilt_deg: only with field: tilted_dipole"),
], ids=["field", "resistance", "mass", "unknown", "tilt on igrf"])
def test_a_bad_onboard_block_is_refused_naming_the_key(block: dict, message: str) -> None:
    with pytest.raises(ScenarioError, match=message):
        scenario(onboard=block)


def test_the_graph_gives_the_plant_the_truth_and_the_flight_software_the_model() -> None:
    overlays = scenario_overlay(scenario(onboard=dict(EARTH_DIPOLE, tether_resistance_ohm=250.0)), PERIOD_S)
    assert overlays["plant"]["env_field"] == "igrf"
    assert overlays["plant"]["tether_resistance_ohm"] == 280.0
    for node in ("guidance", "current_controller"):
        assert overlays[node]["env_field"] == "tilted_dipole", node
        assert overlays[node]["env_tilt_deg"] == 170.3, node
        assert overlays[node]["tether_resistance_ohm"] == 250.0, node


def test_the_plant_flies_at_most_its_own_limit_whatever_the_onboard_model_believes() -> None:
    """The flight software believes 5 A, the truth's supply gives 3 A: the first law is the one
    planned for 5 A, and the plant clips every command to 3 A (as the plant node does)."""
    data = copy.deepcopy(TRUTH)
    data["vehicle"]["current_limit_A"] = 3.0
    data["onboard"] = {"current_limit_A": 5.0}
    believes_more = fly(scenario_from_dict(data), control_period_s=PERIOD_S)
    matched_5a = fly(scenario(), control_period_s=PERIOD_S)  # the same onboard model, a 5 A truth
    assert_array_equal(believes_more.laws[0].x_a, matched_5a.laws[0].x_a)
    assert matched_5a.max_abs_current_a > 3.0  # the same laws ask for more than the truth gives
    assert believes_more.max_abs_current_a == 3.0
    assert not np.array_equal(believes_more.final, matched_5a.final), "the clip changed what was flown"
