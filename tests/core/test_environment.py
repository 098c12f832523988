"""The realistic plant's environment: J2 gravity, the geomagnetic field models, the motional EMF
and the current/power clipping.

Truths: the first-order J2 secular rates in closed form (Vallado 9.41) against a flight of the
plant with J2 and I = 0, its elements averaged over one orbit in time at both ends; the ``ppigrf``
package's own evaluation of IGRF-14 (``igrf_gc``, spherical components) at points and times; the
dipole written out from the degree-1 Gauss coefficients; the EMF of a circular equatorial orbit by
hand; and the clipping checked on a fine grid against the two limits written out here.
"""

import datetime as dt
import math

import numpy as np
import ppigrf
import pytest
from edt_core.physics import geomagnetic_field as gf
from edt_core.physics.elements import elements_from_degrees, elements_to_cartesian
from edt_core.physics.environment import (
    ENV_COEFFS,
    Environment,
    emf_and_field,
    environment_array,
    field_t,
)
from edt_core.physics.gravity import j2_secular_rates
from edt_core.physics.plant import TetherPlant, Vehicle
from edt_core.physics.tether_circuit import (
    BOUND_CURRENT,
    BOUND_NONE,
    BOUND_POWER,
    clip_current,
    default_tether_resistance_ohm,
    motional_emf_v,
    supply_power_w,
)
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from support.constants import MU, R_J2_KM
from support.j2_rates import SOLAR_YEAR_S, apsidal_rate, nodal_rate

EPOCH = dt.datetime(2003, 1, 1)
PARAMS = np.array([MU, 8.0e6, 15.0, 1000.0, 5.0, 0.0, 0.0, -1.0])


def _orbit_mean(plant: TetherPlant, samples: int = 720) -> np.ndarray:
    """[a, e, i, Omega, omega] averaged in time over one period (angles unwrapped), at 0 A."""
    period = 2.0 * math.pi * math.sqrt(plant.elements[0] ** 3 / MU)
    rows = []
    for _ in range(samples):
        rows.append(plant.elements[:5].copy())
        plant.step_sampled(period / samples, 0.0)
    rows = np.array(rows)
    rows[:, 3] = np.unwrap(rows[:, 3])
    rows[:, 4] = np.unwrap(rows[:, 4])
    return rows.mean(axis=0)


@pytest.mark.parametrize("case", [(6878.0, 0.05, 30.0), (6961.0, 0.05, 98.2), (7500.0, 0.1, 63.0),
                                  (7000.0, 0.08, 140.0)], ids=str)
def test_j2_secular_rates_against_closed_form(case: tuple[float, float, float]) -> None:
    a, e, i_deg = case
    plant = TetherPlant(elements_from_degrees(a, e, i_deg, 40.0, 70.0, 0.0),
                        environment=Environment(gravity="j2"))
    mean0 = _orbit_mean(plant)
    t0 = plant.t_s
    plant.step_sampled(3.0 * 86400.0, 0.0)
    mean1 = _orbit_mean(plant)
    elapsed = plant.t_s - t0
    raan_rate = (mean1[3] - mean0[3]) / elapsed
    argp_rate = (mean1[4] - mean0[4]) / elapsed
    ref = 0.5 * (mean0 + mean1)
    raan_cf, argp_cf = nodal_rate(ref[0], ref[1], ref[2]), apsidal_rate(ref[0], ref[1], ref[2])
    case_text = f"{case}: dOmega {raan_rate:.6e} vs {raan_cf:.6e}, domega {argp_rate:.6e} vs {argp_cf:.6e}"
    assert abs(raan_rate / raan_cf - 1.0) < 0.01, case_text
    if abs(argp_cf) > 1e-8:
        assert abs(argp_rate / argp_cf - 1.0) < 0.01, case_text
    # a and e have no secular J2 rate
    assert abs(mean1[0] - mean0[0]) < 0.05, case_text
    assert abs(mean1[1] - mean0[1]) < 2e-4, case_text


def test_j2_changes_nothing_without_it() -> None:
    el = elements_from_degrees(6878.0, 0.02, 30.0, 0.0, 30.0, 0.0)
    paper = TetherPlant(el, Vehicle())
    default = TetherPlant(el, Vehicle(), environment=Environment())
    assert default.env.size == 1
    for plant in (paper, default):
        plant.fly_law(20000.0, np.array([1.5, 0.1, -0.2, 0.4, 0.3]))
    assert np.array_equal(paper.state, default.state)


def test_realistic_path_with_ideal_physics_matches_the_paper_path() -> None:
    """The environment right-hand side with point gravity and the aligned dipole is the paper's."""
    el = elements_from_degrees(6878.0, 0.02, 30.0, 0.0, 30.0, 0.0)
    paper = TetherPlant(el, Vehicle())
    realistic = TetherPlant(el, Vehicle())
    realistic.env = environment_array(Environment(), force_realistic=True)
    law = np.array([1.5, 0.1, -0.2, 0.4, 0.3])
    paper.fly_law(20000.0, law)
    realistic.fly_law(20000.0, law)
    assert_allclose(realistic.state[:3], paper.state[:3], rtol=0, atol=1e-8)


POINTS = [(7000.0, 60.0, 30.0), (6500.0, 5.0, -100.0), (8000.0, 170.0, 200.0), (6371.2, 90.0, 0.0),
          (6961.0, 98.2, 123.4), (7200.0, 0.5, 10.0), (6800.0, 179.5, -45.0)]


def _spherical_basis(theta: float, phi: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    e_r = np.array([math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), math.cos(theta)])
    e_t = np.array([math.cos(theta) * math.cos(phi), math.cos(theta) * math.sin(phi), -math.sin(theta)])
    e_p = np.array([-math.sin(phi), math.cos(phi), 0.0])
    return e_r, e_t, e_p


@pytest.mark.parametrize("degree", [1, 4, 13])
@pytest.mark.parametrize("t_s", [0.0, 5000.0, 3.0e6])
def test_igrf_against_ppigrf(degree: int, t_s: float) -> None:
    """field_t (ECI, with Earth rotation) against ppigrf.igrf_gc at the Earth-fixed point."""
    env = environment_array(Environment(field="igrf", igrf_degree=degree))
    theta_g = gf.gmst_rad(EPOCH) + gf.OMEGA_EARTH_RAD_S * t_s
    date = EPOCH  # the coefficients are those of the epoch, held over the transfer
    for r, colat, lon in POINTS:
        br, bt, bp = (float(x[0]) for x in ppigrf.igrf_gc(r, colat, lon, date, max_degree=degree))
        theta, phi = math.radians(colat), math.radians(lon + math.degrees(theta_g))
        e_r, e_t, e_p = _spherical_basis(theta, phi)
        b = np.array(field_t(*(r * e_r), t_s, PARAMS, env)) / gf.NT_TO_T
        where = f"r={r} colat={colat} lon={lon} t={t_s} degree={degree}"
        assert_allclose([b @ e_r, b @ e_t, b @ e_p], [br, bt, bp], rtol=0, atol=1e-7, err_msg=where)


def test_igrf_reference_values() -> None:
    """The IGRF-14 dipole at 2003.0 interpolated between the 2000 and 2005 DGRF (IGRF-14 tables)."""
    g, h = gf.igrf_coefficients_nt(EPOCH)
    frac = (EPOCH - dt.datetime(2000, 1, 1)).total_seconds() / (
        dt.datetime(2005, 1, 1) - dt.datetime(2000, 1, 1)).total_seconds()
    assert_allclose(g[1, 0], -29619.4 + frac * (-29554.63 + 29619.4), rtol=0, atol=1e-9)
    assert_allclose(g[1, 1], -1728.2 + frac * (-1669.05 + 1728.2), rtol=0, atol=1e-9)
    assert_allclose(h[1, 1], 5186.1 + frac * (5077.99 - 5186.1), rtol=0, atol=1e-9)


def test_igrf_degree_one_is_a_dipole() -> None:
    env = environment_array(Environment(field="igrf", igrf_degree=1))
    g, h = gf.igrf_coefficients_nt(EPOCH)
    moment = np.array([g[1, 1], h[1, 1], g[1, 0]]) * gf.IGRF_REFERENCE_RADIUS_KM**3  # nT km^3, ECEF
    for r, colat, lon in POINTS:
        theta, phi = math.radians(colat), math.radians(lon)
        pos = r * _spherical_basis(theta, phi)[0]
        rn = np.linalg.norm(pos)
        e_r = pos / rn
        expected = (3.0 * (moment @ e_r) * e_r - moment) / rn**3 * gf.NT_TO_T
        theta_g = gf.gmst_rad(EPOCH)
        rot = np.array([[math.cos(theta_g), -math.sin(theta_g), 0.0],
                        [math.sin(theta_g), math.cos(theta_g), 0.0], [0.0, 0.0, 1.0]])
        got = rot.T @ np.array(field_t(*(rot @ pos), 0.0, PARAMS, env))
        assert_allclose(got, expected, rtol=1e-12, atol=1e-20)


def test_tilted_dipole_limits() -> None:
    """Tilt 0 is the paper's field; a 90 deg tilt at longitude 0 points e_m along -x_ECEF."""
    aligned = environment_array(Environment(), force_realistic=True)
    tilt0 = environment_array(Environment(field="tilted_dipole", tilt_deg=0.0, longitude_deg=77.0))
    pos = np.array([1000.0, -5000.0, 4500.0])
    for t_s in (0.0, 12345.0):
        assert_allclose(field_t(*pos, t_s, PARAMS, tilt0), field_t(*pos, t_s, PARAMS, aligned),
                        rtol=1e-14, atol=1e-22)
    env = environment_array(Environment(field="tilted_dipole", tilt_deg=90.0, longitude_deg=0.0))
    theta = gf.gmst_rad(EPOCH)
    e_m = -np.array([math.cos(theta), math.sin(theta), 0.0])
    rn = np.linalg.norm(pos)
    expected = 8e6 / rn**3 * (e_m - 3.0 * (e_m @ pos / rn) * pos / rn)
    assert_allclose(field_t(*pos, 0.0, PARAMS, env), expected, rtol=1e-12)


def test_gmst_reference() -> None:
    """GMST at 2000-01-01 12:00 UT1 is 280.46061837 deg (IAU 1982)."""
    assert_allclose(math.degrees(gf.gmst_rad(dt.datetime(2000, 1, 1, 12))), 280.46061837, atol=1e-8)


@pytest.mark.parametrize("plasma", ["inertial", "corotating"])
def test_emf_circular_equatorial_by_hand(plasma: str) -> None:
    """Paper field at the equator: B = -mu_m / r^3 Z; v x B = -v B0 e_r: V_emf = -L v_rel B0 < 0.

    Prograde, so a positive (thrusting, in the paper's field) current runs against the EMF and
    costs power; the Earth's real field (IGRF) has the opposite polarity and sign of the EMF.
    """
    r = 6878.0
    plant = TetherPlant(np.array([r, 0.0, 0.0, 0.0, 0.0, 0.0]), Vehicle(),
                        environment=Environment(plasma=plasma))
    v = math.sqrt(MU / r)
    v_rel = v - (gf.OMEGA_EARTH_RAD_S * r if plasma == "corotating" else 0.0)
    b0 = 8e6 / r**3
    expected = -15.0 * 1e3 * (v_rel * 1e3) * b0
    assert_allclose(plant.emf_v(), expected, rtol=1e-12)
    if plasma == "inertial":
        assert_allclose(expected, -2807.58, atol=0.01)  # 15 km x 7.6127 km/s x 24.587 uT
    # P = I (I R - V): +5 A against the EMF, 280 ohm: 25 * 280 + 5 * |V|
    assert_allclose(supply_power_w(5.0, expected, 280.0), 7000.0 - 5.0 * expected, rtol=1e-14)
    igrf = TetherPlant(np.array([r, 0.0, 0.0, 0.0, 0.0, 0.0]), Vehicle(),
                       environment=Environment(field="igrf", igrf_degree=1, plasma=plasma))
    assert igrf.emf_v() > 0.0  # the Earth's field: the EMF drives an upward current


def test_motional_emf_direct() -> None:
    rng = np.random.default_rng(1)
    for _ in range(20):
        r = rng.normal(size=3) * 4000.0 + np.array([7000.0, 0.0, 0.0])
        v = rng.normal(size=3) * 4.0
        b = rng.normal(size=3) * 3e-5
        w = 7.292115e-5
        v_rel = v - np.cross([0.0, 0.0, w], r)
        expected = 15.0e3 * np.dot(np.cross(v_rel * 1e3, b), r / np.linalg.norm(r))
        assert_allclose(motional_emf_v(*r, *v, *b, 15.0, w), expected, rtol=1e-10)


def test_default_resistance() -> None:
    assert_allclose(default_tether_resistance_ohm(15.0), 280.0, rtol=1e-12)
    assert_allclose(Vehicle().resistance_ohm, 280.0, rtol=1e-12)


@pytest.mark.parametrize("resistance", [0.0, 50.0, 280.0, 2000.0])
@pytest.mark.parametrize("power_limit", [0.0, 100.0, 2000.0, 5000.0, math.inf])
def test_clipping_never_exceeds_either_limit(resistance: float, power_limit: float) -> None:
    limit = 5.0
    for emf in np.linspace(-6000.0, 6000.0, 241):
        for command in np.linspace(-12.0, 12.0, 481):
            current, bound = clip_current(command, emf, resistance, limit, power_limit)
            where = f"V={emf} R={resistance} P={power_limit} I_cmd={command} -> {current} ({bound})"
            assert abs(current) <= limit, where
            power = supply_power_w(current, emf, resistance)
            assert power <= power_limit, where
            feasible = abs(command) <= limit and supply_power_w(command, emf, resistance) <= power_limit
            if bound == BOUND_NONE:
                assert current == command, where
            else:
                assert not feasible or abs(current - command) < 1e-9 * max(1.0, abs(command)), where
                assert abs(current) <= abs(command), where  # clipped towards zero
                assert current * command >= 0.0, where
                if bound == BOUND_CURRENT:
                    assert abs(current) == limit, where
                else:
                    assert bound == BOUND_POWER, where
                    scale = abs(emf * current) + resistance * current**2 + power_limit
                    assert power >= power_limit - 1e-9 * scale, where


@settings(max_examples=300, deadline=None)
@given(st.floats(-1e4, 1e4), st.floats(0.0, 1e4), st.floats(0.01, 100.0), st.floats(0.0, 1e5),
       st.floats(-1e3, 1e3))
def test_clipping_property(emf: float, resistance: float, limit: float, power_limit: float,
                           command: float) -> None:
    current, _ = clip_current(command, emf, resistance, limit, power_limit)
    assert abs(current) <= limit
    assert supply_power_w(current, emf, resistance) <= power_limit
    assert abs(current) <= abs(command) and current * command >= 0.0


def test_continuous_power_limit_in_the_plant() -> None:
    """fly_law with a power limit: every right-hand-side evaluation's current is within it."""
    el = elements_from_degrees(6878.0, 0.02, 30.0, 0.0, 30.0, 0.0)
    vehicle = Vehicle(power_limit_w=2000.0)
    plant = TetherPlant(el, vehicle, environment=Environment(plasma="corotating"))
    law = np.array([5.0, 0.0, 0.0, 0.0, 0.0])
    period = 2.0 * math.pi * math.sqrt(el[0] ** 3 / MU)
    a0 = plant.elements[0]
    powers = []
    for _ in range(200):
        plant.fly_law(period / 200, law)
        emf = plant.emf_v()
        current, bound = clip_current(5.0, emf, vehicle.resistance_ohm, 5.0, 2000.0)
        assert bound == BOUND_POWER
        powers.append(supply_power_w(current, emf, vehicle.resistance_ohm))
    assert max(powers) <= 2000.0
    gain = plant.elements[0] - a0
    unlimited = TetherPlant(el, Vehicle(), environment=Environment(plasma="corotating"))
    unlimited.fly_law(period, law)
    assert 0.0 < gain < 0.5 * (unlimited.elements[0] - a0)


def test_emf_and_field_layout() -> None:
    env = environment_array(Environment(field="igrf"))
    assert env[ENV_COEFFS] == 0.0  # g'_00 is unused
    r, v = elements_to_cartesian(elements_from_degrees(6961.0, 0.001, 98.2, 90.4, 4.7, 0.0), MU)
    emf, *b = emf_and_field(np.concatenate([r, v]), 0.0, PARAMS, env)
    assert 1e-5 < np.linalg.norm(b) < 6e-5
    assert abs(emf) < 15.0 * 7.6 * 6e-5 * 1e6


@pytest.mark.parametrize("case", [(6878.0, 0.02, 30.0), (7081.0, 0.0009, 98.14), (7500.0, 0.1, 63.4349),
                                  (7000.0, 0.08, 140.0)], ids=str)
def test_j2_secular_rates_are_the_closed_form(case: tuple[float, float, float]) -> None:
    a, e, i_deg = case
    raan_rate, argp_rate, _ = j2_secular_rates(a, e, math.radians(i_deg), MU)
    assert_allclose(raan_rate, nodal_rate(a, e, math.radians(i_deg)), rtol=1e-13)
    assert_allclose(argp_rate, apsidal_rate(a, e, math.radians(i_deg)), rtol=1e-13,
                    atol=1e-13 * abs(raan_rate))  # the critical inclination: no apsidal rate


def test_j2_makes_landsat_sun_synchronous() -> None:
    """Landsat 7 and 8 fly a sun-synchronous orbit 705 km up (circular) at 98.2 deg: with the
    code's J2 and reference radius the node turns once in a tropical year (to 0.5 %, the
    published inclination's rounding)."""
    raan_rate, _, _ = j2_secular_rates(R_J2_KM + 705.0, 0.0, math.radians(98.2), MU)
    assert abs(raan_rate * SOLAR_YEAR_S / (2.0 * math.pi) - 1.0) < 0.005
