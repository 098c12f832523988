"""The paper's printed final errors and the short-period bands they are compared within.

Errors are osculating final-minus-target values that carry the short-period oscillation, so they
are compared within bands: the half-amplitude h of each element is measured independently of the
flight, by continuing the last segment's law for one more orbit in 200 sub-steps and taking half
the peak-to-peak of the linearly detrended osculating error. An error passes if it is within
2 h + r of the paper's (two osculating samples of the same mean error differ by at most 2 h; r is
half a unit of the paper's last printed digit) or at least as small as the paper's (|ours| <=
|paper| + r). Shared by the in-process tests and the graph's integration tests.
"""

import math
from dataclasses import dataclass

import numpy as np
from edt_core.guidance.target import element_errors
from edt_core.physics.plant import TetherPlant
from edt_tools.flight.engine import FlightResult
from edt_tools.inputs.scenario import Scenario

from support.constants import MU

NAMES = ("a [km]", "e", "i [deg]", "Omega [deg]", "omega [deg]")
TO_PRINTED = np.array([1.0, 1.0, 180.0 / math.pi, 180.0 / math.pi, 180.0 / math.pi])
SUB_STEPS = 200


@dataclass(frozen=True)
class PaperErrors:
    """Printed final errors, element order [a, e, i, Omega, omega], with r per element."""

    equation: str
    values: tuple[float, float, float, float, float]
    half_digit: tuple[float, float, float, float, float]


# Paper order is (a, e, omega, i, Omega); rearranged here to [a, e, i, Omega, omega]. A printed
# "0" for e is read at the 4 decimals used for e elsewhere.
PAPER: dict[tuple[str, int], PaperErrors] = {
    ("orbit_raising", 1): PaperErrors("Eq. 20", (-3.88, 0.0001, -0.0005, -0.002, 0.13),
                                      (0.005, 0.00005, 0.00005, 0.0005, 0.005)),
    ("orbit_raising", 5): PaperErrors("Eq. 21", (-0.24, 0.0, 0.0005, -0.0004, 0.05),
                                      (0.005, 0.00005, 0.00005, 0.00005, 0.005)),
    ("inclination_change", 1): PaperErrors("Eq. 24", (-0.77, -0.0003, 0.36, 0.002, 0.11),
                                           (0.005, 0.00005, 0.005, 0.0005, 0.005)),
    ("inclination_change", 5): PaperErrors("Eq. 25", (0.54, 0.0, 0.02, 0.0003, -0.16),
                                           (0.005, 0.00005, 0.005, 0.00005, 0.005)),
    ("landsat", 5): PaperErrors("Eq. 29", (0.28, 0.0, -0.002, -0.003, 1.2),
                                (0.005, 0.00005, 0.0005, 0.0005, 0.05)),
}
LANDSAT_RAAN_RANGE_DEG = (0.006, 0.010)  # docs/paper_notes.md: every reading gives +0.006 to +0.010 deg
ERRATA_HALF_AMPLITUDE = np.array([1.0, 1.4e-4, 0.0007, 0.0013, 0.6])  # orbit raising, 5 segments


@dataclass
class Flown:
    scenario: Scenario
    result: FlightResult
    errors: np.ndarray  # printed units, [a, e, i, Omega, omega]
    half_amplitude: np.ndarray  # printed units


def half_amplitude(scenario: Scenario, result: FlightResult) -> np.ndarray:
    """Short-period half-amplitude of each osculating error over one more orbit of the last law."""
    plant = TetherPlant(result.final, scenario.vehicle)
    period = 2.0 * math.pi * math.sqrt(result.final[0] ** 3 / MU)
    law = np.array(result.laws[-1].x_a)
    times = [0.0]
    errors = [element_errors(plant.elements, scenario.target)]
    for _ in range(SUB_STEPS):
        plant.fly_law(period / SUB_STEPS, law)
        times.append(plant.t_s)
        errors.append(element_errors(plant.elements, scenario.target))
    t = np.array(times)
    err = np.array(errors)
    out = np.empty(5)
    for k in range(5):
        detrended = err[:, k] - np.polyval(np.polyfit(t, err[:, k], 1), t)
        out[k] = 0.5 * (detrended.max() - detrended.min())
    return out * TO_PRINTED


def verdict(key: tuple[str, int], k: int, ours: float, h: float) -> str:
    """Which acceptance rule the error meets: 'band', '<=paper', 'errata' or 'FAIL'."""
    paper = PAPER[key]
    printed, r = paper.values[k], paper.half_digit[k]
    if key == ("landsat", 5) and k == 3:
        low, high = LANDSAT_RAAN_RANGE_DEG
        return "errata" if low - h <= ours <= high + h else "FAIL"
    if abs(ours - printed) <= 2.0 * h + r:
        return "band"
    return "<=paper" if abs(ours) <= abs(printed) + r else "FAIL"
