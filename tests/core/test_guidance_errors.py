"""solve_law refuses what the physics cannot do, by name, and scales exactly with the limit.

Eq. 5: at i = 0 or 180 deg the force has no out-of-plane part (i and Omega frozen); at i = 90 deg
it has no in-plane part (a, e and omega frozen); at e ~ 0 omega is undefined.
"""

import math

import numpy as np
import pytest
from edt_core.guidance.paper.planner import LawSolution, solve_law
from edt_core.guidance.request import GuidanceOptions, GuidanceRequestError
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

DEG = math.pi / 180.0
MASS_KG, LENGTH_KM, LIMIT_A = 1000.0, 15.0, 5.0
# delta in paper order [a_km, e, omega, i, Omega]
DA = np.array([100.0, 0, 0, 0, 0])
DE = np.array([0, 0.001, 0, 0, 0])
DW = np.array([0, 0, 0.1, 0, 0])
DI = np.array([0, 0, 0, 0.01, 0])
DR = np.array([0, 0, 0, 0, 0.01])


def _elements(e: float = 0.02, inc_deg: float = 30.0, argp_deg: float = 30.0) -> np.ndarray:
    return np.array([6878.0, e, inc_deg * DEG, 0.3, argp_deg * DEG, 0.0])


def _solve(elements: np.ndarray, delta: np.ndarray, limit: float = LIMIT_A,
           strict: bool = True) -> LawSolution:
    return solve_law(elements, delta, limit, MASS_KG, LENGTH_KM, GuidanceOptions(), strict=strict)


REFUSED = [
    ("di-at-i0", _elements(inc_deg=0.0), DI, "i_deg"),
    ("draan-at-i0", _elements(inc_deg=0.0), DR, "raan_deg"),
    ("di-at-i180", _elements(inc_deg=180.0), DI, "i_deg"),
    ("draan-at-i180", _elements(inc_deg=180.0), DR, "raan_deg"),
    ("di-at-i0.01deg", _elements(inc_deg=0.01), DI, "i_deg"),
    ("da-at-i90", _elements(inc_deg=90.0), DA, "a_km"),
    ("de-at-i90", _elements(inc_deg=90.0), DE, "e"),
    ("dargp-at-i90", _elements(inc_deg=90.0), DW, "argp_deg"),
    ("da-at-i90.01deg", _elements(inc_deg=90.01), DA, "a_km"),
    ("dargp-at-e0", _elements(e=0.0), DW, "argp_deg"),
    ("dargp-at-e5e-5", _elements(e=5e-5), DW, "argp_deg"),
    ("dargp-at-e0-i0", _elements(e=0.0, inc_deg=0.0), DW, "argp_deg"),
    ("da-and-di-at-i0", _elements(inc_deg=0.0), DA + DI, "i_deg"),
    ("empty", _elements(), np.zeros(5), "change"),
    ("empty-negative-zero", _elements(), -np.zeros(5), "change"),
    ("nan-a", _elements(), np.array([math.nan, 0, 0, 0, 0]), "a_km"),
    ("nan-e", _elements(), np.array([10.0, math.nan, 0, 0, 0]), "e"),
    ("nan-argp", _elements(), np.array([10.0, 0, math.nan, 0, 0]), "argp_deg"),
    ("nan-i", _elements(), np.array([10.0, 0, 0, math.nan, 0]), "i_deg"),
    ("inf-raan", _elements(), np.array([0, 0, 0, 0, math.inf]), "raan_deg"),
    ("minus-inf-a", _elements(), np.array([-math.inf, 0, 0, 0, 0]), "a_km"),
]


@pytest.mark.parametrize("name,elements,delta,field", REFUSED, ids=[c[0] for c in REFUSED])
def test_uncontrollable_request_names_the_field(name: str, elements: np.ndarray,
                                                delta: np.ndarray, field: str) -> None:
    with pytest.raises(GuidanceRequestError) as info:
        _solve(elements, delta)
    assert info.value.field == field, f"{name}: {info.value}"
    assert str(info.value).startswith(f"{field}: "), name
    assert isinstance(info.value, ValueError), name


@pytest.mark.parametrize("name,elements,delta", [
    ("only-di-at-i0", _elements(inc_deg=0.0), DI),
    ("only-da-at-i90", _elements(inc_deg=90.0), DA),
    ("only-dargp-at-e0", _elements(e=0.0), DW),
])
def test_lenient_mode_with_nothing_controllable(name: str, elements: np.ndarray,
                                                delta: np.ndarray) -> None:
    with pytest.raises(GuidanceRequestError) as info:
        _solve(elements, delta, strict=False)
    assert info.value.field == "change", name


@pytest.mark.parametrize("name,elements,delta,free", [
    ("di-free-at-i0", _elements(inc_deg=0.0), DA + DI, (3, 4)),
    ("da-free-at-i90", _elements(inc_deg=90.0), DA + DR, (0, 1, 2)),
    ("dargp-free-at-e0", _elements(e=0.0), DA + DW, (2,)),
])
def test_lenient_mode_leaves_uncontrollable_free(name: str, elements: np.ndarray,
                                                 delta: np.ndarray, free: tuple[int, ...]) -> None:
    sol = _solve(elements, delta, strict=False)
    assert np.all(np.isfinite(sol.x_a)) and math.isfinite(sol.tof_s) and sol.tof_s > 0, name
    assert np.all(sol.x_a[list(free)] == 0.0), f"{name}: {sol.x_a}"


VALID = [
    ("raising", _elements(), DA),
    ("all-elements", _elements(), np.array([120.0, -1e-4, 29.3 * DEG, -0.06 * DEG, -8.9 * DEG])),
    ("near-equatorial", _elements(inc_deg=0.1), DA + DI),
    ("near-polar", _elements(inc_deg=89.9), DA + DI + DR),
    ("retrograde", _elements(inc_deg=150.0), DA + DE + DW + DI + DR),
    ("near-circular", _elements(e=1.1e-4), DA + DW),
    ("circular-no-argp", _elements(e=0.0), DA + DE + DI),
    ("negative", _elements(e=0.05, inc_deg=60.0), -(DA + DE + DW + DI + DR)),
    ("tiny", _elements(), DA * 1e-9),
]


@pytest.mark.parametrize("name,elements,delta", VALID, ids=[c[0] for c in VALID])
def test_valid_request_finite_and_at_limit(name: str, elements: np.ndarray,
                                           delta: np.ndarray) -> None:
    sol = _solve(elements, delta)
    assert np.all(np.isfinite(sol.x_a)), f"{name}: {sol.x_a}"
    assert math.isfinite(sol.tof_s) and sol.tof_s > 0.0, f"{name}: {sol.tof_s}"
    assert_allclose(sol.max_abs_current_a, LIMIT_A, rtol=1e-12, err_msg=name)


@pytest.mark.parametrize("name,elements,delta", VALID, ids=[c[0] for c in VALID])
def test_x_scales_with_inverse_tof(name: str, elements: np.ndarray, delta: np.ndarray) -> None:
    """Eq. 16: doubling the limit doubles X and halves TOF; X * TOF (the law's shape) is fixed."""
    base = _solve(elements, delta, limit=LIMIT_A)
    double = _solve(elements, delta, limit=2.0 * LIMIT_A)
    assert_allclose(double.tof_s, base.tof_s / 2.0, rtol=1e-13, err_msg=name)
    assert_allclose(double.x_a, 2.0 * base.x_a, rtol=1e-13, atol=1e-15, err_msg=name)
    assert_allclose(double.x_a * double.tof_s, base.x_a * base.tof_s, rtol=1e-13, atol=1e-12,
                    err_msg=name)
    # doubling the change at the same limit doubles TOF, same X (linearity of Eq. 14), as long
    # as the I_max enumeration range [omega, omega + Delta omega] does not grow with it
    if delta[2] == 0.0:
        twice = _solve(elements, 2.0 * delta)
        assert_allclose(twice.tof_s, 2.0 * base.tof_s, rtol=1e-13, err_msg=name)
        assert_allclose(twice.x_a, base.x_a, rtol=1e-13, atol=1e-15, err_msg=name)


@settings(max_examples=150, deadline=None)
@given(a=st.floats(6700.0, 8000.0), e=st.floats(0.0, 0.1), inc=st.floats(0.0, 180.0),
       argp=st.floats(0.0, 360.0),
       delta=st.lists(st.floats(-1.0, 1.0), min_size=5, max_size=5))
def test_never_non_finite(a: float, e: float, inc: float, argp: float,
                          delta: list[float]) -> None:
    """Any request either raises GuidanceRequestError or returns a finite law and TOF."""
    scale = np.array([100.0, 1e-3, 0.5, 0.01, 0.01])
    elements = np.array([a, e, inc * DEG, 0.0, argp * DEG, 0.0])
    try:
        sol = _solve(elements, np.array(delta) * scale)
    except GuidanceRequestError:
        return
    assert np.all(np.isfinite(sol.x_a)), sol
    assert math.isfinite(sol.tof_s) and sol.tof_s > 0.0, sol


# Inputs that would otherwise give a NaN law, a negative TOF with a sign-flipped law, or a
# ZeroDivisionError: a non-finite state or a non-positive vehicle parameter.
UNVALIDATED = [
    ("nan-a", dict(elements=np.array([math.nan, 0.02, 0.5, 0.0, 0.5, 0.0]))),
    ("nan-i", dict(elements=np.array([6878.0, 0.02, math.nan, 0.0, 0.5, 0.0]))),
    ("e-negative", dict(elements=np.array([6878.0, -0.02, 0.5, 0.0, 0.5, 0.0]))),
    ("e-hyperbolic", dict(elements=np.array([6878.0, 1.5, 0.5, 0.0, 0.5, 0.0]))),
    ("limit-negative", dict(current_limit_a=-5.0)),
    ("limit-zero", dict(current_limit_a=0.0)),
    ("mass-negative", dict(mass_kg=-1000.0)),
    ("length-zero", dict(tether_length_km=0.0)),
    ("grid-step-zero", dict(options=GuidanceOptions(grid_step_rad=0.0))),
]


@pytest.mark.parametrize("name,override", UNVALIDATED, ids=[c[0] for c in UNVALIDATED])
def test_invalid_inputs_are_refused(name: str, override: dict) -> None:
    kwargs = dict(elements=_elements(), delta=DA, current_limit_a=LIMIT_A, mass_kg=MASS_KG,
                  tether_length_km=LENGTH_KM, options=GuidanceOptions())
    kwargs.update(override)
    with pytest.raises(GuidanceRequestError):
        solve_law(**kwargs)
