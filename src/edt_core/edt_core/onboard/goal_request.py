"""A ``Transfer`` goal made a :class:`~guidance.GuidanceRequest`, or the problem that stops it.

The guidance node's one step from an action goal to the request the flight software flies: every
rule is in ``request_checks`` (:func:`~request_checks.goal_problem`) and in
``physics.orbit_checks`` (the target). Units: km, rad, s, ns, A.
"""

import math
from dataclasses import dataclass

import numpy as np

from edt_core.guidance.change_base import changes_mean_elements, mean_change_base
from edt_core.guidance.guidance import GuidanceRequest
from edt_core.guidance.onboard_model import PlantModel
from edt_core.guidance.request import GuidanceOptions, MatrixVariant
from edt_core.guidance.request_checks import TransferGoal, goal_option_values, goal_problem
from edt_core.guidance.target import Target
from edt_core.physics.environment import Environment
from edt_core.physics.orbit_checks import target_problem
from edt_core.physics.sim_time import NS_PER_S

CONTROL_PERIOD_ATOL_S: float = 1e-9
"""A goal's control period this close to the plant's is the plant's [s]."""


@dataclass(frozen=True)
class GoalSettings:
    """What the guidance node adds to every goal: its vehicle, its planner and its defaults."""

    vehicle_limit_a: float
    """The vehicle's current limit: a goal asking more is refused [A]."""
    matrix: MatrixVariant = "corrected"
    grid_step_rad: float = math.radians(1.0)
    navigation: bool = False
    free_elements: tuple[str, ...] = ()
    """The target elements left free when the goal names none."""


@dataclass(frozen=True)
class GoalStart:
    """The plant's elements message the goal starts from."""

    t_ns: int
    state: np.ndarray
    """Inertial state [km, km/s]."""
    elements: np.ndarray
    """Osculating elements [a, e, i, Omega, omega, nu] (rad)."""
    control_period_s: float
    """The plant's control period [s]."""


def goal_options(goal: TransferGoal, settings: GoalSettings) -> GuidanceOptions:
    """The guidance options of a checked goal."""
    return GuidanceOptions(matrix=settings.matrix, grid_step_rad=settings.grid_step_rad,
                           **goal_option_values(goal))


def goal_target(goal: TransferGoal, start: GoalStart, mode: str, environment: Environment,
                model: PlantModel) -> Target:
    """The goal's target: its elements, or its change added to the start's elements (to the mean
    ones where the precise guidance flies J2, ``change_base``)."""
    if not goal.is_change:
        return Target(np.array([goal.a_km, goal.e, goal.inclination_rad,
                                goal.raan_rad % (2 * math.pi), goal.argp_rad % (2 * math.pi)]))
    change = np.array([goal.a_km, goal.e, goal.inclination_rad, goal.raan_rad, goal.argp_rad])
    base = start.elements[:5]
    if changes_mean_elements(environment.gravity, mode):
        base = mean_change_base(start.state, start.t_ns / NS_PER_S, model.params, model.env,
                                start.elements)
    return Target.from_change(base, change)


def request_from_goal(goal: TransferGoal, start: GoalStart, settings: GoalSettings,
                      environment: Environment, model: PlantModel) -> GuidanceRequest | str:
    """The request of ``goal`` flown from ``start`` on the flight software's ``environment`` and
    ``model`` (``flight_software.Onboard``), or its first problem as 'field: reason'."""
    problem = goal_problem(goal, settings.vehicle_limit_a)
    if problem is not None:
        return problem
    period = start.control_period_s
    if goal.control_period_s and abs(goal.control_period_s - period) > CONTROL_PERIOD_ATOL_S:
        return f"control_period_s: the plant runs at {period:g} s, the goal asks {goal.control_period_s:g} s"
    options = goal_options(goal, settings)
    target = goal_target(goal, start, options.mode, environment, model)
    problem = target_problem(target.elements)
    if problem is not None:
        return problem
    free = tuple(goal.free_elements) or settings.free_elements
    return GuidanceRequest(target, goal.segments, options, free, navigation=settings.navigation,
                           epoch_s=start.t_ns / NS_PER_S)
