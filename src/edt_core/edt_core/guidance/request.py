"""What a guidance request is made of: its options, the law kinds, its errors, and what the tether
cannot change.

Every scheme serves the same request (``guidance.select_guidance``); ``request_checks`` checks the
numbers of one. Change vectors follow the paper's order
Delta = [Delta a, Delta e, Delta omega, Delta i, Delta Omega] (Eq. 14).
"""

import math
from dataclasses import dataclass
from enum import StrEnum
from typing import Literal

CHANGE_NAMES: tuple[str, ...] = ("a_km", "e", "argp_deg", "i_deg", "raan_deg")
"""User-facing names of the entries of Delta (paper order), used in error messages."""

SIN_I_MIN: float = 1e-3
"""|sin i| below this: the orbit lies in the magnetic equator; i and Omega cannot be changed [-]."""
COS_I_MIN: float = 1e-3
"""|cos i| below this: the orbit is magnetically polar; a, e and omega cannot be changed [-]."""
E_MIN: float = 1e-4
"""Eccentricity below this: omega is undefined and cannot be steered [-]."""
DEFAULT_GRID_STEP_RAD: float = math.radians(1.0)
"""Step of the I_max enumeration grid (the paper's 1 deg) [rad]."""


class GuidanceRequestError(ValueError):
    """A request the guidance cannot serve; ``field`` names the element or input at fault."""

    def __init__(self, field: str, reason: str) -> None:
        super().__init__(f"{field}: {reason}")
        self.field = field
        self.reason = reason


GuidanceMode = Literal["paper", "precise"]
GUIDANCE_MODES: tuple[str, ...] = ("paper", "precise")
"""The schemes: the paper's (Fig. 2) or the precise one."""
MatrixVariant = Literal["corrected", "paper", "exact"]
"""The variant of the averaged matrix of Eq. 14 the planner uses (``averaged_matrix.averaged_matrix``)."""


class LawKind(StrEnum):
    """How a law's current is computed: Eq. 11 (``eq11``) or the costate law (``costate``)."""

    EQ11 = "eq11"
    COSTATE = "costate"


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
