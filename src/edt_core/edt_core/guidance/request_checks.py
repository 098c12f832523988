"""The checks of a transfer request, once for scenario loading and for the guidance node's goals.

Each returns the first problem as one line ``'field: reason'`` (None: no problem), with the field
named by the caller (``guidance.segments`` in a scenario, ``segments`` in a ``Transfer`` goal).
The orbit and target checks are ``edt_core.physics.orbit_checks``; the guidance options (mode,
law, overdrive) are checked by ``request.GuidanceOptions`` itself.
"""

from collections.abc import Sequence

from edt_core.bounded_text import bounded_repr
from edt_core.guidance.element_order import FREE_ELEMENTS
from edt_core.guidance.request import GuidanceOptions, GuidanceRequestError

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
