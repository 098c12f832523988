"""The OML bare-tether profile against an independent shooting solution of the dimensionless problem.

The reference integrates di/dxi = (3/4) sqrt(max(phi, 0)), dphi/dxi = i - 1 from the anodic end
(i = 0, phi = phi_A) with scipy's adaptive Runge-Kutta and shoots phi_A until the cathodic end
reaches the emitter's bias phi(l) = -eta; it uses neither the first integral nor the table of
``oml_collection``.
"""

import math

import numpy as np
import pytest
from edt_core.physics import oml_collection as oml
from scipy.integrate import solve_ivp
from scipy.optimize import brentq


def _profile(phi_a: float, length: float) -> tuple[float, float, float]:
    """(phi(l), i(l), average of i over [0, l]) of the profile that starts at phi_A."""

    def rhs(_xi, y):
        return [0.75 * math.sqrt(max(y[1], 0.0)), y[0] - 1.0, y[0]]

    sol = solve_ivp(rhs, (0.0, length), [0.0, phi_a, 0.0], method="DOP853", rtol=1e-12, atol=1e-14)
    i_end, phi_end, integral = sol.y[:, -1]
    return phi_end, i_end, integral / length


def _shooting_average(length: float, eta: float) -> float:
    """Average current of the passive tether of length l whose emitter needs phi(l) = -eta."""
    # phi(l) rises with phi_A; phi_A = 1 is the largest whose anodic segment ends (i_B <= 1)
    lo, hi = 1e-9, 1.0
    if _profile(hi, length)[0] < -eta:
        hi = 4.0
    phi_a = brentq(lambda p: _profile(p, length)[0] + eta, lo, hi, xtol=1e-14, rtol=1e-13)
    return _profile(phi_a, length)[2]


@pytest.mark.parametrize("length", [1.0, 2.0, 4.0, 10.0])
@pytest.mark.parametrize("eta", [0.0, 0.05])
def test_average_current_matches_shooting(length, eta):
    expected = _shooting_average(length, eta)
    got, _ = oml.passive_dimensionless(length, eta)
    assert got == pytest.approx(expected, rel=1e-3)


def test_short_tether_limit_is_three_tenths_l_to_three_halves():
    for length in (1e-3, 1e-2):
        got, _ = oml.passive_dimensionless(length, 0.0)
        assert got == pytest.approx(0.3 * length ** 1.5, rel=1e-3)


def test_long_tether_limit_is_the_short_circuit():
    got, _ = oml.passive_dimensionless(1e4, 0.0)
    assert got == pytest.approx(1.0, rel=1e-3)
    assert got < 1.0


def test_emitter_drop_longer_than_the_tether_carries_nothing():
    assert oml.passive_dimensionless(0.5, 0.6) == (0.0, 0.0)


def test_characteristic_length_scales_as_its_closed_form():
    """L* ~ (sigma^2 h^2 E_m / N_e^2)^(1/3): doubling N_e shortens it by 2^(2/3)."""
    base = oml.characteristic_length_m(3.5e7, 5e-5, 0.15, 1e11)
    assert oml.characteristic_length_m(3.5e7, 5e-5, 0.15, 2e11) == pytest.approx(base / 2 ** (2 / 3))
    assert oml.characteristic_length_m(3.5e7, 1e-4, 0.15, 1e11) == pytest.approx(base * 2 ** (2 / 3))
    # Sanmartin et al.'s value: a few km for a 0.05 mm aluminium tape at 1e11 m^-3, 0.15 V/m
    assert 1e3 < base < 3e3


def test_dimensional_current_is_the_oml_current_of_a_short_tether():
    """For L << L* the current is independent of sigma: I_av = 0.3 sigma E_m A (L/L*)^(3/2),
    equal to (2/5) e N_e (p/pi) sqrt(2 e E_m / m_e) L^(3/2) with p = 2 A / h."""
    sigma, h, area, field, ne, length = 3.5e7, 5e-5, 1.5e-6, 0.15, 1e9, 300.0
    got = oml.passive_average_current(length, sigma, area, h, field, ne, 0.0)
    e, me = oml.ELEMENTARY_CHARGE_C, oml.ELECTRON_MASS_KG
    perimeter = 2.0 * area / h
    # integral of e N_e (p/pi) sqrt(2 e E_m (L - x) / m_e) over [0, L], divided by L
    closed = (2.0 / 3.0) * e * ne * perimeter / np.pi * math.sqrt(2.0 * e * field / me) * length ** 1.5 * 0.6
    assert got == pytest.approx(closed, rel=1e-3)
