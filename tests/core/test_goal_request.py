"""A Transfer goal made a guidance request, or the one-line problem that refuses it."""

import math
from types import SimpleNamespace

import numpy as np
from edt_core.guidance.guidance import GuidanceRequest
from edt_core.guidance.request import LawKind
from edt_core.onboard.flight_software import Onboard
from edt_core.onboard.goal_request import GoalSettings, GoalStart, request_from_goal
from edt_core.physics.elements import elements_to_cartesian
from edt_core.physics.environment import Environment
from edt_core.physics.plant import Vehicle

MU_KM3_S2 = 398600.4418


def _goal(**fields) -> SimpleNamespace:
    goal = dict(a_km=10.0, e=0.0, inclination_rad=0.0, raan_rad=0.0, argp_rad=0.0, is_change=True,
                segments=1, current_limit_a=5.0, control_period_s=0.0, guidance_mode="", overdrive=0.0,
                law="", free_elements=[])
    goal.update(fields)
    return SimpleNamespace(**goal)


def _answer(goal, vehicle_limit_a: float = 5.0):
    elements = np.array([6878.0, 0.02, math.radians(30.0), 0.0, math.radians(30.0), 0.0])
    start = GoalStart(0, np.concatenate(elements_to_cartesian(elements, MU_KM3_S2)), elements, 10.0)
    onboard = Onboard(Vehicle(), Environment())
    return request_from_goal(goal, start, GoalSettings(vehicle_limit_a), onboard.environment, onboard.model)


def test_an_empty_field_is_the_default_and_a_change_is_added_to_the_start() -> None:
    request = _answer(_goal())
    assert isinstance(request, GuidanceRequest)
    options = request.options
    assert (options.mode, options.overdrive, options.law) == ("paper", 1.0, LawKind.EQ11)
    assert request.target.elements[0] == 6888.0 and request.segments == 1


def test_every_rule_names_its_field() -> None:
    refused = {
        "free_elements: only a precise goal": _goal(free_elements=["argp"]),
        "current_limit_a: 6 A exceeds the vehicle's limit 5 A": _goal(current_limit_a=6.0),
        "control_period_s: the plant runs at 10 s, the goal asks 2 s": _goal(control_period_s=2.0),
        "a_km: must be finite": _goal(a_km=math.nan),
        "segments: must be >= 1": _goal(segments=0),
        "guidance_mode: must be one of paper, precise": _goal(guidance_mode="fast"),
        "e: target eccentricity": _goal(e=1.0),
    }
    for message, goal in refused.items():
        answer = _answer(goal)
        assert isinstance(answer, str) and answer.startswith(message), (message, answer)
