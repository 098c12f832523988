"""The terminal phase's acceptance from the coast fit's own covariance
(``navigation.orbit_fit.fitted_state_and_covariance``, ``navigation.estimation.mean_element_sigma``,
``navigation.terminal.acceptance_limits``).

Truth trajectories come from scipy's ``solve_ivp`` on a J2 acceleration (``test_orbit_fit``), one
revolution of fixes every 10 s with GPS-grade noise. Checked against a Monte Carlo of the same fit
over noisy copies: the fit's 1-sigma of the mean a, e and i is the spread of its errors; an
estimate 0.9 of the a goal away ends the phase (a fixed fraction of 0.8 of the goal would trim
again); a truth 1.02 of a goal away is accepted on no copy.
"""

import math

import numpy as np
import pytest
from edt_core.guidance.navigation.estimation import mean_element_sigma
from edt_core.guidance.navigation.orbit_fit import fitted_state_and_covariance
from edt_core.guidance.navigation.terminal import acceptance_limits
from edt_core.guidance.onboard_model import PlantModel
from edt_core.guidance.target import GOALS
from edt_core.physics.environment import Environment
from edt_core.physics.mean_elements import mean_elements
from edt_core.physics.navigation import Fix
from test_orbit_fit import MU, ORBITS, SIGMA, truth

ELEMENTS = ORBITS["landsat-like, e 1e-3, polar"]
TRIALS = 40


def power_limited() -> PlantModel:
    """The onboard model of ``test_orbit_fit`` on a 3 kW supply (the acceptance on the covariance
    is flown under a power limit)."""
    environment = Environment(gravity="j2", field="igrf", igrf_degree=3, plasma="corotating")
    return PlantModel.build(environment, 1000.0, 15.0, 5.0, 280.0, 3000.0)


@pytest.fixture(scope="module")
def monte_carlo() -> dict:
    """Over TRIALS noisy copies: the fitted mean a, e, i minus the truth's, the fit's 1-sigma and
    the acceptance limits of each copy's fit."""
    period = 2.0 * math.pi * math.sqrt(ELEMENTS[0] ** 3 / MU)
    times = np.arange(0.0, period, 10.0)
    states = truth(ELEMENTS, times)
    m = power_limited()
    t_s = float(times[-1])
    true_mean = mean_elements(states[-1], t_s, m.params, m.env)
    rng = np.random.default_rng(3)
    errors, sigmas, limits = [], [], []
    for _ in range(TRIALS):
        noisy = states + rng.standard_normal(states.shape) * SIGMA
        fixes = [Fix(float(t), s) for t, s in zip(times, noisy, strict=True)]
        fit, covariance = fitted_state_and_covariance(fixes, t_s, m.params, m.env)
        errors.append(mean_elements(fit, t_s, m.params, m.env)[:3] - true_mean[:3])
        sigmas.append(mean_element_sigma(fit, t_s, covariance, m)[:3])
        limits.append(acceptance_limits(GOALS, fit, t_s, covariance, m)[:3])
    return {"errors": np.array(errors), "sigmas": np.array(sigmas), "limits": np.array(limits)}


def test_the_fit_sigma_is_the_spread_of_its_errors(monte_carlo: dict) -> None:
    """The fit's 1-sigma of the mean a, e, i matches the Monte Carlo spread of the fitted mean's
    errors (40 copies: the spread is known to about 11 %, so within 35 %)."""
    sigmas = monte_carlo["sigmas"]
    spread = monte_carlo["errors"].std(axis=0, ddof=1)
    ratio = np.median(sigmas, axis=0) / spread
    assert np.all((ratio > 0.65) & (ratio < 1.35)), (ratio, spread)


def test_an_estimate_inside_its_goal_by_its_sigmas_ends_the_phase(monte_carlo: dict) -> None:
    """The fit's a sigma is far below the a goal: every copy accepts an estimate 0.9 of the goal
    away (a fixed 0.8 of the goal would trim once more), and each limit is below its goal by at
    least twice the Monte Carlo spread or at 0.8 of it."""
    goals = np.asarray(GOALS[:3])
    limits = monte_carlo["limits"]
    spread = monte_carlo["errors"].std(axis=0, ddof=1)
    assert np.all(limits[:, 0] >= 0.9 * goals[0]), limits[:, 0].min() / goals[0]
    assert np.all(limits <= np.maximum(0.8 * goals, goals - 2.0 * spread)), (limits.max(axis=0) / goals,
                                                                            spread / goals)


def test_a_truth_outside_its_goal_is_never_accepted(monte_carlo: dict) -> None:
    """Truths 1.02 of each goal (a, e, i) from their target, on either side: no copy's estimate
    is within its acceptance limit (no silent miss)."""
    goals = np.asarray(GOALS[:3])
    for side in (1.0, -1.0):
        estimated = side * 1.02 * goals + monte_carlo["errors"]
        assert not np.any(np.abs(estimated) <= monte_carlo["limits"]), side


def test_without_a_covariance_or_with_a_wide_one_the_fixed_fraction_is_kept() -> None:
    """No covariance, or one whose sigma exceeds every goal: the limits are 0.8 of each goal."""
    environment = Environment(gravity="j2", field="igrf", igrf_degree=3, plasma="corotating")
    unlimited = PlantModel.build(environment, 1000.0, 15.0, 5.0, 280.0, math.inf)
    state = truth(ELEMENTS, np.array([0.0, 1.0]))[0]
    for case, covariance in (("none", None), ("1 km, 1 m/s", np.diag([1.0] * 3 + [1e-6] * 3))):
        limits = acceptance_limits(GOALS, state, 0.0, covariance, unlimited)
        assert np.array_equal(limits, 0.8 * np.asarray(GOALS)), case
