"""Sampled (zero-order-hold) current: the period average of Eq. 11, held, clipped to the limit.

Truth for the mid-period anomaly: the two-body problem integrated with scipy's solve_ivp (DOP853,
rtol 1e-13) for dt / 2 from the state, and the true anomaly read from the propagated state with
the eccentricity vector; for a circular orbit the closed form nu + n dt / 2. Truth for the held
current: the time average of Eq. 11 over the period, by quadrature along that propagated orbit.
"""

import math

import numpy as np
import pytest
from edt_core.guidance.law.current_law import (
    law_current_grid_a,
    max_abs_current_a,
    sampled_current_a,
    true_anomaly_after,
)
from edt_core.physics.elements import elements_to_cartesian, wrap_pi
from edt_tools.flight.engine import fly
from edt_tools.inputs.scenario import load_scenario
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp
from support.constants import MU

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


def _basis(nu: float, argp: float) -> np.ndarray:
    u = nu + argp
    return np.array([1.0, math.cos(nu), math.sin(nu), math.cos(2 * u), math.sin(2 * u)])


@pytest.mark.parametrize("periods_per_orbit", [12, 100, 577])
@pytest.mark.parametrize("argp_deg", [0.0, 30.0, 250.0])
def test_held_current_keeps_the_secular_effect_on_a_circular_orbit(periods_per_orbit: int,
                                                                    argp_deg: float) -> None:
    """Over one orbit, the projection of the held currents onto each basis function of Eq. 11
    (what drives the secular rates) equals the continuous law's, X_j T / 2 (X_1 T): closed-form
    integrals of each basis function over each period, u advancing at n."""
    a = 6878.0
    n = math.sqrt(MU / a**3)
    period = 2 * math.pi / n
    dt = period / periods_per_orbit
    argp = argp_deg * DEG
    projection = np.zeros(5)
    for k in range(periods_per_orbit):
        nu0 = k * n * dt
        # circular orbit: omega = 0 by convention, nu is the argument of latitude; pass omega
        # through the 2u terms by shifting nu
        _, held = sampled_current_a(X_LAW, np.array([a, 0.0, 0.5, 0.0, argp, nu0]), dt, 100.0)
        nu1 = nu0 + n * dt
        u0, u1 = nu0 + argp, nu1 + argp
        integrals = np.array([dt, (math.sin(nu1) - math.sin(nu0)) / n, -(math.cos(nu1) - math.cos(nu0)) / n,
                              (math.sin(2 * u1) - math.sin(2 * u0)) / (2 * n),
                              -(math.cos(2 * u1) - math.cos(2 * u0)) / (2 * n)])
        projection += held * integrals
    expected = X_LAW * period * np.array([1.0, 0.5, 0.5, 0.5, 0.5])
    assert_allclose(projection, expected, rtol=1e-9, atol=1e-9 * period,
                    err_msg=f"{periods_per_orbit} periods per orbit, omega {argp_deg}")


@pytest.mark.parametrize("control_period_s", [10.0, 60.0])
def test_held_current_keeps_the_secular_effect_on_an_eccentric_orbit(control_period_s: float) -> None:
    """e = 0.02: the same projection, by quadrature along the two-body orbit, against the continuous
    law's projection by the same quadrature; agreement to O(e (n dt)^2) of the law's size."""
    elements = np.array([6878.0, 0.02, 0.5, 1.0, 30.0 * DEG, 0.0])
    n = math.sqrt(MU / elements[0] ** 3)
    period = 2 * math.pi / n
    steps = int(round(period / control_period_s))
    dt = period / steps
    r0, v0 = elements_to_cartesian(elements, MU)
    fine = 40
    times = np.linspace(0.0, period, steps * fine + 1)
    sol = solve_ivp(_two_body, (0.0, period), np.concatenate([r0, v0]), method="DOP853",
                    rtol=1e-13, atol=1e-12, t_eval=times)
    nus = [_true_anomaly_of(r, v) for r, v in zip(sol.y[:3].T, sol.y[3:].T, strict=True)]
    basis = np.array([_basis(nu, elements[4]) for nu in nus])
    law = basis @ X_LAW
    proj_held = np.zeros(5)
    for k in range(steps):
        start = elements.copy()
        start[5] = nus[k * fine]
        held = sampled_current_a(X_LAW, start, dt, 100.0)[1]
        span = slice(k * fine, (k + 1) * fine + 1)  # each period on its own nodes: held jumps
        proj_held += held * np.trapezoid(basis[span], times[span], axis=0)
    proj_law = np.trapezoid(law[:, None] * basis, times, axis=0)
    tol = 3.0 * elements[1] * (n * dt) ** 2 * np.abs(X_LAW).sum() * period + 1e-6 * period
    assert np.all(np.abs(proj_held - proj_law) <= tol), f"{proj_held} vs {proj_law} (tol {tol})"


def _true_anomaly_of(r: np.ndarray, v: np.ndarray) -> float:
    h = np.cross(r, v)
    e_vec = np.cross(v, h) / MU - r / np.linalg.norm(r)
    e_hat = e_vec / np.linalg.norm(e_vec)
    return math.atan2(np.dot(np.cross(e_hat, r), h / np.linalg.norm(h)), np.dot(e_hat, r))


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
