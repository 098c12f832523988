"""Sampled (zero-order-hold) current: Eq. 11 at the predicted mid-period, clipped to the limit.

Truth for the mid-period anomaly: the two-body problem integrated with scipy's solve_ivp (DOP853,
rtol 1e-13) for dt / 2 from the state, and the true anomaly read from the propagated state with
the eccentricity vector; for a circular orbit the closed form nu + n dt / 2.
"""

import math

import numpy as np
import pytest
from edt_guidance.core.current_law import (
    law_current_grid_a,
    max_abs_current_a,
    sampled_current_a,
    true_anomaly_after,
)
from edt_sim.core.elements import elements_to_cartesian, wrap_pi
from edt_tools.flight import fly
from edt_tools.scenario import load_scenario
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

MU = 398600.4418
DEG = math.pi / 180.0
X_LAW = np.array([1.65, -0.04, -0.02, -3.31, 0.7])


def _two_body(_t: float, y: np.ndarray) -> np.ndarray:
    r = y[:3]
    return np.concatenate([y[3:], -MU * r / np.linalg.norm(r) ** 3])


def _true_anomaly_by_integration(elements: np.ndarray, dt_s: float) -> float:
    r0, v0 = elements_to_cartesian(elements, MU)
    sol = solve_ivp(_two_body, (0.0, dt_s), np.concatenate([r0, v0]), method="DOP853",
                    rtol=1e-13, atol=1e-12)
    r, v = sol.y[:3, -1], sol.y[3:, -1]
    h = np.cross(r, v)
    e_vec = np.cross(v, h) / MU - r / np.linalg.norm(r)
    e_hat = e_vec / np.linalg.norm(e_vec)
    return math.atan2(np.dot(np.cross(e_hat, r), h / np.linalg.norm(h)), np.dot(e_hat, r))


def _eq11(x: np.ndarray, nu: float, argp: float) -> float:
    u = nu + argp
    return (x[0] + x[1] * math.cos(nu) + x[2] * math.sin(nu) + x[3] * math.cos(2 * u)
            + x[4] * math.sin(2 * u))


KEPLER_CASES = [(6878.0, 0.02, 30.0, 0.0), (6878.0, 0.02, 30.0, 170.0),
                (6961.0, 0.001, 4.7, 359.0), (7000.0, 0.1, 200.0, 90.0),
                (7500.0, 0.3, 300.0, 181.0)]


@pytest.mark.parametrize("dt_s", [1.0, 10.0, 60.0, 600.0, 5000.0])
@pytest.mark.parametrize("case", KEPLER_CASES, ids=str)
def test_mid_period_anomaly_and_current(case: tuple[float, ...], dt_s: float) -> None:
    a, e, argp_deg, nu_deg = case
    elements = np.array([a, e, 0.5, 1.0, argp_deg * DEG, nu_deg * DEG])
    nu_mid = _true_anomaly_by_integration(elements, dt_s / 2.0)
    case_id = f"{case} dt={dt_s}"
    got_nu = true_anomaly_after(e, elements[5], dt_s / 2.0, a)
    assert abs(wrap_pi(got_nu - nu_mid)) < 1e-9, f"{case_id}: {got_nu} vs {nu_mid}"
    clipped, law = sampled_current_a(X_LAW, elements, dt_s, 100.0)
    assert_allclose(law, _eq11(X_LAW, nu_mid, elements[4]), rtol=0, atol=1e-8, err_msg=case_id)
    assert clipped == law, case_id


@pytest.mark.parametrize("dt_s", [1.0, 10.0, 600.0])
@pytest.mark.parametrize("u0_deg", [0.0, 123.0, 359.9])
def test_circular_orbit_closed_form(dt_s: float, u0_deg: float) -> None:
    """e = 0: nu is the argument of latitude (omega = 0) and advances at n exactly."""
    a = 6878.0
    elements = np.array([a, 0.0, 0.5, 1.0, 0.0, u0_deg * DEG])
    u_mid = u0_deg * DEG + math.sqrt(MU / a**3) * dt_s / 2.0
    _, law = sampled_current_a(X_LAW, elements, dt_s, 100.0)
    assert_allclose(law, _eq11(X_LAW, u_mid, 0.0), rtol=0, atol=1e-10, err_msg=f"dt={dt_s}")


@pytest.mark.parametrize("limit", [0.5, 2.0, 5.0])
def test_clipped_never_exceeds_limit(limit: float) -> None:
    rng = np.random.default_rng(7)
    for _ in range(20):
        x = rng.normal(0.0, 4.0, 5)
        for nu in np.linspace(0.0, 2 * math.pi, 37):
            for argp in np.linspace(0.0, 2 * math.pi, 13):
                elements = np.array([6878.0, 0.02, 0.5, 0.0, argp, nu])
                clipped, law = sampled_current_a(x, elements, 10.0, limit)
                assert abs(clipped) <= limit, (x, nu, argp, clipped)
                assert clipped == min(max(law, -limit), limit), (x, nu, argp, clipped, law)


def test_grid_law_and_enumerated_max() -> None:
    nu = np.linspace(0.0, 2 * math.pi, 50)
    argp = np.array([0.1, 0.9])
    grid = law_current_grid_a(X_LAW, nu, argp)
    expected = np.array([[_eq11(X_LAW, n, w) for n in nu] for w in argp])
    assert_allclose(grid, expected, rtol=0, atol=1e-13)
    # the enumerated I_max on a 1 deg grid is within the grid's resolution of the true maximum
    dense = np.abs(law_current_grid_a(X_LAW, np.linspace(0, 2 * math.pi, 20001), np.array([0.5])))
    enumerated = max_abs_current_a(X_LAW, 0.5, 0.0, DEG)
    assert dense.max() - 1e-3 * np.abs(X_LAW).sum() <= enumerated <= dense.max() + 1e-12


def test_sampled_flight_matches_continuous() -> None:
    """A 10 s zero-order hold of the law flies the 1-segment orbit raising like the paper."""
    scenario = load_scenario(name="orbit_raising")
    continuous = fly(scenario, segments=1)
    sampled = fly(scenario, segments=1, control_period_s=10.0)
    assert sampled.steps == math.ceil(continuous.flight_time_s / 10.0)
    assert sampled.max_abs_current_a <= scenario.vehicle.current_limit_a
    diff = sampled.errors - continuous.errors
    case = f"sampled - continuous [a, e, i, Omega, omega] = {diff}"
    assert abs(diff[0]) <= 0.6, case
    assert abs(diff[1]) <= 1e-4, case
    assert abs(diff[2]) <= 0.01 * DEG, case
    assert_allclose(sampled.laws[0].x_a, continuous.laws[0].x_a, rtol=1e-12, err_msg=case)
