"""The documented bounds of user input, and text that is safe to print about it.

The physical bounds are the plant node's parameter ranges (``edt_sim.plant_node.PARAMETERS``), so a
scenario that loads is one the graph's plant accepts; the flight bounds keep ``simulate`` and
``transfer`` finite (a flight of at most :data:`MAX_FLIGHT_TIME_S` in at most
:data:`MAX_CONTROL_STEPS` steps). Errors quote a value with :func:`bounded_repr`, and everything the
CLI prints about input goes through :func:`printable` (no raw control characters on a terminal).
"""

import math
from typing import Any

from edt_core.bounded_text import bounded_repr
from edt_core.physics.constants import MU_EARTH_KM3_S2
from edt_core.physics.elements import keplerian_period_s

MASS_KG = (1.0, 1.0e6)
TETHER_LENGTH_KM = (0.01, 1000.0)
CURRENT_LIMIT_A = (0.001, 1000.0)
"""Closed ranges of the vehicle; the plant's ``mass_kg``, ``tether_length_km``, ``current_limit_a``."""
MAX_RESISTANCE_OHM = 1.0e7
MAX_POWER_W = 1.0e9
"""Largest ``vehicle.tether_resistance_ohm`` and ``vehicle.power_limit_W``; the plant's maxima."""
MAX_ANGLE_DEG = 360.0
"""|raan_deg|, |argp_deg|, |nu_deg| (initial, change and target) at most this [deg]."""
MIN_GRID_STEP_DEG = 0.01
"""Finest enumeration grid of the guidance (its ``grid_step_deg`` minimum) [deg]."""
MIN_CONTROL_PERIOD_S = 1.0e-3
CONTROL_PERIODS_PER_ORBIT = 20
"""The control period is at least :data:`MIN_CONTROL_PERIOD_S` and at most 1/20 of the shorter of the
initial and target orbit periods (283 s at a = 6878 km): the law's 2u harmonic changes sign four
times an orbit."""
MAX_FLIGHT_TIME_S = 2 * 365.25 * 86400.0
"""Longest planned time of flight (2 years) ``simulate`` and ``transfer`` fly [s]."""
MAX_CONTROL_STEPS = 10_000_000
"""Most control steps (planned time of flight / control period) of a sampled flight."""
MAX_LINE_CHARS = 400
"""Longest error line printed (a message quoting a long value is cut)."""


def printable(text: str) -> str:
    """``text`` as one printable line of at most about :data:`MAX_LINE_CHARS`: each control or
    other non-printable character escaped."""
    text = text if len(text) <= MAX_LINE_CHARS else text[:MAX_LINE_CHARS] + "..."
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def escaped(text: str) -> str:
    """``text`` with each non-printable character but the newline escaped (no length cut)."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() or c == "\n" else repr(c)[1:-1] for c in text)


def finite_number(value: Any, where: str) -> float:
    """``value`` as a finite float; ValueError naming ``where`` for anything else (a bool, a
    string, NaN, inf, an integer too large for a float)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{where}: must be a number, got {type(value).__name__} {bounded_repr(value)}")
    try:
        out = float(value)
    except OverflowError:
        out = math.inf
    if not math.isfinite(out):
        raise ValueError(f"{where}: must be finite, got {bounded_repr(value)}")
    return out


def check_range(value: float, bounds: tuple[float, float], where: str, unit: str) -> None:
    """Raise ValueError naming ``where`` unless ``value`` is within the closed ``bounds``."""
    low, high = bounds
    if not low <= value <= high:
        raise ValueError(f"{where}: must be in [{low:g}, {high:g}] {unit}, got {value:g}")


def check_control_period(control_period_s: float, a_km: tuple[float, float], where: str) -> None:
    """The control period against :data:`MIN_CONTROL_PERIOD_S` and the orbit periods of the
    semimajor axes ``a_km`` (initial, target); ValueError naming ``where``."""
    high = keplerian_period_s(float(min(a_km)), MU_EARTH_KM3_S2) / CONTROL_PERIODS_PER_ORBIT
    if not MIN_CONTROL_PERIOD_S <= control_period_s <= high:
        raise ValueError(f"{where}: must be in [{MIN_CONTROL_PERIOD_S:g}, {high:.4g}] s (at most "
                         f"1/{CONTROL_PERIODS_PER_ORBIT} of the orbit period at a = {min(a_km):.6g} km), "
                         f"got {control_period_s:g} s")


def check_flight_size(tof_s: float, control_period_s: float | None, where: str) -> None:
    """The planned time of flight against :data:`MAX_FLIGHT_TIME_S`, and its control steps against
    :data:`MAX_CONTROL_STEPS`; ValueError naming ``where`` (the scenario field to change)."""
    if not tof_s <= MAX_FLIGHT_TIME_S:
        raise ValueError(f"{where}: the planned time of flight {tof_s / 86400.0:.4g} days is longer "
                         f"than {MAX_FLIGHT_TIME_S / 86400.0:g} days (2 years)")
    if control_period_s is not None and tof_s / control_period_s > MAX_CONTROL_STEPS:
        raise ValueError(f"--control-period: {control_period_s:g} s gives {tof_s / control_period_s:.3g} "
                         f"control steps, more than {MAX_CONTROL_STEPS:.0e}")
