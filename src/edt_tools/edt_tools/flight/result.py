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
    steps: int = 0
    rhs_evaluations: int = 0
