"""In-flight calibration of the onboard model's control authority, from the main segments flown.

Why. The law's coefficients come from the averaged matrix (Eq. 14) of the *onboard* field model.
Where that model is wrong (IGRF degree 3 on board, the truth's degree 13; a tether whose length
or resistance is off) every row of the matrix is off by a few per cent, and the plan is too: on
Landsat the degree-3 model's first plan asked 1,180 h for a transfer the truth flies in 1,062 h,
its law shaped for the wrong authority flew the main segments 4 % slower than the truth's own,
and the trims then took 62 h instead of 13 h to remove what the main segments missed.

What. After each main segment the change of the mean elements that the segment actually made
(estimated by the guidance, under that segment's law at both ends) is compared with what its plan
predicted: the law was solved so that it completes ``delta`` in ``tof_s`` at a constant averaged
rate, so a segment of ``duration_s`` was to make ``delta * duration_s / tof_s``. For the rows whose
secular change is the tether's alone (a; Omega after the vehicle's own J2 drift is taken off) the
ratio of the summed actual to the summed predicted change over the main segments so far is that
row's gain, and the next main segments scale the matrix's row by it
(``PlantModel.authority_gains``, ``aware.solve.solve_aware``). The e-vector and i rows keep gain 1:
their change per segment is small against the J2 rotation and the estimate's noise (i's measured
gain scatters widely between segments). The schedule (``aware.schedule``) does not
measure the last main segment (solved for a fixed duration, it makes less than it was solved for
even on a matched model) and plans the trims, shot on the model's own dynamics, without the gains.

It is off by default (``AwareOptions`` and
``navigation.terminal.TerminalOptions.calibrate_authority``): a trade-study option until the trims,
shot on the uncalibrated model, are calibrated too (the campaign figures: docs/realistic.md).

A row is calibrated only when its predicted change is well above what the estimate can resolve
(``MIN_CHANGE``), and the gain is kept in [``GAIN_RANGE``]. Units: km, rad, s.
"""

import math

import numpy as np

from edt_core.guidance.aware.drift import own_drift
from edt_core.guidance.aware.plan import AwarePlan
from edt_core.guidance.element_order import PAPER_TO_ELEMENT
from edt_core.guidance.onboard_model import PlantModel
from edt_core.physics.elements import wrap_pi

CALIBRATED_ROWS: tuple[int, ...] = (0, 4)
"""Paper-ordered rows of Delta calibrated: a and Omega."""
MIN_CHANGE: dict[int, float] = {0: 1.0, 4: 2.0e-5}
"""Least summed predicted change of a row for its gain to be measured [km, rad]."""
GAIN_RANGE: tuple[float, float] = (0.5, 2.0)
"""Bounds of a measured gain [-]."""


class AuthorityCalibration:
    """The summed predicted and actual tether changes of the main segments flown, per row."""

    def __init__(self) -> None:
        self.predicted = np.zeros(5)
        self.actual = np.zeros(5)

    def observe(self, flown: AwarePlan, start_mean: np.ndarray, end_mean: np.ndarray,
                model: PlantModel) -> None:
        """Add main segment ``flown``, planned with this calibration's gains as they are now,
        whose mean elements [a, e, i, Omega, omega] under its own law were ``start_mean`` at its
        start and ``end_mean`` at its end (both under the same law, so that its short-period
        response, up to 1 km in a, is not taken for a change); ``model`` gives the vehicle's own
        J2 drift. The prediction is summed as the uncalibrated model's (the plan's over the gain
        it was made with), so that the gains stay the measured over the modelled authority."""
        if flown.kind != "main" or not flown.tof_s > 0.0:
            return
        start = np.asarray(start_mean, dtype=float)
        end = np.asarray(end_mean, dtype=float)
        share = flown.duration_s / flown.tof_s
        planned_with = self.gains
        raan_drift, _ = own_drift(start, end, flown.duration_s, model)
        for row in CALIBRATED_ROWS:
            k = PAPER_TO_ELEMENT[row]
            change = end[k] - start[k]
            if row == 4:
                change = wrap_pi(change - raan_drift)
            self.predicted[row] += share * float(flown.delta[row]) / planned_with[row]
            self.actual[row] += change

    @property
    def gains(self) -> tuple[float, ...]:
        """Per paper-ordered row: summed actual over summed predicted change (1 where unmeasured)."""
        out = [1.0] * 5
        for row in CALIBRATED_ROWS:
            predicted = self.predicted[row]
            if abs(predicted) >= MIN_CHANGE[row] and math.isfinite(self.actual[row]):
                out[row] = float(min(max(self.actual[row] / predicted, GAIN_RANGE[0]), GAIN_RANGE[1]))
        return tuple(out)
