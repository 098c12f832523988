"""The law in hand: what the guidance hands the current controller for one segment.

One type for every guidance (the paper's and the precise scheme's Eq. 11 laws, the
environment-aware scheme's mean-perigee laws, the costate law), so that the controller, the
in-process flight and the ``CurrentLaw`` message carry the same fields (``edt_ros`` converts it
to and from the message field for field). Units: s, ns, A, rad.
"""

from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np
from numba import njit

from edt_core.guidance.law.costate_law import OSCULATING_PERIGEE
from edt_core.guidance.request import LawKind
from edt_core.physics.sim_time import NS_PER_S


@njit(cache=True)
def mean_perigee_rad(argp_ref_rad: float, argp_rate_rad_s: float, t_ref_s: float, t_s: float) -> float:
    """The predicted mean perigee omega_m(t) = argp_ref + argp_rate (t - t_ref) at ``t_s`` [rad]."""
    return argp_ref_rad + argp_rate_rad_s * (t_s - t_ref_s)


@njit(cache=True)
def costate_perigee_rad(mean_perigee: bool, argp_ref_rad: float, argp_rate_rad_s: float, t_start_s: float,
                        t_s: float) -> float:
    """The perigee a costate law measures nu from at ``t_s`` (:meth:`Law.perigee_rad`) [rad]."""
    if not mean_perigee:
        return OSCULATING_PERIGEE
    return mean_perigee_rad(argp_ref_rad, argp_rate_rad_s, t_start_s, t_s)


class LawForm(StrEnum):
    """How a law's current is computed: Eq. 11 on the osculating nu, Eq. 11 with nu measured from
    the predicted mean perigee (the environment-aware scheme's), or the costate law."""

    EQ11 = "eq11"
    MEAN_PERIGEE = "mean_perigee"
    COSTATE = "costate"


@dataclass(frozen=True)
class Law:
    """One segment's current law, valid from ``start_ns`` for ``duration_s``."""

    index: int
    """Segment index (main segments first, then the trims) [-]."""
    count: int
    """Segments planned in all (main and trims) [-]."""
    start_ns: int
    """Sim time the segment starts at [ns]."""
    duration_s: float
    """Planned duration of the segment [s]."""
    tof_s: float
    """Remaining time of flight of the solution this law belongs to [s]."""
    x_a: np.ndarray
    """X1..X5 of Eq. 11 [A] (zeros for a costate law)."""
    current_limit_a: float
    """The limit the law is clipped to [A]."""
    gain: float = 1.0
    """The law's gain K: the flown current is clip(K law) (Eq. 11 forms; 1: the paper's law, inf:
    the sign law) or clip(K s) (the costate form; inf: bang-bang) [-]."""
    kind: str = "paper"
    """'paper', 'main', 'trim' or 'coast' (what the segment does)."""
    form: LawForm = LawForm.EQ11
    """How the current is computed. ``MEAN_PERIGEE``: Eq. 11 with nu = u - omega_m(t),
    omega_m = argp_ref + argp_rate (t - t_start) (``mean_perigee_law.sampled_mean_perigee_law_a``)."""
    argp_ref_rad: float = 0.0
    argp_rate_rad_s: float = 0.0
    costates: np.ndarray = field(default_factory=lambda: np.zeros(5))
    """lambda on the rows of ``costate_law.instant_rates`` (costate laws) [-]."""
    costate_nodal: bool = False
    costate_mean_perigee: bool = False
    """A costate law's rows take nu = u - omega_m(t) (:meth:`perigee_rad`), not the osculating nu."""
    planned_max_abs_current_a: float = 0.0
    """I_max of the law on the enumeration grid (Eq. 16; before the overdrive; 0 if not computed) [A]."""
    power_overdrive: float = 1.0
    """K of a power-overdriven precise law (``power_overdrive``; 1: within both limits everywhere)."""

    end_ns: int = field(init=False, repr=False, compare=False)
    """Sim time the segment ends at [ns] (every reader rounds the duration the same way); kept,
    because the controller asks for it every control step."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "end_ns", self.start_ns + int(round(self.duration_s * NS_PER_S)))

    def covers(self, t_ns: int) -> bool:
        """True if a control step at ``t_ns`` belongs to this segment."""
        return self.start_ns <= t_ns < self.end_ns

    @property
    def law_kind(self) -> LawKind:
        """The current law it flies (``request.LawKind``): the costate law, or Eq. 11 in either form."""
        return LawKind.COSTATE if self.form == LawForm.COSTATE else LawKind.EQ11

    @property
    def t_start_s(self) -> float:
        return self.start_ns / NS_PER_S

    def perigee_rad(self, t_s: float) -> float:
        """The perigee a costate law measures nu from at ``t_s`` [rad]: omega_m(t) with
        ``costate_mean_perigee``, else ``costate_law.OSCULATING_PERIGEE`` (the osculating one)."""
        return costate_perigee_rad(self.costate_mean_perigee, self.argp_ref_rad, self.argp_rate_rad_s,
                                   self.t_start_s, t_s)
