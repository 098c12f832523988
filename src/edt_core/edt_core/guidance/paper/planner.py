"""Current-law coefficients and time of flight for a requested change (Eqs. 14-16)."""

import math
from dataclasses import dataclass

import numpy as np

from edt_core.guidance.law.current_law import max_abs_current_a
from edt_core.guidance.paper.averaged_matrix import averaged_matrix
from edt_core.guidance.paper.clipped_law import ClippedLawError, solve_clipped
from edt_core.guidance.request import (
    CHANGE_NAMES,
    GuidanceOptions,
    GuidanceRequestError,
    uncontrollable_elements,
)


@dataclass(frozen=True)
class LawSolution:
    """One solution of Eqs. 15-16."""

    x_a: np.ndarray
    """X1..X5 [A]."""
    tof_s: float
    """Time of flight at which the enumerated I_max equals the current limit [s]."""
    max_abs_current_a: float
    """I_max of the returned law over the enumeration grid [A] (= the limit)."""
    overdrive: float = 1.0
    """K of the flown current clip(K law, -limit, limit) (1: the paper's law, inf: the sign law) [-]."""


def check_request(elements: np.ndarray, delta: np.ndarray, current_limit_a: float, mass_kg: float,
                  tether_length_km: float, options: GuidanceOptions, strict: bool) -> list[int]:
    """Validate a request; return the indices of Delta that are steered (the others are left free).

    Raises :class:`GuidanceRequestError` naming the field at fault.
    """
    for name, value in (("current_limit_a", current_limit_a), ("mass_kg", mass_kg),
                        ("tether_length_km", tether_length_km),
                        ("grid_step_rad", options.grid_step_rad)):
        if not (math.isfinite(value) and value > 0.0):
            raise GuidanceRequestError(name, f"must be finite and > 0, got {value}")
    a_km, e, inclination, _, argp = (float(v) for v in elements[:5])
    if not all(math.isfinite(v) for v in (a_km, e, inclination, argp)):
        raise GuidanceRequestError("elements", f"must be finite, got {list(elements[:5])}")
    if a_km <= 0.0 or not 0.0 <= e < 1.0:
        raise GuidanceRequestError("elements", f"need a > 0 and 0 <= e < 1, got a={a_km}, e={e}")
    delta = np.asarray(delta, dtype=float)
    for k, name in enumerate(CHANGE_NAMES):
        if not math.isfinite(delta[k]):
            raise GuidanceRequestError(name, f"change must be finite, got {delta[k]}")
    if not np.any(delta != 0.0):
        raise GuidanceRequestError("change", "empty request: every element change is zero")
    dropped = uncontrollable_elements(e, inclination)
    if strict:
        # round-off of a Cartesian round trip (about 1e-12 km in a) is not a requested change
        round_off = np.array([1e-9 * a_km, 1e-12, 1e-12, 1e-12, 1e-12])
        for k, reason in dropped.items():
            if abs(delta[k]) > round_off[k]:
                raise GuidanceRequestError(CHANGE_NAMES[k], f"cannot be changed: {reason}")
    keep = [k for k in range(5) if k not in dropped]
    if not keep or not np.any(delta[keep] != 0.0):
        raise GuidanceRequestError("change", "nothing the tether can change is requested")
    return keep


def solve_law(elements: np.ndarray, delta: np.ndarray, current_limit_a: float, mass_kg: float,
              tether_length_km: float, options: GuidanceOptions = GuidanceOptions(),
              strict: bool = True) -> LawSolution:
    """X and TOF that give ``delta`` with I_max = ``current_limit_a`` (Eqs. 15 and 16).

    ``elements`` is ``[a_km, e, i, Omega, omega, ...]``; ``delta`` the paper-ordered change. An
    element the tether cannot change is an error if a change of it is asked (``strict``) and is
    otherwise left free, its coefficient set to zero (used when re-planning mid-transfer).

    With ``options.overdrive`` K > 1 the flown current is clip(K law): X is then solved (Newton
    from the paper's solution) so that the exact orbit averages of that current at ``elements``
    give ``delta``, with the law scaled as the paper scales it, and the TOF is the one those
    averages give (``clipped_law.solve_clipped``).
    """
    keep = check_request(elements, delta, current_limit_a, mass_kg, tether_length_km, options,
                         strict)
    a_km, e, inclination, _, argp = (float(v) for v in elements[:5])
    delta = np.asarray(delta, dtype=float)
    matrix = averaged_matrix(a_km, e, inclination, argp, mass_kg, tether_length_km, options.matrix)
    x_times_tof_as = np.zeros(5)
    x_times_tof_as[keep] = np.linalg.solve(matrix[np.ix_(keep, keep)], delta[keep])
    unit_max = max_abs_current_a(x_times_tof_as, argp, float(delta[2]), options.grid_step_rad)
    tof_s = unit_max / current_limit_a
    x_a = x_times_tof_as / tof_s
    if options.overdrive != 1.0:
        try:
            x_a, tof_s = solve_clipped(delta, np.asarray(elements[:5], dtype=float), keep,
                                       options.overdrive, current_limit_a, mass_kg,
                                       tether_length_km, x_a, tof_s, argp, float(delta[2]),
                                       options.grid_step_rad)
        except ClippedLawError as err:
            raise GuidanceRequestError("overdrive", str(err)) from None
    return LawSolution(x_a=x_a, tof_s=tof_s,
                       max_abs_current_a=max_abs_current_a(x_a, argp, float(delta[2]),
                                                           options.grid_step_rad),
                       overdrive=options.overdrive)
