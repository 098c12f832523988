"""The matrix A of Eq. 14 against an independent orbit average of the Gauss equations.

Truth: the standard Gauss variational equations (Vallado, Fundamentals of Astrodynamics, Eq. 9-24;
Battin Sec. 10.4) in the radial / transverse / normal frame, driven by the tether acceleration
computed as a direct cross product L I e_r x B / m with the dipole field of Eq. 3 (not Eqs. 5, 6
or 8), and averaged over one orbit at fixed elements with dt = r^2 / h dnu. The integrands are
smooth and periodic in nu, so the periodic trapezoid rule converges spectrally.
"""

import math

import numpy as np
import pytest
from edt_core.guidance.paper.averaged_matrix import averaged_matrix, coupling_constant
from numpy.testing import assert_allclose

MU = 398600.4418  # km^3/s^2, Earth
MU_M = 8.0e6  # T km^3, Eq. 3
MASS_KG = 1000.0
LENGTH_KM = 15.0
N_NU = 512  # trapezoid nodes in nu; far more than spectral convergence needs at e <= 0.1

# (a [km], e, i [deg], omega [deg]) -- prograde, retrograde, polar-ish, e from 5e-4 to 0.1
CASES: list[tuple[float, float, float, float]] = [
    (6878.0, 0.02, 30.0, 30.0),
    (6961.0, 0.001, 98.2, 4.7),
    (7000.0, 0.1, 150.0, 200.0),
    (6600.0, 0.05, 60.0, 95.0),
    (8000.0, 0.1, 120.0, 300.0),
    (7200.0, 0.0005, 10.0, 45.0),
    (6900.0, 0.07, 170.0, 135.0),
]


def _rotation(raan: float, inc: float, argp: float) -> np.ndarray:
    """Perifocal -> inertial: R3(-Omega) R1(-i) R3(-omega), built from elementary rotations."""

    def r3(angle: float) -> np.ndarray:
        c, s = math.cos(angle), math.sin(angle)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    def r1(angle: float) -> np.ndarray:
        c, s = math.cos(angle), math.sin(angle)
        return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])

    return r3(raan) @ r1(inc) @ r3(argp)


def numerical_average(a: float, e: float, inc: float, argp: float, raan: float = 0.7,
                      n_nu: int = N_NU) -> np.ndarray:
    """Orbit-averaged rates of (a, e, omega, i, Omega) per ampere of each basis current."""
    nu = 2.0 * math.pi * np.arange(n_nu) / n_nu
    p = a * (1.0 - e * e)
    h = math.sqrt(MU * p)
    r = p / (1.0 + e * np.cos(nu))
    u = nu + argp
    rot = _rotation(raan, inc, argp)
    # RSW basis in inertial coordinates, one column per node
    e_r = rot @ np.vstack([np.cos(nu), np.sin(nu), np.zeros_like(nu)])
    e_t = rot @ np.vstack([-np.sin(nu), np.cos(nu), np.zeros_like(nu)])
    e_w = np.repeat(rot[:, 2:3], n_nu, axis=1)
    e_m = np.array([0.0, 0.0, -1.0])[:, None]  # dipole axis: -Z of the geomagnetic frame
    b_field = (MU_M / r**3) * (e_m - 3.0 * np.sum(e_m * e_r, axis=0) * e_r)  # Eq. 3 [T]
    accel = (LENGTH_KM / MASS_KG) * np.cross(e_r, b_field, axis=0)  # per ampere [km/s^2]
    f_r = np.sum(accel * e_r, axis=0)
    f_t = np.sum(accel * e_t, axis=0)
    f_w = np.sum(accel * e_w, axis=0)
    si, ci = math.sin(inc), math.cos(inc)
    da = 2.0 * a * a / h * (e * np.sin(nu) * f_r + p / r * f_t)
    de = (p * np.sin(nu) * f_r + ((p + r) * np.cos(nu) + r * e) * f_t) / h
    di = r * np.cos(u) * f_w / h
    draan = r * np.sin(u) * f_w / (h * si)
    dargp = (-p * np.cos(nu) * f_r + (p + r) * np.sin(nu) * f_t) / (h * e) - draan * ci
    rates = np.vstack([da, de, dargp, di, draan])
    basis = np.vstack([np.ones_like(nu), np.cos(nu), np.sin(nu), np.cos(2 * u), np.sin(2 * u)])
    period = 2.0 * math.pi * math.sqrt(a**3 / MU)
    weight = (r * r / h) * (2.0 * math.pi / n_nu) / period  # dt / T per node
    return (rates * weight) @ basis.T


def _row_scale(matrix: np.ndarray) -> np.ndarray:
    return np.max(np.abs(matrix), axis=1, keepdims=True)


def _case_id(case: tuple[float, float, float, float]) -> str:
    return "a{:g}-e{:g}-i{:g}-w{:g}".format(*case)


def _model(case: tuple[float, float, float, float], variant: str) -> np.ndarray:
    a, e, inc, argp = case
    return averaged_matrix(a, e, math.radians(inc), math.radians(argp), MASS_KG, LENGTH_KM,
                           variant)


def _truth(case: tuple[float, float, float, float]) -> np.ndarray:
    a, e, inc, argp = case
    return numerical_average(a, e, math.radians(inc), math.radians(argp))


def test_quadrature_converged() -> None:
    """Halving the trapezoid nodes leaves the average unchanged: the truth is not grid-limited."""
    a, e, inc, argp = 7000.0, 0.1, math.radians(150.0), math.radians(200.0)
    fine = numerical_average(a, e, inc, argp)
    coarse = numerical_average(a, e, inc, argp, n_nu=N_NU // 2)
    assert_allclose(coarse / _row_scale(fine), fine / _row_scale(fine), rtol=0, atol=1e-13)


def test_coupling_constant_closed_form() -> None:
    a = 6878.0
    n = math.sqrt(MU / a**3)
    assert_allclose(coupling_constant(a, MASS_KG, LENGTH_KM),
                    LENGTH_KM * MU_M / (4.0 * MASS_KG * n * a**4), rtol=1e-14)


@pytest.mark.parametrize("case", CASES, ids=_case_id)
def test_exact_variant_matches_numerical_average(case: tuple[float, float, float, float]) -> None:
    truth = _truth(case)
    model = _model(case, "exact")
    scale = _row_scale(truth)
    assert_allclose(model / scale, truth / scale, rtol=0, atol=1e-9, err_msg=_case_id(case))


@pytest.mark.parametrize("raan_rad", [0.0, 1.3, 4.0])
def test_average_independent_of_node(raan_rad: float) -> None:
    """The dipole is along the geomagnetic Z axis: A does not depend on Omega."""
    ref = numerical_average(6878.0, 0.02, math.radians(30.0), math.radians(30.0), raan=0.0)
    other = numerical_average(6878.0, 0.02, math.radians(30.0), math.radians(30.0), raan=raan_rad)
    scale = _row_scale(ref)
    assert_allclose(other / scale, ref / scale, rtol=0, atol=1e-13, err_msg=f"raan={raan_rad}")


@pytest.mark.parametrize("inc_deg,argp_deg", [(30.0, 30.0), (98.2, 4.7), (150.0, 200.0),
                                              (60.0, 95.0)])
def test_corrected_variant_is_second_order_in_e(inc_deg: float, argp_deg: float) -> None:
    """|corrected - truth| / row scale ~ k e^2: the ratio to e^2 stays put as e is halved."""
    eccentricities = [0.08, 0.04, 0.02, 0.01, 0.005]
    ratios = []
    for e in eccentricities:
        case = (6878.0, e, inc_deg, argp_deg)
        truth = _truth(case)
        residual = np.max(np.abs(_model(case, "corrected") - truth) / _row_scale(truth))
        ratios.append(residual / e**2)
    ratios_arr = np.array(ratios)
    case_id = f"i={inc_deg} w={argp_deg} residual/e^2={ratios_arr}"
    assert np.all(ratios_arr < 5.0), case_id
    # second order: the ratio converges to a constant instead of growing like 1/e
    assert_allclose(ratios_arr[1:], ratios_arr[:-1], rtol=0.15, err_msg=case_id)


@pytest.mark.parametrize("e", [0.0005, 0.001, 0.02, 0.05, 0.1])
@pytest.mark.parametrize("inc_deg", [30.0, 98.2, 150.0])
def test_a31_is_zero_and_printed_value_is_not(e: float, inc_deg: float) -> None:
    """docs/paper_notes.md item 1: a constant current does not turn the line of apsides."""
    case = (6878.0, e, inc_deg, 30.0)
    truth = _truth(case)
    scale = _row_scale(truth)[2, 0]
    case_id = _case_id(case)
    assert abs(truth[2, 0]) <= 1e-12 * scale, case_id
    assert _model(case, "corrected")[2, 0] == 0.0, case_id
    assert _model(case, "exact")[2, 0] == 0.0, case_id
    c = coupling_constant(6878.0, MASS_KG, LENGTH_KM)
    printed = 4.0 * c * e * math.cos(math.radians(inc_deg))
    paper = _model(case, "paper")
    assert_allclose(paper[2, 0], printed, rtol=1e-14, err_msg=case_id)
    # the printed A31 misses the true average by its whole value (relative to the row about
    # e^2 |cos i|), at least 1e4 times the round-off bound the truth was held to above
    assert abs(paper[2, 0] - truth[2, 0]) >= 0.999 * abs(printed), case_id
    assert abs(paper[2, 0] - truth[2, 0]) > 1e4 * 1e-12 * scale, case_id
    # every other element of the paper variant is the corrected one
    mask = np.ones((5, 5), dtype=bool)
    mask[2, 0] = False
    assert_allclose(paper[mask], _model(case, "corrected")[mask], rtol=0, atol=0, err_msg=case_id)
