"""What a flight gives: the laws it flew and its outcome (``edt simulate``, campaigns, tests)."""

from dataclasses import dataclass, field

import numpy as np

from edt_tools.inputs.scenario import Scenario


@dataclass
class LawRecord:
    """One segment's law as flown."""

    t_start_s: float
    duration_s: float
    tof_s: float
    x_a: list[float]
    overdrive: float = 1.0
    kind: str = "paper"
    planned_max_abs_current_a: float = 0.0
    """I_max of the law on the enumeration grid (Eq. 16; before the overdrive) [A]."""
    law_kind: str = "eq11"
    """The law's form (``Law.law_kind``: Eq. 11 or the costate law)."""


@dataclass
class FlightResult:
    """Outcome of a transfer; errors are final minus target ([a, e, i, Omega, omega])."""

    scenario: Scenario
    segments: int
    control_period_s: float | None
    laws: list[LawRecord] = field(default_factory=list)
    final: np.ndarray = field(default_factory=lambda: np.zeros(6))
    errors: np.ndarray = field(default_factory=lambda: np.zeros(5))
    error_kind: str = "osculating"
    """What ``errors`` compare: ``osculating`` (final - fixed target) or ``mean`` (mean final - the
    target moved with its J2 drift to the end), always on the truth."""
    flight_time_s: float = 0.0
    max_abs_current_a: float = 0.0
    ohmic_energy_a2s: float = 0.0
    """Integral of I^2 dt over the flight [A^2 s]."""
    wall_s: float = 0.0
    missed: str = ""
    """Why the flight ended without landing within its goals, in one line ('' if it landed, or
    judges no goal): a re-plan that failed, a stop (re-entry, time), the terminal phase's cap."""
    steps: int = 0
    rhs_evaluations: int = 0
    libration: dict | None = None
    """With a librating truth: ``libration_flight.LibrationLoop.figures``; None: a rigid tether."""


LANDING_KINDS = ("trim", "coast")
"""The kinds of law that land the transfer after its main segments."""


def main_and_landing_s(laws: list[LawRecord], flight_time_s: float) -> tuple[float, float]:
    """(the main segments' time, the landing's time after them) of a flight [s]: the main ones end
    where the last law that is no trim or coast ends."""
    main_end = max((law.t_start_s + law.duration_s for law in laws if law.kind not in LANDING_KINDS),
                   default=0.0)
    main_end = min(main_end, flight_time_s)
    return main_end, flight_time_s - main_end
