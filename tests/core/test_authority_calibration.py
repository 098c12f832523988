"""The in-flight calibration of the control authority (``edt_core/guidance/aware/authority_calibration.py``).

Truths used here, outside the code under test:
- a main segment whose mean elements moved by g times what its plan predicted (the law completes
  ``delta`` in ``tof_s`` at a constant averaged rate, so ``delta * duration_s / tof_s``) measures
  gain g; a later segment planned with gain g and flown on the same truth measures g again;
- Omega's own J2 drift, first order and in closed form (-3/2 n J2 (R / p)^2 cos i, a, e and i
  held), is not the tether's;
- the averaged rates are proportional to the tether length (f = (L / m) I e_r x B, the current at
  the same limit): an onboard model whose tether is 10 % short finds the truth's authority in a
  to be 1 / 0.9 of its own.
"""

import copy
import math

import numpy as np
import pytest
from edt_core.guidance.aware.authority_calibration import GAIN_RANGE, AuthorityCalibration
from edt_core.guidance.aware.options import AwareOptions
from edt_core.guidance.aware.plan import AwarePlan
from edt_core.guidance.navigation.terminal import TerminalOptions
from edt_core.physics.constants import MU_EARTH_KM3_S2
from edt_core.physics.gravity import J2_EARTH, R_EARTH_J2_KM
from edt_tools.flight.engine import fly
from edt_tools.inputs.scenario import scenario_from_dict
from numpy.testing import assert_allclose

TRUTH = {
    "name": "authority_case",
    "vehicle": {"mass_kg": 1000, "tether_length_km": 15, "current_limit_A": 5, "tether_resistance_ohm": 280},
    "initial": {"a_km": 6878.0, "e": 0.02, "i_deg": 30, "raan_deg": 0, "argp_deg": 30, "nu_deg": 0},
    "target": {"a_km": 6898.0},  # 20 km above the initial osculating a, e and i as they are
    "environment": {"gravity": "j2", "field": "igrf", "igrf_degree": 13,
                    "epoch_utc": "2003-01-01T00:00:00Z", "plasma": "corotating"},
    "guidance": {"segments": 2, "mode": "precise", "free": ["argp", "raan"]},
}
START = np.array([6878.0, 0.02, math.radians(30.0), 0.3, 0.5])
DURATION_S = 86400.0
TOF_S = 4.0 * DURATION_S


def scenario(gravity: str = "j2", onboard: dict | None = None):
    data = copy.deepcopy(TRUTH)
    data["environment"]["gravity"] = gravity
    if onboard is not None:
        data["onboard"] = onboard
    return scenario_from_dict(data)


def plan(delta: list[float]) -> AwarePlan:
    return AwarePlan("main", 0, np.zeros(5), TOF_S, DURATION_S, 15, np.asarray(delta, dtype=float),
                     "current")


def raan_j2_drift_rad(start: np.ndarray, end: np.ndarray, dt_s: float) -> float:
    """First-order J2 drift of Omega at the segment's middle a (e and i held) [rad]."""
    a, e, i = 0.5 * (start[0] + end[0]), start[1], start[2]
    n = math.sqrt(MU_EARTH_KM3_S2 / a**3)
    return -1.5 * n * J2_EARTH * (R_EARTH_J2_KM / (a * (1.0 - e * e))) ** 2 * math.cos(i) * dt_s


CASES = {
    # name: (paper-ordered delta [a, e, omega, i, Omega], actual over predicted in a and Omega,
    #        the gains expected)
    "a 8 % stronger": ([20.0, 0.0, 0.0, 0.0, 0.0], (1.08, 1.0), (1.08, 1.0, 1.0, 1.0, 1.0)),
    "a and Omega weaker": ([20.0, 0.0, 0.0, -1e-3, -0.02], (0.93, 0.95), (0.93, 1.0, 1.0, 1.0, 0.95)),
    "Omega too small to measure": ([20.0, 0.0, 0.0, 0.0, 1e-5], (1.1, 3.0), (1.1, 1.0, 1.0, 1.0, 1.0)),
    "a beyond the range": ([20.0, 0.0, 0.0, 0.0, 0.0], (5.0, 1.0), (GAIN_RANGE[1], 1.0, 1.0, 1.0, 1.0)),
    "nothing asked": ([0.0, 0.0, 0.0, 0.0, 0.0], (1.0, 1.0), (1.0, 1.0, 1.0, 1.0, 1.0)),
}


def segment_end(delta: list[float], ratios: tuple[float, float], j2_on: bool) -> np.ndarray:
    """The mean elements after a segment that made ``ratios`` times the (uncalibrated) prediction
    ``delta * duration / tof`` in a and Omega, plus Omega's own J2 drift."""
    share = DURATION_S / TOF_S
    end = START.copy()
    end[0] += ratios[0] * share * delta[0]
    end[3] += ratios[1] * share * delta[4]
    if j2_on:
        end[3] += raan_j2_drift_rad(START, end, DURATION_S)
    return end


@pytest.mark.parametrize("gravity", ["point", "j2"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_gain_is_the_measured_over_the_predicted_change(case: str, gravity: str) -> None:
    delta, ratios, expected = CASES[case]
    model = scenario(gravity).onboard.model
    cal = AuthorityCalibration()
    cal.observe(plan(delta), START, segment_end(delta, ratios, model.j2_on), model)
    assert_allclose(cal.gains, expected, rtol=1e-4, atol=0, err_msg=f"{case}, {gravity}")


def test_a_segment_planned_with_the_gain_measures_it_again() -> None:
    """Planned on gains g, a plan's delta is the calibrated model's: the truth (g times the
    uncalibrated model) makes exactly what it predicted, and the gain stays g."""
    delta, ratios = [20.0, 0.0, 0.0, -1e-3, -0.02], (1.07, 0.96)
    model = scenario().onboard.model
    cal = AuthorityCalibration()
    cal.observe(plan(delta), START, segment_end(delta, ratios, True), model)
    # the second segment, planned with those gains, is flown by the same truth: the uncalibrated
    # model would have predicted 1 / g of what the calibrated one did
    cal.observe(plan(delta), START, segment_end(delta, (1.0, 1.0), True), model)
    assert_allclose(np.array(cal.gains)[[0, 4]], ratios, rtol=1e-4, atol=0)


NAVIGATION = {"position_sigma_m": 10, "velocity_sigma_m_s": 0.05, "period_s": 10, "seed": 1}


@pytest.fixture(scope="module")
def short_tether_flights():
    """The truth's 15 km tether flown by a flight software that believes 13.5 km: calibrated
    (asked for, without and with navigation and its terminal phase) and not (the default)."""
    short = scenario(onboard={"tether_length_km": 13.5})
    navigated = scenario_from_dict({**copy.deepcopy(TRUTH), "onboard": {"tether_length_km": 13.5},
                                    "navigation": NAVIGATION})
    return {"calibrated": fly(short, control_period_s=10.0,
                              aware_options=AwareOptions(free=short.free, calibrate_authority=True)),
            "default": fly(short, control_period_s=10.0),
            "navigated": fly(navigated, control_period_s=10.0,
                             terminal=TerminalOptions(calibrate_authority=True)),
            "navigated default": fly(navigated, control_period_s=10.0)}


@pytest.mark.parametrize("flight", ["calibrated", "navigated"])
def test_a_short_onboard_tether_measures_the_truths_authority(short_tether_flights, flight: str) -> None:
    """1 / 0.9 to 2 %: on the matched model the same measure gives 1.009 (the first main
    segment makes 0.9 % more than its averaged prediction)."""
    gains = short_tether_flights[flight].authority_gains
    assert_allclose(gains[0], 15.0 / 13.5, rtol=0.02, err_msg=flight)
    assert gains[1:] == [1.0, 1.0, 1.0, 1.0], flight  # e, omega and i not calibrated; Omega free


@pytest.mark.parametrize("flight", ["default", "navigated default"])
def test_by_default_the_model_is_flown_as_it_is(short_tether_flights, flight: str) -> None:
    assert short_tether_flights[flight].authority_gains == [1.0] * 5, flight


def test_the_navigated_flight_lands_on_the_truth(short_tether_flights) -> None:
    """With the closed-loop terminal phase the wrong tether is flown to the goal (0.01 km) on the
    truth's mean elements."""
    result = short_tether_flights["navigated"]
    assert not result.stopped
    assert abs(result.mean_errors[0]) < 0.01, result.mean_errors
