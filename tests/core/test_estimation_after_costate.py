"""The powered estimate after a costate law's segment (``navigation.estimation.estimate_state``).

The costate law's bang-bang raises a at its full rate all through the revolution of fixes the
estimate is fitted to; the window's average lags the mean now by half the window's raise. Under a
power limit the fit takes the secular change as a straight line and gives the mean at the end.

The truth is scipy's ``solve_ivp`` on J2 plus a constant along-track acceleration f written out
here (not the plant's integrator or the tether); its a-rate is Gauss's closed form for a circular
orbit, da/dt = 2 f sqrt(a^3 / mu), and the golden value is the truth's own current-off mean
elements at the end (``mean_elements`` of the true state, the quantity the planner steers).
"""

import math

import numpy as np
import pytest
from edt_core.guidance.costate.planner import CostatePlan
from edt_core.guidance.navigation.estimation import estimate_state
from edt_core.guidance.onboard_model import PlantModel
from edt_core.physics.elements import elements_to_cartesian
from edt_core.physics.environment import Environment
from edt_core.physics.mean_elements import mean_elements
from edt_core.physics.navigation import Fix
from scipy.integrate import solve_ivp
from support.constants import J2, MU, R_J2_KM

ACCEL_KM_S2 = 1.1e-7
"""Along-track acceleration: a raise of about 0.8 km/h, the 3 kW SSO raise's [km/s^2]."""
FIX_PERIOD_S = 10.0
START = np.array([7128.0, 0.001, math.radians(97.9), 0.2, math.radians(90.0), 0.0])


def model(power_limit_w: float) -> PlantModel:
    environment = Environment(gravity="j2", field="igrf", igrf_degree=3, plasma="corotating")
    return PlantModel.build(environment, 1000.0, 15.0, 5.0, 280.0, power_limit_w)


def thrusting_j2(_t: float, y: np.ndarray) -> np.ndarray:
    r, v = y[:3], y[3:]
    rn = np.linalg.norm(r)
    zz = (r[2] / rn) ** 2
    k = -1.5 * J2 * MU * R_J2_KM**2 / rn**5
    gravity = -MU * r / rn**3 + k * r * np.array([1.0 - 5.0 * zz, 1.0 - 5.0 * zz, 3.0 - 5.0 * zz])
    return np.concatenate([v, gravity + ACCEL_KM_S2 * v / np.linalg.norm(v)])


@pytest.fixture(scope="module")
def powered_revolution():
    """(fix times, true states) over 1.2 revolutions of the along-track acceleration."""
    period = 2.0 * math.pi * math.sqrt(START[0] ** 3 / MU)
    times = np.arange(0.0, 1.2 * period, FIX_PERIOD_S)
    r, v = elements_to_cartesian(START, MU)
    sol = solve_ivp(thrusting_j2, (times[0], times[-1]), np.concatenate([r, v]), method="DOP853",
                    t_eval=times, rtol=1e-12, atol=1e-12)
    return times, sol.y.T, period


def a_error_km(powered_revolution, power_limit_w: float) -> tuple[float, float]:
    """(estimated minus true mean a at the end [km], half the closed form's raise over a period)."""
    times, states, period = powered_revolution
    onboard = model(power_limit_w)
    fixes = [Fix(float(t), s) for t, s in zip(times, states, strict=True)]
    t_end = float(times[-1])
    previous = CostatePlan(0, np.zeros(5), math.inf, False, 100.0 * period, 2.0 * period, 2, START[:5])
    estimated = estimate_state(fixes, t_end, states[-1], onboard, previous)
    mean_est = mean_elements(estimated, t_end, onboard.params, onboard.env)
    mean_true = mean_elements(states[-1], t_end, onboard.params, onboard.env)
    a_rate = 2.0 * ACCEL_KM_S2 * math.sqrt(START[0] ** 3 / MU)
    return float(mean_est[0] - mean_true[0]), 0.5 * a_rate * period


def test_power_limited_costate_estimate_is_the_mean_now(powered_revolution):
    """Under a power limit the estimate's a is the true mean a at the end, within a fifth of the
    half-window lag an average would have (here about 0.6 km): what is left is the fit's leak of
    J2's short-period term in a (some 9 km on this polar orbit) into the straight line."""
    error, lag = a_error_km(powered_revolution, 3000.0)
    assert abs(error) < 0.2 * lag


def test_costate_estimate_without_power_limit_is_the_window_average(powered_revolution):
    """Without a power limit the fit keeps the window's average, which lags by half its raise."""
    error, lag = a_error_km(powered_revolution, math.inf)
    assert error == pytest.approx(-lag, rel=0.15)
