"""The checks every orbit of a request passes: the scenario's initial and target orbits, the
guidance's goals and the plant's initial parameters (one home, ROS-free).

A problem is returned as one line ``'field: reason'`` (None: no problem); the caller raises it as
its own error type. The field names are the caller's (:class:`OrbitFields`), so a scenario names
``initial.a_km`` and a goal ``a_km``.
"""

import math
from collections.abc import Sequence
from dataclasses import dataclass

from numba import njit

from edt_core.physics.constants import R_EARTH_KM

MIN_PERIGEE_ALTITUDE_KM: float = 100.0
"""Lowest perigee altitude above the equatorial radius an orbit may have [km]."""
MAX_A_KM: float = 50_000.0
"""Largest semimajor axis of an orbit (initial and target) [km]; the plant's ``initial_a_km`` maximum."""


@dataclass(frozen=True)
class OrbitFields:
    """How the messages name one orbit's fields.

    A field is ``prefix`` + its name. ``subject`` ("" or "target ") names the orbit in the reason:
    with it, the reason names the quantity too ("target eccentricity must be ..."), since the value
    quoted is the target's and not the field's own (a ``change.e`` or a goal's relative ``e``). The
    inclination is quoted in the unit its field name ends with (``_deg``, else rad).
    """

    prefix: str = ""
    subject: str = ""
    a: str = "a_km"
    e: str = "e"
    inclination: str = "i_deg"


@njit(cache=True)
def perigee_altitude_km(a_km: float, e: float) -> float:
    """Perigee altitude a (1 - e) - R_E above the Earth's equatorial radius [km]."""
    return a_km * (1.0 - e) - R_EARTH_KM


def _must_be(fields: OrbitFields, quantity: str, rule: str) -> str:
    """The reason of a range check: 'must be <rule>', naming the quantity for a subject."""
    return f"{fields.subject}{quantity} must be {rule}" if fields.subject else f"must be {rule}"


def orbit_problem(a_km: float, e: float, inclination_rad: float,
                  fields: OrbitFields = OrbitFields()) -> str | None:
    """The first problem of an orbit as 'field: reason', or None: all finite, e in [0, 1),
    0 < a <= :data:`MAX_A_KM`, perigee altitude >= :data:`MIN_PERIGEE_ALTITUDE_KM` and inclination
    in [0, pi]. NaN fails every check."""
    a_km, e, inclination_rad = float(a_km), float(e), float(inclination_rad)
    a_field, e_field, i_field = (fields.prefix + name for name in (fields.a, fields.e, fields.inclination))
    for field, value in ((a_field, a_km), (e_field, e), (i_field, inclination_rad)):
        if not math.isfinite(value):
            return f"{field}: must be finite, got {value}"
    if not 0.0 <= e < 1.0:
        return f"{e_field}: {_must_be(fields, 'eccentricity', 'in [0, 1)')}, got {e}"
    if not a_km > 0.0:
        return f"{a_field}: {_must_be(fields, 'semimajor axis', '> 0')}, got {a_km}"
    if a_km > MAX_A_KM:
        return f"{a_field}: {fields.subject}semimajor axis {a_km:g} km is above {MAX_A_KM:g} km"
    altitude_km = perigee_altitude_km(a_km, e)
    if not altitude_km >= MIN_PERIGEE_ALTITUDE_KM:
        return (f"{a_field}: {fields.subject}perigee altitude {altitude_km:.1f} km is below "
                f"{MIN_PERIGEE_ALTITUDE_KM:g} km")
    if not 0.0 <= inclination_rad <= math.pi:
        if fields.inclination.endswith("_deg"):
            rule, value = "in [0, 180]", math.degrees(inclination_rad)
        else:
            rule, value = "in [0, pi]", inclination_rad
        return f"{i_field}: {_must_be(fields, 'inclination', rule)}, got {value}"
    return None


def target_problem(target: Sequence[float], prefix: str = "",
                   inclination_field: str = "inclination_rad") -> str | None:
    """:func:`orbit_problem` of target elements [a_km, e, i, ...] (rad), worded as the target's.
    The defaults are the ``Transfer`` goal's fields (``a_km``, ``e``, ``inclination_rad``); a
    scenario passes ``prefix="change."`` and ``inclination_field="i_deg"``."""
    fields = OrbitFields(prefix=prefix, subject="target ", inclination=inclination_field)
    return orbit_problem(target[0], target[1], target[2], fields)
