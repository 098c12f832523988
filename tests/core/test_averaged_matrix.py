"""The matrix A of Eq. 14 against an independent orbit average of the Gauss equations
(``support.gauss_quadrature``).
"""

import math

import numpy as np
import pytest
from edt_core.guidance.paper.averaged_matrix import averaged_matrix, coupling_constant
from numpy.testing import assert_allclose
from support.constants import MU, MU_MAGNETIC
from support.gauss_quadrature import N_NU, orbit_averaged_rates, row_scale

MASS_KG = 1000.0
LENGTH_KM = 15.0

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


def _case_id(case: tuple[float, float, float, float]) -> str:
    return "a{:g}-e{:g}-i{:g}-w{:g}".format(*case)


def _model(case: tuple[float, float, float, float], variant: str) -> np.ndarray:
    a, e, inc, argp = case
    return averaged_matrix(a, e, math.radians(inc), math.radians(argp), MASS_KG, LENGTH_KM,
                           variant)


def _truth(case: tuple[float, float, float, float]) -> np.ndarray:
    a, e, inc, argp = case
    return orbit_averaged_rates(a, e, math.radians(inc), math.radians(argp), MASS_KG, LENGTH_KM)


def test_quadrature_converged() -> None:
    """Halving the trapezoid nodes leaves the average unchanged: the truth is not grid-limited."""
    a, e, inc, argp = 7000.0, 0.1, math.radians(150.0), math.radians(200.0)
    fine = orbit_averaged_rates(a, e, inc, argp, MASS_KG, LENGTH_KM)
    coarse = orbit_averaged_rates(a, e, inc, argp, MASS_KG, LENGTH_KM, n_nu=N_NU // 2)
    assert_allclose(coarse / row_scale(fine), fine / row_scale(fine), rtol=0, atol=1e-13)


def test_coupling_constant_closed_form() -> None:
    a = 6878.0
    n = math.sqrt(MU / a**3)
    assert_allclose(coupling_constant(a, MASS_KG, LENGTH_KM),
                    LENGTH_KM * MU_MAGNETIC / (4.0 * MASS_KG * n * a**4), rtol=1e-14)


@pytest.mark.parametrize("case", CASES, ids=_case_id)
def test_exact_variant_matches_numerical_average(case: tuple[float, float, float, float]) -> None:
    truth = _truth(case)
    model = _model(case, "exact")
    scale = row_scale(truth)
    assert_allclose(model / scale, truth / scale, rtol=0, atol=1e-9, err_msg=_case_id(case))


@pytest.mark.parametrize("raan_rad", [0.0, 1.3, 4.0])
def test_average_independent_of_node(raan_rad: float) -> None:
    """The dipole is along the geomagnetic Z axis: A does not depend on Omega."""
    orbit = (6878.0, 0.02, math.radians(30.0), math.radians(30.0), MASS_KG, LENGTH_KM)
    ref = orbit_averaged_rates(*orbit, raan=0.0)
    other = orbit_averaged_rates(*orbit, raan=raan_rad)
    scale = row_scale(ref)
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
        residual = np.max(np.abs(_model(case, "corrected") - truth) / row_scale(truth))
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
    scale = row_scale(truth)[2, 0]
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
