"""Property-based tests of the guidance core over random LEO orbits and controllable changes.

Orbits: a 6600-7500 km, e 0.001-0.05, i 5-85 or 95-175 deg (away from the magnetic equator and
the polar orbit, where parts of a change are uncontrollable), any Omega, omega, nu; perigee at
least 100 km up. Changes: each element changed or not, |Delta a| <= 100 km, |Delta e| <= e / 2,
|Delta omega| <= 10 deg, |Delta i|, |Delta Omega| <= 1 deg. Properties:

- the planned law (Eq. 11 with the X of Eq. 15) never exceeds the current limit by more than
  0.1 % on a grid ten times finer than the planner's I_max enumeration (evaluated here, not with
  the core's grid code);
- X scales exactly with 1/TOF: changing the current limit scales X and 1/TOF by the same factor,
  and X * TOF makes the change Delta on the orbit average of the Gauss equations
  (``support.gauss_quadrature``, not the code's matrix) to within the first-order expansion in e
  of the planner's matrix;
- a flight of the orbit-averaged Gauss equations d(elements)/dt = A_q(elements) X over the TOF
  (integrated here with scipy, the quadrature re-evaluated along the way) of a law planned on the
  exact matrix reaches the target to first order: the miss is small against the change, and
  shrinks like the square of the change (second-order residual).
"""

import math

import numpy as np
import pytest
from edt_core.guidance.paper.planner import solve_law
from edt_core.guidance.request import GuidanceOptions
from edt_core.physics.constants import R_EARTH_KM
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from support.gauss_quadrature import orbit_averaged_rates, row_scale

MASS_KG, LENGTH_KM, LIMIT_A = 1000.0, 15.0, 5.0
OPTIONS = GuidanceOptions()
EXACT = GuidanceOptions(matrix="exact")
N_NU = 128
"""Quadrature nodes of the truth: converged to round-off at e <= 0.05."""
EXPANSION = {"corrected": 3.0, "exact": 0.0}
"""|matrix - orbit average| <= EXPANSION e^2 of each row's largest entry: the corrected matrix is
the average expanded to first order in e (the largest factor, about 5 / 2, is in the a row); the
exact one is the average."""
SETTINGS = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])

angle = st.floats(0.0, 2.0 * math.pi, exclude_max=True)
inclination = st.one_of(st.floats(math.radians(5.0), math.radians(85.0)),
                        st.floats(math.radians(95.0), math.radians(175.0)))


@st.composite
def orbit_and_change(draw):
    a = draw(st.floats(6600.0, 7500.0))
    e = draw(st.floats(0.001, 0.05))
    assume(a * (1.0 - e) - R_EARTH_KM >= 100.0)
    el = np.array([a, e, draw(inclination), draw(angle), draw(angle), draw(angle)])

    def maybe(strategy):
        return draw(st.one_of(st.just(0.0), strategy))

    # paper order: [a, e, omega, i, Omega]
    delta = np.array([maybe(st.floats(-100.0, 100.0)), maybe(st.floats(-0.5, 0.5)) * e,
                      maybe(st.floats(-math.radians(10.0), math.radians(10.0))),
                      maybe(st.floats(-math.radians(1.0), math.radians(1.0))),
                      maybe(st.floats(-math.radians(1.0), math.radians(1.0)))])
    assume(np.any(np.abs(delta) > 1e-9))
    target_a, target_e, target_i = a + delta[0], e + delta[1], el[2] + delta[3]
    assume(target_a * (1.0 - target_e) - R_EARTH_KM >= 100.0)
    assume(math.radians(1.0) < target_i < math.radians(179.0))
    return el, delta


def law_current(x, nu, argp):
    """Eq. 11 on a (argp, nu) grid, written out here."""
    nu = nu[None, :]
    u2 = 2.0 * (nu + argp[:, None])
    return x[0] + x[1] * np.cos(nu) + x[2] * np.sin(nu) + x[3] * np.cos(u2) + x[4] * np.sin(u2)


@SETTINGS
@given(orbit_and_change())
def test_planned_law_within_the_limit_on_a_ten_times_finer_grid(case) -> None:
    el, delta = case
    sol = solve_law(el, delta, LIMIT_A, MASS_KG, LENGTH_KM, OPTIONS)
    step = OPTIONS.grid_step_rad / 10.0
    nu = np.arange(0.0, 2.0 * math.pi, step)
    n_argp = 10 * max(1, math.ceil(abs(delta[2]) / OPTIONS.grid_step_rad)) + 1
    argp = el[4] + np.linspace(0.0, delta[2], n_argp)
    peak = float(np.max(np.abs(law_current(sol.x_a, nu, argp))))
    assert peak <= LIMIT_A * 1.001, f"|I| reaches {peak:.5f} A > limit {LIMIT_A} A + 0.1 %"
    assert peak >= LIMIT_A * 0.999, "the law uses the limit (TOF is the shortest at I_max = limit)"


@pytest.mark.parametrize("variant", list(EXPANSION))
@SETTINGS
@given(orbit_and_change(), st.floats(0.05, 20.0))
def test_x_scales_exactly_with_one_over_tof(variant, case, factor) -> None:
    el, delta = case
    options = GuidanceOptions(matrix=variant)
    base = solve_law(el, delta, LIMIT_A, MASS_KG, LENGTH_KM, options)
    scaled = solve_law(el, delta, LIMIT_A * factor, MASS_KG, LENGTH_KM, options)
    np.testing.assert_allclose(scaled.tof_s, base.tof_s / factor, rtol=1e-12)
    np.testing.assert_allclose(scaled.x_a, base.x_a * factor, rtol=1e-12, atol=1e-15 * LIMIT_A * factor)
    np.testing.assert_allclose(scaled.x_a * scaled.tof_s, base.x_a * base.tof_s, rtol=1e-12,
                               atol=1e-12 * np.max(np.abs(base.x_a * base.tof_s)))
    truth = orbit_averaged_rates(el[0], el[1], el[2], el[4], MASS_KG, LENGTH_KM, el[3], N_NU)
    x_tof = base.x_a * base.tof_s
    made = truth @ x_tof
    bound = (EXPANSION[variant] * el[1] ** 2 + 1e-9) * row_scale(truth)[:, 0] * np.sum(np.abs(x_tof))
    assert np.all(np.abs(made - delta) <= bound), (
        f"the law makes {made} on the orbit average for the change {delta} (bound {bound})")


def fly_averaged(el: np.ndarray, x_a: np.ndarray, tof_s: float) -> np.ndarray:
    """[a, e, omega, i, Omega] after d/dt = A_q(elements) X for tof_s (scipy DOP853), A_q the
    orbit average of the Gauss equations."""
    def rhs(_t, y):
        a, e, argp, inc, raan = y
        return orbit_averaged_rates(a, e, inc, argp, MASS_KG, LENGTH_KM, raan, N_NU) @ x_a

    y0 = np.array([el[0], el[1], el[4], el[2], el[3]])
    sol = solve_ivp(rhs, (0.0, tof_s), y0, method="DOP853", rtol=1e-11, atol=1e-13)
    assert sol.success, sol.message
    return sol.y[:, -1]


def miss(el: np.ndarray, delta: np.ndarray) -> tuple[float, float]:
    """(weighted miss of the target, weighted size of the change) of an averaged flight of the
    law planned on the exact matrix.

    Weights: a by 1/a, e by 1, omega by e (the periapsis direction error), i and Omega by 1.
    """
    sol = solve_law(el, delta, LIMIT_A, MASS_KG, LENGTH_KM, EXACT)
    final = fly_averaged(el, sol.x_a, sol.tof_s)
    y0 = np.array([el[0], el[1], el[4], el[2], el[3]])
    w = np.array([1.0 / el[0], 1.0, el[1], 1.0, 1.0])
    return float(np.max(np.abs(final - (y0 + delta)) * w)), float(np.max(np.abs(delta) * w))


@SETTINGS
@given(orbit_and_change())
def test_averaged_flight_reaches_the_target_to_first_order(case) -> None:
    el, delta = case
    err_full, size_full = miss(el, delta)
    err_quarter, size_quarter = miss(el, delta / 4.0)
    assert err_full <= 0.25 * size_full, f"miss {err_full:.3g} against a change of {size_full:.3g}"
    floor = 1e-10 * (1.0 + size_full)  # an exactly linear case (e.g. Omega alone): no residual
    # first order: the residual is second order in the change (4x smaller: 16x, allow 8x)
    assert err_quarter <= err_full / 8.0 + floor, (
        f"miss {err_full:.3g} at Delta, {err_quarter:.3g} at Delta/4 (ratio "
        f"{err_quarter / err_full if err_full else float('inf'):.3f}, second order: 0.0625)")
