"""Tether force (Eqs. 1-5), element conversions and the force-free plant.

Truth: the dipole of Eq. 3 and the cross product of Eq. 1 written out here; Eq. 5's components in
a frame built from r and v; closed-form states (perigee on an axis) for the conversions and a
textbook (Vallado RV2COE, arccos form) conversion for generic orbits.
"""

import math
from collections.abc import Callable

import numpy as np
import pytest
from edt_core.physics import dop853
from edt_core.physics.constants import MU_EARTH_KM3_S2, MU_MAGNETIC_T_KM3
from edt_core.physics.elements import (
    cartesian_to_elements,
    elements_to_cartesian,
    geomagnetic_rotation,
    wrap_2pi,
    wrap_pi,
)
from edt_core.physics.geomagnetic_field import dipole_field_components_t
from edt_core.physics.plant import TetherPlant, Vehicle
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp
from support.constants import MU

MU_M = 8.0e6


def dipole_field_t(r_km: np.ndarray, axis: np.ndarray, mu_m: float) -> np.ndarray:
    """The plant's field of Eq. 3 (``geomagnetic_field``) as a vector [T]."""
    return np.array(dipole_field_components_t(*r_km, *axis, mu_m))


def tether_acceleration_km_s2(r_km: np.ndarray, current_a: float, mass_kg: float, length_km: float,
                              axis: np.ndarray, mu_m: float) -> np.ndarray:
    """The plant's own right-hand side (``dop853._rhs``, the paper's model) with gravity off and a
    held current: the tether's acceleration F/m [km/s^2]."""
    params = np.array([0.0, mu_m, length_km, mass_kg, 1e9, *axis])
    out = np.zeros(6)
    dop853._rhs(np.array([*r_km, 0.0, 0.0, 0.0]), out, params, np.zeros(5), dop853.MODE_SAMPLED,
                current_a, np.eye(3), 1.0, 0.0, np.zeros(1))
    return out[3:]
DEG = math.pi / 180.0


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _dipole(r: np.ndarray, e_m: np.ndarray) -> np.ndarray:
    """Eq. 3 written out: B = mu_m / r^3 [e_m - 3 (e_m . e_r) e_r]."""
    rn = float(np.linalg.norm(r))
    e_r = r / rn
    return MU_M / rn**3 * (e_m - 3.0 * float(np.dot(e_m, e_r)) * e_r)


def test_constants() -> None:
    assert MU_EARTH_KM3_S2 == MU
    assert MU_MAGNETIC_T_KM3 == MU_M


POSITIONS = [np.array([6878.0, 0.0, 0.0]), np.array([1000.0, -5000.0, 4500.0]),
             np.array([0.0, 0.0, 7000.0]), np.array([-3000.0, 2000.0, -6200.0])]
AXES = [np.array([0.0, 0.0, -1.0]), _unit(np.array([0.1, -0.2, -0.97])),
        _unit(np.array([1.0, 1.0, 1.0])), np.array([1.0, 0.0, 0.0])]


@pytest.mark.parametrize("axis", AXES, ids=lambda a: np.array2string(a, precision=2))
@pytest.mark.parametrize("r", POSITIONS, ids=lambda r: np.array2string(r, precision=0))
@pytest.mark.parametrize("current_a", [5.0, -3.2, 0.0])
def test_force_is_direct_cross_product(r: np.ndarray, axis: np.ndarray, current_a: float) -> None:
    case = f"r={r} axis={axis} I={current_a}"
    b_field = _dipole(r, axis)
    assert_allclose(dipole_field_t(r, axis, MU_M), b_field, rtol=1e-13,
                    atol=1e-15 * np.linalg.norm(b_field), err_msg=case)
    mass, length = 1000.0, 15.0
    # F = L I x B with I = I e_r (Eqs. 1-2); L in km gives km/s^2 directly
    expected = length * current_a * np.cross(_unit(r), b_field) / mass
    got = tether_acceleration_km_s2(r, current_a, mass, length, axis, MU_M)
    assert_allclose(got, expected, rtol=0, atol=1e-13 * np.linalg.norm(expected), err_msg=case)
    assert abs(np.dot(got, r)) <= 1e-12 * np.linalg.norm(got) * np.linalg.norm(r), case
    assert abs(np.dot(got, b_field)) <= 1e-12 * np.linalg.norm(got) * np.linalg.norm(b_field), case


def test_force_magnitude_closed_form() -> None:
    """Over the magnetic equator at 500 km: |B| = mu_m / r^3, |a| = L I mu_m / (m r^3)."""
    r = np.array([6878.0, 0.0, 0.0])
    axis = np.array([0.0, 0.0, -1.0])
    assert_allclose(np.linalg.norm(dipole_field_t(r, axis, MU_M)), 8e6 / 6878.0**3, rtol=1e-14)
    accel = tether_acceleration_km_s2(r, 5.0, 1000.0, 15.0, axis, MU_M)
    # e_r x e_m = x x (-z) = +y: along the velocity of a prograde orbit -> raises the orbit
    assert_allclose(accel, [0.0, 15.0 * 5.0 * 8e6 / (1000.0 * 6878.0**3), 0.0], rtol=1e-14,
                    atol=1e-25)


EQ5_CASES = [(6878.0, 0.02, 30.0, 10.0, 30.0, 0.0), (6961.0, 0.001, 98.2, 90.4, 4.7, 123.0),
             (7000.0, 0.1, 150.0, 250.0, 300.0, 200.0), (7100.0, 0.0, 0.0, 0.0, 0.0, 45.0),
             (7100.0, 0.05, 180.0, 0.0, 60.0, 270.0), (6800.0, 0.03, 90.0, 45.0, 135.0, 80.0)]


@pytest.mark.parametrize("case", EQ5_CASES, ids=str)
def test_eq5_components(case: tuple[float, ...]) -> None:
    """F = (L I mu_m / r^3) [cos i e_theta - cos u sin i e_w], no radial part (Eq. 5)."""
    a, e, inc, raan, argp, nu = case
    el = np.array([a, e, inc * DEG, raan * DEG, argp * DEG, nu * DEG])
    r, v = elements_to_cartesian(el, MU)
    e_r = _unit(r)
    e_w = _unit(np.cross(r, v))
    e_t = np.cross(e_w, e_r)
    current, mass, length = 4.0, 1000.0, 15.0
    accel = tether_acceleration_km_s2(r, current, mass, length, np.array([0.0, 0.0, -1.0]), MU_M)
    scale = length * current * MU_M / (mass * np.linalg.norm(r) ** 3)
    u = (argp + nu) * DEG
    expected = scale * np.array([0.0, math.cos(inc * DEG), -math.cos(u) * math.sin(inc * DEG)])
    got = np.array([accel @ e_r, accel @ e_t, accel @ e_w])
    assert_allclose(got, expected, rtol=0, atol=1e-12 * scale, err_msg=str(case))


def _rv_perigee_on_x(a: float, e: float, inc: float) -> tuple[np.ndarray, np.ndarray]:
    """Closed form: perigee on +X, node line on X, so Omega = omega = nu = 0."""
    rp = a * (1.0 - e)
    vp = math.sqrt(MU * (1.0 + e) / rp)
    return np.array([rp, 0.0, 0.0]), vp * np.array([0.0, math.cos(inc), math.sin(inc)])


@pytest.mark.parametrize("a,e,inc_deg", [(6878.0, 0.02, 30.0), (7000.0, 0.1, 120.0),
                                         (6961.0, 0.001, 98.2), (7200.0, 0.3, 60.0)])
def test_elements_closed_form(a: float, e: float, inc_deg: float) -> None:
    r, v = _rv_perigee_on_x(a, e, inc_deg * DEG)
    got = cartesian_to_elements(r, v, MU)
    assert_allclose(got[:3], [a, e, inc_deg * DEG], rtol=1e-12, err_msg=f"{a} {e} {inc_deg}")
    for k in (3, 4, 5):  # angles all zero (modulo 2 pi)
        assert abs(wrap_pi(got[k])) < 1e-9, f"{a} {e} {inc_deg} element {k}: {got[k]}"


def _vallado_rv2coe(r: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Textbook arccos conversion, valid for non-circular, inclined orbits only."""
    h = np.cross(r, v)
    node = np.cross([0.0, 0.0, 1.0], h)
    rn, vn = np.linalg.norm(r), np.linalg.norm(v)
    e_vec = ((vn**2 - MU / rn) * r - np.dot(r, v) * v) / MU
    e = np.linalg.norm(e_vec)
    a = 1.0 / (2.0 / rn - vn**2 / MU)
    inc = math.acos(h[2] / np.linalg.norm(h))
    raan = math.acos(node[0] / np.linalg.norm(node))
    if node[1] < 0:
        raan = 2 * math.pi - raan
    argp = math.acos(np.dot(node, e_vec) / (np.linalg.norm(node) * e))
    if e_vec[2] < 0:
        argp = 2 * math.pi - argp
    nu = math.acos(np.clip(np.dot(e_vec, r) / (e * rn), -1.0, 1.0))
    if np.dot(r, v) < 0:
        nu = 2 * math.pi - nu
    return np.array([a, e, inc, raan, argp, nu])


GENERIC = [(6878.0, 0.02, 30.0, 10.0, 30.0, 0.0), (6961.0, 0.001, 98.2, 90.4, 4.7, 123.0),
           (7000.0, 0.1, 150.0, 250.0, 300.0, 200.0), (8000.0, 0.5, 63.4, 359.0, 270.0, 181.0),
           (6800.0, 0.03, 90.0, 45.0, 135.0, 80.0)]


@pytest.mark.parametrize("case", GENERIC, ids=str)
def test_elements_match_textbook_conversion(case: tuple[float, ...]) -> None:
    a, e, inc, raan, argp, nu = case
    el = np.array([a, e, inc * DEG, raan * DEG, argp * DEG, nu * DEG])
    r, v = elements_to_cartesian(el, MU)
    # the state itself: radius and speed from the conic (vis-viva), independent of the rotation
    p = a * (1 - e * e)
    assert_allclose(np.linalg.norm(r), p / (1 + e * math.cos(nu * DEG)), rtol=1e-13)
    assert_allclose(np.linalg.norm(v) ** 2, MU * (2 / np.linalg.norm(r) - 1 / a), rtol=1e-13)
    got = cartesian_to_elements(r, v, MU)
    ref = _vallado_rv2coe(r, v)
    assert_allclose(got[:3], ref[:3], rtol=1e-11, err_msg=str(case))
    angle_diff = [wrap_pi(g - t) for g, t in zip(got[3:], ref[3:], strict=True)]
    # the textbook's angles come from arccos, which near +-1 keeps only sqrt(2 eps) = 2.1e-8 rad
    # (nu = 0 here): the bound is the reference's own precision, not the code's
    assert_allclose(angle_diff, 0.0, atol=1e-7, err_msg=str(case))


# Inputs that follow the module's conventions, so element -> state -> element is exact:
# equatorial -> Omega = 0; circular -> omega = 0 (nu is then the argument of latitude).
ROUND_TRIP = [
    ("generic", (6878.0, 0.02, 30.0, 10.0, 30.0, 45.0)),
    ("retrograde", (7000.0, 0.1, 150.0, 250.0, 300.0, 200.0)),
    ("polar", (6800.0, 0.03, 90.0, 45.0, 135.0, 80.0)),
    ("circular", (6878.0, 0.0, 30.0, 10.0, 0.0, 123.0)),
    ("equatorial", (6878.0, 0.02, 0.0, 0.0, 30.0, 45.0)),
    ("equatorial-retrograde", (6878.0, 0.02, 180.0, 0.0, 30.0, 45.0)),
    ("circular-equatorial", (6878.0, 0.0, 0.0, 0.0, 0.0, 300.0)),
    ("circular-equatorial-retrograde", (6878.0, 0.0, 180.0, 0.0, 0.0, 300.0)),
    ("nu-zero-all-zero", (6878.0, 0.0, 0.0, 0.0, 0.0, 0.0)),
    ("high-e", (12000.0, 0.4, 63.4, 300.0, 270.0, 359.0)),
]


@pytest.mark.parametrize("name,case", ROUND_TRIP, ids=[c[0] for c in ROUND_TRIP])
def test_element_state_element_round_trip(name: str, case: tuple[float, ...]) -> None:
    a, e, inc, raan, argp, nu = case
    el = np.array([a, e, inc * DEG, raan * DEG, argp * DEG, nu * DEG])
    r, v = elements_to_cartesian(el, MU)
    back = cartesian_to_elements(r, v, MU)
    assert np.all(np.isfinite(back)), name
    assert_allclose(back[:2], el[:2], rtol=1e-12, atol=1e-13, err_msg=name)
    assert_allclose(back[2], el[2], rtol=0, atol=1e-12, err_msg=name)
    angle_diff = [wrap_pi(b - x) for b, x in zip(back[3:], el[3:], strict=True)]
    assert_allclose(angle_diff, 0.0, atol=1e-10, err_msg=name)


STATES = [
    ("generic", np.array([6000.0, 2000.0, 3000.0]), np.array([-2.0, 6.5, 2.5])),
    ("circular-equatorial", np.array([7000.0, 0.0, 0.0]),
     np.array([0.0, math.sqrt(MU / 7000.0), 0.0])),
    ("circular-equatorial-retrograde", np.array([0.0, 7000.0, 0.0]),
     np.array([math.sqrt(MU / 7000.0), 0.0, 0.0])),
    ("equatorial-eccentric", np.array([-5000.0, 4000.0, 0.0]), np.array([-5.0, -5.0, 0.0])),
    ("polar-circular", np.array([0.0, 0.0, 7000.0]), np.array([math.sqrt(MU / 7000.0), 0, 0])),
    ("near-degenerate", np.array([7000.0, 0.0, 0.0]),
     np.array([0.0, math.sqrt(MU / 7000.0) * (1 + 5e-13), math.sqrt(MU / 7000.0) * 1e-12])),
    ("near-degenerate-retrograde", np.array([7000.0, 0.0, 0.0]),
     np.array([0.0, -math.sqrt(MU / 7000.0) * (1 + 5e-13), math.sqrt(MU / 7000.0) * 1e-12])),
]


@pytest.mark.parametrize("name,r,v", STATES, ids=[s[0] for s in STATES])
def test_state_element_state_round_trip(name: str, r: np.ndarray, v: np.ndarray) -> None:
    el = cartesian_to_elements(r, v, MU)
    assert np.all(np.isfinite(el)), f"{name}: {el}"
    assert 0.0 <= el[2] <= math.pi, name
    assert np.all((el[3:] >= 0.0) & (el[3:] < 2 * math.pi)), f"{name}: {el}"
    r2, v2 = elements_to_cartesian(el, MU)
    assert_allclose(r2, r, rtol=0, atol=1e-9 * np.linalg.norm(r), err_msg=name)
    assert_allclose(v2, v, rtol=0, atol=1e-9 * np.linalg.norm(v), err_msg=name)


@pytest.mark.parametrize("e,inc", [(1e-12, 1e-12), (1e-12, 0.5), (0.01, 1e-12),
                                   (1e-12, math.pi - 1e-12), (0.0, 0.0), (1e-11, 1e-11),
                                   (2e-11, 2e-11)])
def test_near_degenerate_elements_no_nan(e: float, inc: float) -> None:
    el = np.array([7000.0, e, inc, 1.0, 2.0, 3.0])
    r, v = elements_to_cartesian(el, MU)
    back = cartesian_to_elements(r, v, MU)
    case = f"e={e} i={inc}: {back}"
    assert np.all(np.isfinite(back)), case
    assert 0.0 <= back[2] <= math.pi, case
    assert np.all((back[3:] >= 0.0) & (back[3:] < 2 * math.pi)), case
    assert_allclose(back[:3], el[:3], rtol=1e-9, atol=1e-9, err_msg=case)
    r2, v2 = elements_to_cartesian(back, MU)
    assert_allclose(r2, r, rtol=0, atol=1e-9 * 7000.0, err_msg=case)
    assert_allclose(v2, v, rtol=0, atol=1e-9 * 7.5, err_msg=case)


@settings(max_examples=200, deadline=None)
@given(st.floats(6600.0, 40000.0), st.floats(0.0, 0.8), st.floats(0.0, math.pi),
       st.floats(-10.0, 10.0), st.floats(-10.0, 10.0), st.floats(-10.0, 10.0))
def test_round_trip_property(a: float, e: float, inc: float, raan: float, argp: float,
                             nu: float) -> None:
    el = np.array([a, e, inc, raan, argp, nu])
    r, v = elements_to_cartesian(el, MU)
    back = cartesian_to_elements(r, v, MU)
    assert np.all(np.isfinite(back))
    assert 0.0 <= back[2] <= math.pi
    assert np.all((back[3:] >= 0.0) & (back[3:] < 2 * math.pi))
    r2, v2 = elements_to_cartesian(back, MU)
    assert_allclose(r2, r, rtol=0, atol=1e-8 * np.linalg.norm(r))
    assert_allclose(v2, v, rtol=0, atol=1e-8 * np.linalg.norm(v))


@pytest.mark.parametrize("angle", [0.0, 1.0, -1.0, math.pi, -math.pi, 2 * math.pi, 7.0, -7.0,
                                   1e3, -1e3, 2 * math.pi - 1e-17, -1e-17])
def test_wrapping(angle: float) -> None:
    w2 = wrap_2pi(angle)
    w1 = wrap_pi(angle)
    assert 0.0 <= w2 < 2 * math.pi, f"wrap_2pi({angle}) = {w2}"
    assert -math.pi < w1 <= math.pi, f"wrap_pi({angle}) = {w1}"
    for w in (w1, w2):
        assert abs(math.sin(w) - math.sin(angle)) < 1e-12 and \
            abs(math.cos(w) - math.cos(angle)) < 1e-12, f"{angle} -> {w}"


@pytest.mark.parametrize("axis", AXES[1:], ids=lambda a: np.array2string(a, precision=2))
def test_geomagnetic_rotation(axis: np.ndarray) -> None:
    rot = geomagnetic_rotation(axis)
    assert_allclose(rot @ rot.T, np.eye(3), atol=1e-14)
    assert_allclose(np.linalg.det(rot), 1.0, atol=1e-14)
    assert_allclose(rot @ (-axis), [0.0, 0.0, 1.0], atol=1e-14)  # magnetic north -> +Z_m


FORCE_FREE = [
    ("raising", (6878.0, 0.02, 30.0, 0.0, 30.0, 0.0)),
    ("landsat", (6961.0, 0.001, 98.2, 90.4, 4.7, 0.0)),
    ("retrograde-e0.1", (7000.0, 0.1, 160.0, 57.0, 115.0, 171.0)),
    ("circular", (6878.0, 0.0, 45.0, 10.0, 0.0, 0.0)),
    ("equatorial", (6878.0, 0.05, 0.0, 0.0, 40.0, 0.0)),
]


def _drift(plant: TetherPlant, el: np.ndarray) -> np.ndarray:
    f = plant.elements
    d = np.array([(f[0] - el[0]) / el[0], f[1] - el[1], f[2] - el[2], wrap_pi(f[3] - el[3]),
                  wrap_pi(f[4] - el[4])])
    if el[1] < 1e-4:
        d[4] = 0.0  # omega is a convention (0) for a circular orbit
    return d


@pytest.mark.parametrize("mode", ["step_sampled", "fly_law"])
@pytest.mark.parametrize("name,case", FORCE_FREE, ids=[c[0] for c in FORCE_FREE])
def test_zero_current_keeps_elements_for_100_orbits(name: str, case: tuple[float, ...],
                                                    mode: str) -> None:
    """With I = 0 the orbit is Keplerian; at a tight tolerance 100 orbits drift < 1e-9."""
    el = np.array([case[0], case[1], *(np.array(case[2:]) * DEG)])
    period = 2 * math.pi * math.sqrt(el[0] ** 3 / MU)
    plant = TetherPlant(el, Vehicle(), rtol=1e-13, atol=1e-13)
    for _ in range(10):
        if mode == "step_sampled":
            plant.step_sampled(10 * period, 0.0)
        else:
            plant.fly_law(10 * period, np.zeros(5))
    drift = _drift(plant, el)
    case_id = f"{name} {mode} drift [a/a, e, i, Omega, omega] = {drift}"
    assert np.all(np.isfinite(drift)), case_id
    assert_allclose(drift, 0.0, rtol=0, atol=1e-9, err_msg=case_id)


@pytest.mark.parametrize("name,case", FORCE_FREE, ids=[c[0] for c in FORCE_FREE])
def test_zero_current_default_tolerance(name: str, case: tuple[float, ...]) -> None:
    """At the plant's default tolerance (1e-10) the drift is the integrator's truncation error,
    which keeps the plane exact (no force) and in-plane elements within a few 1e-7."""
    el = np.array([case[0], case[1], *(np.array(case[2:]) * DEG)])
    period = 2 * math.pi * math.sqrt(el[0] ** 3 / MU)
    plant = TetherPlant(el, Vehicle())
    plant.step_sampled(100 * period, 0.0)
    drift = _drift(plant, el)
    case_id = f"{name} drift [a/a, e, i, Omega, omega] = {drift}"
    assert_allclose(drift[[2, 3]], 0.0, rtol=0, atol=1e-12, err_msg=case_id)
    assert_allclose(drift[[0, 1]], 0.0, rtol=0, atol=1e-8, err_msg=case_id)
    assert_allclose(drift[4], 0.0, rtol=0, atol=1e-6, err_msg=case_id)


@pytest.mark.parametrize("name,case", ROUND_TRIP, ids=[c[0] for c in ROUND_TRIP])
def test_law_angles_agree_with_elements(name: str, case: tuple[float, ...]) -> None:
    """The continuous law reads the angles of the elements (incl. the degenerate conventions):
    over a 1 us step the flown current is Eq. 11 at the element's nu and u = omega + nu."""
    a, e, inc, raan, argp, nu = case
    el = np.array([a, e, inc * DEG, raan * DEG, argp * DEG, nu * DEG])
    plant = TetherPlant(el, Vehicle())
    back = plant.elements
    u = back[4] + back[5]
    basis = [math.cos(back[5]), math.sin(back[5]), math.cos(2 * u), math.sin(2 * u)]
    for k, value in enumerate(basis):
        law = np.zeros(5)
        law[0], law[k + 1] = 2.0, 1.0  # 2 + basis_k > 0, so |I| = I
        probe = TetherPlant(el, Vehicle())
        stats = probe.fly_law(1e-6, law)
        assert_allclose(stats.max_abs_current_a, 2.0 + value, rtol=0, atol=1e-7,
                        err_msg=f"{name} basis {k + 1}")


@pytest.mark.parametrize("axis", AXES[1:], ids=lambda a: np.array2string(a, precision=2))
def test_plant_is_invariant_under_dipole_tilt(axis: np.ndarray) -> None:
    """Elements are geomagnetic: a rotated dipole with the same geomagnetic elements flies the
    same geomagnetic trajectory (rotational symmetry of Eqs. 3 and 17)."""
    el = np.array([6878.0, 0.02, 30 * DEG, 0.4, 30 * DEG, 0.0])
    law = np.array([1.0, -0.04, -0.02, -2.0, 0.5])  # |I| < 5 A: no clipping kinks
    period = 2 * math.pi * math.sqrt(el[0] ** 3 / MU)
    ref = TetherPlant(el, Vehicle(), rtol=1e-12, atol=1e-12)
    tilted = TetherPlant(el, Vehicle(), dipole_axis=tuple(axis), rtol=1e-12, atol=1e-12)
    assert_allclose(tilted.elements, ref.elements, rtol=1e-12, atol=1e-12)
    for plant in (ref, tilted):
        plant.fly_law(3 * period, law)
        plant.step_sampled(period, 2.5)
    rot = geomagnetic_rotation(axis)
    assert_allclose(rot @ tilted.state[:3], ref.state[:3], rtol=0, atol=1e-6, err_msg=str(axis))
    assert_allclose(tilted.elements[:3], ref.elements[:3], rtol=1e-10, err_msg=str(axis))
    # and the tilt matters physically: the same inertial state feels a different force
    r = tilted.state[:3]
    a_ref = tether_acceleration_km_s2(r, 1.0, 1000.0, 15.0, np.array([0.0, 0.0, -1.0]), MU_M)
    a_tilt = tether_acceleration_km_s2(r, 1.0, 1000.0, 15.0, axis, MU_M)
    assert np.linalg.norm(a_ref - a_tilt) > 1e-3 * np.linalg.norm(a_ref)


def _eq17_rhs(law: np.ndarray | None,
              current_a: float) -> Callable[[float, np.ndarray], np.ndarray]:
    """Eq. 17 with the tether force written out; the law's angles from the textbook conversion."""

    def rhs(_t: float, y: np.ndarray) -> np.ndarray:
        r, v = y[:3], y[3:]
        current = current_a
        if law is not None:
            el = _vallado_rv2coe(r, v)
            nu, u = el[5], el[4] + el[5]
            current = (law[0] + law[1] * math.cos(nu) + law[2] * math.sin(nu)
                       + law[3] * math.cos(2 * u) + law[4] * math.sin(2 * u))
        b_field = _dipole(r, np.array([0.0, 0.0, -1.0]))
        accel = 15.0 * current * np.cross(_unit(r), b_field) / 1000.0
        return np.concatenate([v, -MU * r / np.linalg.norm(r) ** 3 + accel])

    return rhs


@pytest.mark.parametrize("mode", ["sampled-3A", "continuous-law"])
def test_plant_matches_scipy_integration_of_eq17(mode: str) -> None:
    """The compiled DOP853 plant against scipy's solve_ivp on an independently written Eq. 17."""
    el = np.array([6878.0, 0.02, 30 * DEG, 0.4, 30 * DEG, 0.3])
    law = np.array([1.0, -0.04, -0.02, -2.0, 0.5])  # |I| < 5 A: the limit never clips
    duration = 3 * 2 * math.pi * math.sqrt(el[0] ** 3 / MU)
    plant = TetherPlant(el, Vehicle(), rtol=1e-12, atol=1e-12)
    if mode == "sampled-3A":
        plant.step_sampled(duration, 3.0)
        rhs = _eq17_rhs(None, 3.0)
    else:
        plant.fly_law(duration, law)
        rhs = _eq17_rhs(law, 0.0)
    r0, v0 = elements_to_cartesian(el, MU)
    sol = solve_ivp(rhs, (0.0, duration), np.concatenate([r0, v0]), method="DOP853",
                    rtol=1e-12, atol=1e-12)
    assert sol.success, sol.message
    assert_allclose(plant.state[:3], sol.y[:3, -1], rtol=0, atol=1e-7, err_msg=mode)
    assert_allclose(plant.state[3:], sol.y[3:, -1], rtol=0, atol=1e-10, err_msg=mode)
    # and the tether did something: the state is far from the force-free one
    kepler = TetherPlant(el, Vehicle(), rtol=1e-12, atol=1e-12)
    kepler.step_sampled(duration, 0.0)
    assert np.linalg.norm(kepler.state[:3] - plant.state[:3]) > 1.0, mode
