"""The terminal phase's cap on a shot trim's gain (``AwareOptions.shot_gain_cap``).

A shot trim law more than the cap times its averaged law (plus 1 % of the limit) is not flown; the
trim is planned longer, and at last its first averaged law flies. Truths used here, outside the
code under test: the rule's arithmetic, and the averaged law itself, which the same trim planned
without shooting (``shooting_iterations=0``) is.
"""

import dataclasses
import math

import numpy as np
import pytest
from edt_core.guidance.aware.options import AwareOptions
from edt_core.guidance.aware.schedule import AwareSchedule, plan_aware
from edt_core.guidance.aware.trim_shooting import shot_within_gain
from edt_core.guidance.navigation.terminal import TerminalOptions, TerminalSchedule, with_terminal
from edt_core.guidance.onboard_model import MovingTarget
from edt_core.physics.elements import elements_to_cartesian
from edt_tools.inputs.scenario import scenario_from_dict
from numpy.testing import assert_array_equal
from test_navigation import SHORT

# navigation's short raise cut to 0.3 km, without the sensor: a trim planned from the true state
CASE = {key: value for key, value in SHORT.items() if key not in ("navigation", "change")} | {
    "name": "shot_gain_case", "target": {"a_km": SHORT["initial"]["a_km"] + 0.3}}
"""0.3 km above the initial osculating a (the others the initial osculating elements)."""


@pytest.mark.parametrize("shot,averaged,cap,expected", [
    pytest.param([0.9, -0.2], [0.3, 0.1], 3.0, True, id="at 3x"),
    pytest.param([0.9 + 0.049, 0.0], [0.3, 0.1], 3.0, True, id="within 1 % of the limit over 3x"),
    pytest.param([0.9 + 0.051, 0.0], [0.3, 0.1], 3.0, False, id="beyond 3x plus 1 % of the limit"),
    pytest.param([0.0, -2.0], [0.3, 0.1], 3.0, False, id="a negative term counts by its size"),
    pytest.param([0.04, 0.0], [0.0, 0.0], 3.0, True, id="a zero averaged law: 1 % of the limit"),
    pytest.param([50.0, 0.0], [0.3, 0.1], math.inf, True, id="no cap"),
    pytest.param([math.nan, 0.0], [0.3, 0.1], 3.0, True, id="not finite: left to the limits' check"),
])
def test_the_gain_rule(trim_inputs, shot, averaged, cap, expected) -> None:
    model = trim_inputs[2]
    assert model.current_limit_a == 5.0, "the cases' 1 % of the limit is 0.05 A"
    options = AwareOptions(shot_gain_cap=cap)
    assert shot_within_gain(np.array(shot), np.array(averaged), model, options) is expected


@pytest.fixture(scope="module")
def trim_inputs():
    scenario = scenario_from_dict(CASE, "shot_gain_case")
    model = scenario.onboard.model
    r, v = elements_to_cartesian(np.asarray(scenario.initial, dtype=float), float(model.params[0]))
    target = MovingTarget(np.asarray(scenario.target.elements, dtype=float))
    return np.concatenate([r, v]), target, model, AwareOptions(free=("argp", "raan"))


def _trim(trim_inputs, **changes):
    state, target, model, options = trim_inputs
    return plan_aware(1, 1, state, 0.0, target, model, dataclasses.replace(options, **changes), 10.0,
                      strict=False, previous=None)


def test_a_shot_always_capped_ends_on_the_first_averaged_law(trim_inputs) -> None:
    averaged = _trim(trim_inputs, shooting_iterations=0)
    shot = _trim(trim_inputs)
    capped = _trim(trim_inputs, shot_gain_cap=0.0)
    assert np.max(np.abs(shot.x_a - averaged.x_a)) > 1e-4, "the shooting changes this trim's law"
    assert_array_equal(capped.x_a, averaged.x_a)
    assert capped.duration_s == averaged.duration_s


def test_the_terminal_phase_sets_the_cap(trim_inputs) -> None:
    _, target, model, options = trim_inputs
    terminal = TerminalOptions(shot_gain_cap=2.5)
    inner = AwareSchedule(target, 1, model, with_terminal(options, terminal, False), 10.0)
    schedule = TerminalSchedule(inner, terminal)
    assert schedule.options.shot_gain_cap == 2.5
    assert math.isinf(AwareOptions().shot_gain_cap), "the open-loop scheme never caps"
