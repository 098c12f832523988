"""The terminal phase's acceptance from the coast fit's own covariance
(``navigation.orbit_fit.fitted_state_and_covariance``, ``navigation.estimation.mean_element_sigma``,
``navigation.terminal.acceptance_limits``).

Truth trajectories come from scipy's ``solve_ivp`` on a J2 acceleration (``test_orbit_fit``), the
fixes carry GPS-grade noise. Checked against a Monte Carlo of the same fit: the fit's 1-sigma of the
mean a, e and i is the spread of its errors over noisy copies; and the acceptance ends the phase for
an estimate 0.9 of the a goal away (a fixed fraction of 0.8 does not), while a truth 1.03 of the
goal away is accepted on no noisy copy.
"""

import math

import numpy as np
from edt_core.guidance.navigation.orbit_fit import fitted_state_and_covariance
from edt_core.guidance.navigation.estimation import mean_element_sigma
from edt_core.guidance.navigation.terminal import acceptance_limits
from edt_core.guidance.target import GOALS
from edt_core.physics.mean_elements import mean_elements
from edt_core.physics.navigation import Fix
from test_orbit_fit import MU, ORBITS, SIGMA, model, truth

ELEMENTS = ORBITS["landsat-like, e 1e-3, polar"]
TRIALS = 60


def one_revolution() -> tuple[np.ndarray, np.ndarray]:
    period = 2.0 * math.pi * math.sqrt(ELEMENTS[0] ** 3 / MU)
    times = np.arange(0.0, period, 10.0)
    return times, truth(ELEMENTS, times)


def fits(seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(the fitted mean a, e, i minus the truth's over TRIALS noisy copies, the fit's 1-sigma of
    each copy, the true mean elements, t_s)."""
    times, states = one_revolution()
    m = model("j2")
    t_s = float(times[-1])
    true_mean = mean_elements(states[-1], t_s, m.params, m.env)
    rng = np.random.default_rng(seed)
    errors, sigmas = [], []
    for _ in range(TRIALS):
        noisy = states + rng.standard_normal(states.shape) * SIGMA
        fit, covariance = fitted_state_and_covariance([Fix(float(t), s) for t, s in zip(times, noisy, strict=True)],
                                                      t_s, m.params, m.env)
        errors.append(mean_elements(fit, t_s, m.params, m.env)[:3] - true_mean[:3])
        sigmas.append(mean_element_sigma(fit, t_s, covariance, m)[:3])
    return np.array(errors), np.array(sigmas), true_mean, t_s


def test_the_fit_sigma_is_the_spread_of_its_errors() -> None:
    """The fit's 1-sigma of the mean a, e, i matches the Monte Carlo spread of the fitted mean's
    errors (60 copies: the spread itself is known to about 9 %, so within 30 %)."""
    errors, sigmas, _mean, _t = fits(3)
    spread = errors.std(axis=0, ddof=1)
    ratio = np.median(sigmas, axis=0) / spread
    assert np.all((ratio > 0.7) & (ratio < 1.3)), (ratio, spread)


def test_an_estimate_inside_its_goal_by_three_sigma_ends_the_phase() -> None:
    """The fit's a sigma is far below the goal, so an estimate 0.9 of the a goal away is
    accepted (its limit above 0.9 of the goal), which ``ACCEPTANCE`` alone would trim again; the
    limits stay below each goal by at least the Monte Carlo spread."""
    times, states = one_revolution()
    m = model("j2")
    t_s = float(times[-1])
    noisy = states + np.random.default_rng(4).standard_normal(states.shape) * SIGMA
    fit, covariance = fitted_state_and_covariance([Fix(float(t), s) for t, s in zip(times, noisy, strict=True)],
                                                  t_s, m.params, m.env)
    limits = acceptance_limits(GOALS, fit, t_s, covariance, m)
    errors, _sigmas, _mean, _t = fits(5)
    spread = errors.std(axis=0, ddof=1)
    goals = np.asarray(GOALS)
    assert limits[0] > 0.9 * goals[0], limits[0] / goals[0]
    assert np.all(limits[:3] < goals[:3] - spread), (limits[:3] / goals[:3], spread / goals[:3])


def test_a_truth_outside_its_goal_is_never_accepted() -> None:
    """The truth's mean a 1.03 of the goal above the target: over 60 noisy copies no estimate is
    within its acceptance limit (the acceptance would end the phase on a silent miss)."""
    errors, sigmas, true_mean, t_s = fits(6)
    m = model("j2")
    times, states = one_revolution()
    goal_a = GOALS[0]
    target_a = true_mean[0] - 1.03 * goal_a
    accepted = 0
    for error, sigma in zip(errors, sigmas, strict=True):
        estimated_error = true_mean[0] + error[0] - target_a
        accepted += int(abs(estimated_error) <= goal_a - 3.0 * sigma[0])
    assert accepted == 0
