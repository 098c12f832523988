"""Current-law coefficients and time of flight for a requested change (Eqs. 14-16)."""

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from edt_core.guidance.averaged_matrix import MatrixVariant, averaged_matrix
from edt_core.guidance.clipped_law import OverdriveSolveError, solve_clipped
from edt_core.guidance.current_law import max_abs_current_a
from edt_core.guidance.law import LawKind

CHANGE_NAMES: tuple[str, ...] = ("a_km", "e", "argp_deg", "i_deg", "raan_deg")
"""User-facing names of the entries of Delta (paper order), used in error messages."""

SIN_I_MIN: float = 1e-3
"""|sin i| below this: the orbit lies in the magnetic equator; i and Omega cannot be changed [-]."""
COS_I_MIN: float = 1e-3
"""|cos i| below this: the orbit is magnetically polar; a, e and omega cannot be changed [-]."""
E_MIN: float = 1e-4
"""Eccentricity below this: omega is undefined and cannot be steered [-]."""
DEFAULT_GRID_STEP_RAD: float = math.radians(1.0)


class GuidanceRequestError(ValueError):
    """A request the guidance cannot serve; ``field`` names the element or input at fault."""

    def __init__(self, field: str, reason: str) -> None:
        super().__init__(f"{field}: {reason}")
        self.field = field
        self.reason = reason


GuidanceMode = Literal["paper", "precise"]
GUIDANCE_MODES: tuple[str, ...] = ("paper", "precise")
"""The main segments' current law: Eq. 11 (the paper's) or the costate law (``costate_law``)."""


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


def parse_overdrive(value: object) -> float:
    """K from a number or the text 'inf'; GuidanceRequestError('overdrive') unless K >= 1."""
    if isinstance(value, str) and value.strip().lower() in ("inf", "+inf", "infinity"):
        return math.inf
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise GuidanceRequestError("overdrive", f"must be a number >= 1 or inf, got {value!r}")
    k = float(value)
    if math.isnan(k) or k < 1.0:
        raise GuidanceRequestError("overdrive", f"must be >= 1 (inf for the sign law), got {value!r}")
    return k


@dataclass(frozen=True)
class GuidanceOptions:
    """Options of the guidance.

    ``mode``: ``paper`` (the paper's scheme, Fig. 2 as read in docs/paper_notes.md) or ``precise`` (whole
    revolutions, mid-segment exact averages and a final trim, see ``precise``). ``overdrive``: K of
    the flown current clip(K law, -limit, limit), K >= 1 (1: the paper's law, inf: the sign law).
    ``law``: ``eq11`` or ``costate`` (precise mode only; K its gain, inf the bang-bang).
    """

    matrix: MatrixVariant = "corrected"
    grid_step_rad: float = DEFAULT_GRID_STEP_RAD
    mode: GuidanceMode = "paper"
    overdrive: float = 1.0
    law: LawKind = LawKind.EQ11

    def __post_init__(self) -> None:
        if self.mode not in GUIDANCE_MODES:
            raise GuidanceRequestError("mode", f"must be one of {', '.join(GUIDANCE_MODES)}, "
                                       f"got {self.mode!r}")
        if self.law not in tuple(LawKind):
            raise GuidanceRequestError("law", f"must be one of {', '.join(LawKind)}, got {str(self.law)!r}")
        if self.law == LawKind.COSTATE and self.mode != "precise":
            raise GuidanceRequestError("law", "costate needs the precise guidance (mode precise)")
        object.__setattr__(self, "overdrive", parse_overdrive(self.overdrive))


def uncontrollable_elements(e: float, inclination_rad: float) -> dict[int, str]:
    """Indices of Delta the tether cannot change at these elements, with the physical reason."""
    out: dict[int, str] = {}
    if abs(math.sin(inclination_rad)) < SIN_I_MIN:
        reason = ("orbit lies in the magnetic equator (i = 0 or 180 deg): the force has no "
                  "out-of-plane component")
        out[3] = reason
        out[4] = reason
    if abs(math.cos(inclination_rad)) < COS_I_MIN:
        reason = "orbit is magnetically polar (i = 90 deg): the force has no in-plane component"
        out[0] = reason
        out[1] = reason
        out[2] = reason
    if e < E_MIN and 2 not in out:
        out[2] = f"eccentricity {e:.3g} < {E_MIN:g}: the argument of periapsis is undefined"
    return out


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
        except OverdriveSolveError as err:
            raise GuidanceRequestError("overdrive", str(err)) from None
    return LawSolution(x_a=x_a, tof_s=tof_s,
                       max_abs_current_a=max_abs_current_a(x_a, argp, float(delta[2]),
                                                           options.grid_step_rad),
                       overdrive=options.overdrive)
