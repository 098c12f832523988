"""The ``Transfer`` goal of a scenario, as ``edt transfer`` and ``send_goal`` send it."""

from edt_core.guidance.request import LawKind

from edt_msgs.action import Transfer
from edt_tools.inputs.scenario import Scenario


def goal_of(scenario: Scenario, segments: int = 0, control_period_s: float = 0.0) -> Transfer.Goal:
    """The ``Transfer`` goal that flies ``scenario`` (segments 0: the scenario's)."""
    goal = Transfer.Goal(is_change=False, segments=int(segments or scenario.segments),
                         current_limit_a=float(scenario.onboard.vehicle.current_limit_a),
                         control_period_s=float(control_period_s))
    (goal.a_km, goal.e, goal.inclination_rad, goal.raan_rad, goal.argp_rad) = (
        float(v) for v in scenario.target.elements)
    # the scenario's guidance options
    goal.guidance_mode = str(scenario.options.mode)
    goal.overdrive = float(scenario.options.overdrive)
    goal.law = str(getattr(scenario.options, "law", LawKind.EQ11))
    goal.free_elements = list(getattr(scenario, "free", ()))
    return goal
