"""Whether a current law (a ``CurrentLaw`` message's numbers) is one the vehicle can fly.

The controller flies a law only if:
- every number is finite (the overdrive may be inf: the sign law);
- its current limit is > 0 and at most the vehicle's configured limit;
- it is physical: the guidance scales a law so that its peak |I| over an orbit is the limit, and
  the peak is at least the RMS over an orbit, sqrt(X1^2 + (X2^2 + X3^2 + X4^2 + X5^2) / 2) (the
  terms 1, cos nu, sin nu, cos 2u, sin 2u are orthogonal over nu). A law whose RMS exceeds
  ``RMS_LIMIT_FACTOR`` times its limit asks for currents no scaled law asks for (the shipped
  scenarios' laws have 0.57-0.70 times the limit);
- its segment duration is >= 0 and its overdrive is 0 (meaning 1), >= 1 or inf.
"""

import math
from collections.abc import Sequence

RMS_LIMIT_FACTOR = 1.5
"""Largest RMS of a law over an orbit, in multiples of its current limit [-]."""
LIMIT_RTOL = 1e-9
"""Relative tolerance on the law's limit against the vehicle's (float round trips) [-]."""


def law_rms_a(x_a: Sequence[float]) -> float:
    """RMS of Eq. 11 over one orbit at fixed argument of periapsis [A]."""
    x1, *periodic = x_a
    return math.sqrt(x1 * x1 + 0.5 * sum(x * x for x in periodic))


def law_problem(x_a: Sequence[float], current_limit_a: float, segment_duration_s: float,
                overdrive: float, vehicle_limit_a: float) -> str | None:
    """Why an active law must not be flown, as 'field: reason', or None if it may."""
    values = {"x_a": list(x_a), "current_limit_a": [current_limit_a],
              "segment_duration_s": [segment_duration_s]}
    for name, numbers in values.items():
        if not all(math.isfinite(v) for v in numbers):
            return f"{name}: must be finite, got {numbers if len(numbers) > 1 else numbers[0]}"
    if len(values["x_a"]) != 5:
        return f"x_a: must have 5 coefficients, got {len(values['x_a'])}"
    if not 0.0 < current_limit_a <= vehicle_limit_a * (1.0 + LIMIT_RTOL):
        return (f"current_limit_a: must be in (0, {vehicle_limit_a:g}] A (the vehicle's limit), "
                f"got {current_limit_a:g}")
    rms = law_rms_a(x_a)
    if rms > RMS_LIMIT_FACTOR * current_limit_a:
        return (f"x_a: not physical: RMS over an orbit {rms:.4g} A exceeds {RMS_LIMIT_FACTOR:g} times "
                f"the law's limit {current_limit_a:g} A")
    if segment_duration_s < 0.0:
        return f"segment_duration_s: must be >= 0, got {segment_duration_s:g}"
    if math.isnan(overdrive) or (overdrive != 0.0 and overdrive < 1.0):
        return f"overdrive: must be 0, >= 1 or inf, got {overdrive:g}"
    return None
