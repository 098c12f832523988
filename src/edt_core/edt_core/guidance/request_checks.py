"""The checks of a transfer request, once for scenario loading and for the guidance node's goals.

Each returns the first problem as one line ``'field: reason'`` (None: no problem), with the field
named by the caller (``guidance.segments`` in a scenario, ``segments`` in a ``Transfer`` goal).
The orbit and target checks are ``edt_core.physics.orbit_checks``; the guidance options (mode,
law, overdrive) are checked by ``request.GuidanceOptions`` itself. :func:`goal_problem` holds every
rule of a goal that needs no elements (``goal_request.request_from_goal`` adds the rest).
"""

import math
from collections.abc import Sequence
from typing import Protocol

from edt_core.bounded_text import bounded_repr
from edt_core.guidance.element_order import FREE_ELEMENTS
from edt_core.guidance.law.law_check import LIMIT_RTOL
from edt_core.guidance.request import GuidanceOptions, GuidanceRequestError, LawKind

MAX_SEGMENTS: int = 1000
"""Most segments a transfer may be split into (each re-plan costs a solve) [-]."""


def segments_problem(segments: int, field: str = "segments") -> str | None:
    """``segments`` must be a count in [1, MAX_SEGMENTS]."""
    if segments < 1:
        return f"{field}: must be >= 1, got {bounded_repr(segments)}"
    if segments > MAX_SEGMENTS:
        return f"{field}: must be at most {MAX_SEGMENTS}, got {bounded_repr(segments)}"
    return None


def free_problem(free: Sequence[str], field: str = "free_elements") -> str | None:
    """Free elements: known names (``argp``, ``raan``), each once."""
    for name in free:
        if name not in FREE_ELEMENTS:
            return f"{field}: unknown element {bounded_repr(name)} (allowed: {', '.join(FREE_ELEMENTS)})"
    if len(set(free)) != len(free):
        return f"{field}: repeated element in {bounded_repr(list(free))}"
    return None


def options_problem(options: dict, fields: dict[str, str] | None = None) -> str | None:
    """The problem ``GuidanceOptions(**options)`` finds, its field renamed through ``fields``
    (e.g. ``{"mode": "guidance_mode"}``)."""
    try:
        GuidanceOptions(**options)
    except GuidanceRequestError as err:
        return f"{(fields or {}).get(err.field, err.field)}: {err.reason}"
    return None


def free_mode_problem(free: Sequence[str], mode: str, field: str = "free_elements") -> str | None:
    """Free elements only with the precise mode (the environment-aware guidance frees them)."""
    if free and mode != "precise":
        return f"{field}: only a precise goal (the environment-aware guidance) leaves them free"
    return None


class TransferGoal(Protocol):
    """The fields of a ``Transfer`` goal (km, rad, A, s); empty text and 0 mean the defaults."""

    a_km: float
    e: float
    inclination_rad: float
    raan_rad: float
    argp_rad: float
    is_change: bool
    segments: int
    current_limit_a: float
    control_period_s: float
    guidance_mode: str
    overdrive: float
    law: str
    free_elements: Sequence[str]


GOAL_FIELDS = {"mode": "guidance_mode"}
"""The goal's names of the ``GuidanceOptions`` fields."""


def goal_option_values(goal: TransferGoal) -> dict:
    """The goal's ``GuidanceOptions`` values, its empty ones the defaults (mode paper, overdrive 1,
    law eq11)."""
    return {"mode": goal.guidance_mode or "paper", "overdrive": goal.overdrive or 1.0,
            "law": goal.law or LawKind.EQ11}


def goal_problem(goal: TransferGoal, vehicle_limit_a: float) -> str | None:
    """The first invalid field of a goal flown on a vehicle of current limit ``vehicle_limit_a``
    [A], as 'field: reason', or None."""
    for name in ("a_km", "e", "inclination_rad", "raan_rad", "argp_rad", "current_limit_a",
                 "control_period_s"):
        value = getattr(goal, name)
        if not math.isfinite(value):
            return f"{name}: must be finite, got {value}"
    if goal.current_limit_a <= 0.0:
        return f"current_limit_a: must be > 0, got {goal.current_limit_a}"
    if goal.control_period_s < 0.0:
        return f"control_period_s: must be >= 0, got {goal.control_period_s}"
    problem = (segments_problem(goal.segments) or options_problem(goal_option_values(goal), GOAL_FIELDS)
               or free_problem(list(goal.free_elements)))
    if problem is not None:
        return problem
    if goal.current_limit_a > vehicle_limit_a * (1.0 + LIMIT_RTOL):
        return (f"current_limit_a: {goal.current_limit_a:g} A exceeds the vehicle's limit "
                f"{vehicle_limit_a:g} A")
    return free_mode_problem(goal.free_elements, goal.guidance_mode)
