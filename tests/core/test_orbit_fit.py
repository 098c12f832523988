"""The batch orbit fit over a coast (``edt_core.guidance.navigation.orbit_fit``).

Truth trajectories come from scipy's ``solve_ivp`` on a J2 acceleration written out here (not the
plant's integrator). Checked: noise-free fixes give back the truth's state; the noise of the fit
falls as 1/sqrt(N) over the same arc, without bias; at GPS grade it is far below one fix's
noise and below the per-fix average of ``estimation.window_mean``.
"""

import math

import numpy as np
import pytest
from edt_core.guidance.navigation.estimation import window_mean
from edt_core.guidance.navigation.orbit_fit import fitted_state
from edt_core.guidance.onboard_model import PlantModel
from edt_core.physics.elements import cartesian_to_elements, elements_to_cartesian
from edt_core.physics.environment import Environment
from edt_core.physics.navigation import Fix
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp
from support.constants import MU

J2 = 1.08262668e-3
R_E = 6378.137
SIGMA = np.array([10.0e-3] * 3 + [0.05e-3] * 3)  # GPS grade [km, km/s]
DEG = math.radians
ORBITS = {  # [a km, e, i, Omega, omega, nu] rad
    "landsat-like, e 1e-3, polar": np.array([7081.0, 0.0009, DEG(98.1), 1.4, DEG(34.0), 0.3]),
    "orbit raising, e 0.02, 30 deg": np.array([6878.0, 0.02, DEG(30.0), 0.0, DEG(30.0), 2.0]),
    "circular, equatorial-ish": np.array([7000.0, 1.0e-5, DEG(0.5), 0.2, 0.0, 0.0]),
}


def model(gravity: str) -> PlantModel:
    environment = Environment(gravity=gravity, field="igrf", igrf_degree=3, plasma="corotating")
    return PlantModel.build(environment, 1000.0, 15.0, 5.0, 280.0, math.inf)


def j2_rhs(_t: float, y: np.ndarray) -> np.ndarray:
    r = y[:3]
    rn = np.linalg.norm(r)
    zz = (r[2] / rn) ** 2
    k = -1.5 * J2 * MU * R_E**2 / rn**5
    a = -MU * r / rn**3 + k * r * np.array([1.0 - 5.0 * zz, 1.0 - 5.0 * zz, 3.0 - 5.0 * zz])
    return np.concatenate([y[3:], a])


def truth(elements: np.ndarray, times: np.ndarray) -> np.ndarray:
    r, v = elements_to_cartesian(elements, MU)
    sol = solve_ivp(j2_rhs, (times[0], times[-1]), np.concatenate([r, v]), method="DOP853", t_eval=times,
                    rtol=1e-13, atol=1e-13)
    return sol.y.T


def revolution(elements: np.ndarray, fixes: int) -> np.ndarray:
    period = 2.0 * math.pi * math.sqrt(elements[0] ** 3 / MU)
    return np.linspace(0.0, period, fixes)


@pytest.mark.parametrize("case", list(ORBITS))
def test_noise_free_fixes_give_the_truth(case: str) -> None:
    times = revolution(ORBITS[case], 120)
    states = truth(ORBITS[case], times)
    fixes = [Fix(float(t), s) for t, s in zip(times, states, strict=True)]
    m = model("j2")
    assert_allclose(fitted_state(fixes, float(times[-1]), m.params, m.env), states[-1], rtol=0,
                    atol=2e-7, err_msg=case)


def fit_errors(elements: np.ndarray, n: int, trials: int, seed: int) -> np.ndarray:
    """Fitted minus true final state over ``trials`` noisy copies of one revolution of ``n`` fixes."""
    times = revolution(elements, n)
    states = truth(elements, times)
    m = model("j2")
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(trials):
        noisy = states + rng.standard_normal(states.shape) * SIGMA
        fixes = [Fix(float(t), s) for t, s in zip(times, noisy, strict=True)]
        out.append(fitted_state(fixes, float(times[-1]), m.params, m.env) - states[-1])
    return np.array(out)


def test_the_fit_noise_falls_as_one_over_sqrt_n_without_bias() -> None:
    """Same revolution, 9 times the fixes: every state component's spread falls 3 times (the
    linear least-squares closed form: covariance proportional to 1/N at a fixed arc)."""
    elements = ORBITS["landsat-like, e 1e-3, polar"]
    trials = 120
    few, many = (fit_errors(elements, n, trials, seed) for n, seed in ((40, 1), (360, 2)))
    ratio = few.std(axis=0, ddof=1) / many.std(axis=0, ddof=1)
    assert_allclose(ratio, 3.0, rtol=0.3)
    for errors in (few, many):
        assert np.all(np.abs(errors.mean(axis=0)) < 4.0 * errors.std(axis=0, ddof=1) / math.sqrt(trials))


def test_at_gps_grade_the_fit_beats_the_per_fix_average() -> None:
    """One revolution, a fix each 10 s: the fitted e-vector is several times nearer the truth than
    ``window_mean``'s average of each fix's elements (set by the fixes' velocity noise), though
    the fit also estimates a position bias, which shares part of the e-vector's information."""
    elements = ORBITS["landsat-like, e 1e-3, polar"]
    period = 2.0 * math.pi * math.sqrt(elements[0] ** 3 / MU)
    times = np.arange(0.0, period, 10.0)
    states = truth(elements, times)
    m = model("j2")
    rng = np.random.default_rng(5)
    fit_e, avg_e = [], []
    for _ in range(6):
        noisy = states + rng.standard_normal(states.shape) * SIGMA
        fixes = [Fix(float(t), s) for t, s in zip(times, noisy, strict=True)]
        t_end = float(times[-1])
        # the e-vector of the fitted final state against the true final state's (osculating, at once)
        true_el = cartesian_to_elements(states[-1][:3], states[-1][3:], MU)
        fit = fitted_state(fixes, t_end, m.params, m.env)
        fit_el = cartesian_to_elements(fit[:3], fit[3:], MU)
        fit_e.append(abs(fit_el[1] * np.exp(1j * fit_el[4]) - true_el[1] * np.exp(1j * true_el[4])))
        raan_rate, argp_rate, _ = m.j2_rates(elements[0], elements[1], elements[2])
        mean_now = window_mean(fixes, t_end, MU, period, raan_rate, argp_rate)
        mean_truth = window_mean([Fix(f.t_s, s) for f, s in zip(fixes, states, strict=True)], t_end, MU,
                                 period, raan_rate, argp_rate)
        avg_e.append(abs(mean_now[1] * np.exp(1j * mean_now[4]) - mean_truth[1] * np.exp(1j * mean_truth[4])))
    one_fix_e = 2.0 * SIGMA[3] / math.sqrt(MU / elements[0])  # a velocity error dv moves e by ~2 dv / v
    assert max(fit_e) < 0.02 * one_fix_e, (fit_e, one_fix_e)
    assert np.median(fit_e) < np.median(avg_e) / 3.0, (fit_e, avg_e)


@pytest.mark.parametrize("bias_m", [0.0, 50.0, 120.0, 200.0])
def test_a_constant_position_bias_is_fitted_out(bias_m: float) -> None:
    """Fixes biased by ``bias_m`` on every position axis (the sensor's ``position_bias_m``): the
    fitted state is the truth's to the noise, where the bias alone would move e by about
    |b| / a (2.9e-5 at 200 m): its e-vector error stays below 1e-6 and its position error below
    the fixes' noise."""
    elements = ORBITS["landsat-like, e 1e-3, polar"]
    period = 2.0 * math.pi * math.sqrt(elements[0] ** 3 / MU)
    times = np.arange(0.0, period, 10.0)
    states = truth(elements, times)
    m = model("j2")
    rng = np.random.default_rng(int(bias_m) + 11)
    bias = np.array([bias_m * 1e-3] * 3 + [0.0] * 3)
    noisy = states + bias + rng.standard_normal(states.shape) * SIGMA
    fixes = [Fix(float(t), s) for t, s in zip(times, noisy, strict=True)]
    fit = fitted_state(fixes, float(times[-1]), m.params, m.env)
    true_el = cartesian_to_elements(states[-1][:3], states[-1][3:], MU)
    fit_el = cartesian_to_elements(fit[:3], fit[3:], MU)
    e_error = abs(fit_el[1] * np.exp(1j * fit_el[4]) - true_el[1] * np.exp(1j * true_el[4]))
    case = f"bias {bias_m:g} m"
    assert e_error < 1e-6, (case, e_error)
    assert np.linalg.norm(fit[:3] - states[-1][:3]) < SIGMA[0], case
    assert abs(fit_el[0] - true_el[0]) < SIGMA[0], case


@pytest.mark.parametrize("case, times, t_s", [
    ("too few fixes", [0.0, 10.0, 20.0], 20.0),
    ("times not rising", [0.0, 10.0, 10.0, 30.0, 40.0, 50.0, 60.0, 70.0], 70.0),
    ("t_s before the last fix", [10.0 * k for k in range(10)], 50.0),
])
def test_bad_fixes_are_refused(case: str, times: list[float], t_s: float) -> None:
    m = model("j2")
    state = truth(ORBITS["circular, equatorial-ish"], np.array([0.0, 1.0]))[0]
    with pytest.raises(ValueError, match="fixes"):
        fitted_state([Fix(t, state) for t in times], t_s, m.params, m.env)
