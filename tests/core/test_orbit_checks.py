"""The orbit checks (``edt_core.physics.orbit_checks``) and the numba core's parameter vector
(``edt_core.physics.model_vectors``) against values worked out by hand.

The perigee altitudes are r_p - R_E with r_p = a (1 - e) computed by hand; the boundaries are
exactly 100 km, e = 0 and the largest float below 1, inclination 0 and pi, and NaN or inf in each
field. The messages are the ones the scenario loader, the guidance's goals and the plant name.
"""

import math

import numpy as np
import pytest
from edt_core.guidance.onboard_model import PlantModel
from edt_core.physics.constants import R_EARTH_KM
from edt_core.physics.environment import Environment
from edt_core.physics.model_vectors import plant_params
from edt_core.physics.orbit_checks import (
    OrbitFields,
    orbit_problem,
    perigee_altitude_km,
    target_problem,
)
from edt_core.physics.plant import TetherPlant, Vehicle
from numpy.testing import assert_allclose, assert_array_equal

E_BELOW_1 = math.nextafter(1.0, 0.0)
PI_ABOVE = math.nextafter(math.pi, 4.0)
AT_100_KM = R_EARTH_KM + 100.0
INITIAL = OrbitFields(prefix="initial.")
PLANT = OrbitFields(prefix="initial_", inclination="inclination_deg")

# (case, a_km, e, perigee radius a (1 - e) by hand [km])
PERIGEES = [
    ("circular LEO", 6878.0, 0.0, 6878.0),
    ("paper's example", 6878.0, 0.02, 6740.44),
    ("e = 0.1", 7000.0, 0.1, 6300.0),
    ("e = 0.5", 13000.0, 0.5, 6500.0),
    ("GEO", 42164.0, 0.0, 42164.0),
]


@pytest.mark.parametrize("case,a_km,e,radius_km", PERIGEES, ids=[c[0] for c in PERIGEES])
def test_perigee_altitude_is_the_perigee_radius_less_the_earth_radius(case, a_km, e, radius_km) -> None:
    assert_allclose(perigee_altitude_km(a_km, e), radius_km - R_EARTH_KM, rtol=0.0, atol=1e-9, err_msg=case)


def _assert_problem(case: str, problem: str | None, start: str | None) -> None:
    """``problem`` is None if ``start`` is, else a line starting with ``start``."""
    if start is None:
        assert problem is None, f"{case}: {problem}"
    else:
        assert problem is not None and problem.startswith(start), f"{case}: {problem}"


# (case, a_km, e, inclination [rad], fields, the problem's start or None)
CASES = [
    ("perigee exactly 100 km, e = 0", AT_100_KM, 0.0, 0.5, INITIAL, None),
    ("perigee exactly 100 km, e = 0.5", 2.0 * AT_100_KM, 0.5, 0.5, INITIAL, None),
    ("perigee 1 mm below 100 km", AT_100_KM - 1e-6, 0.0, 0.5, INITIAL,
     "initial.a_km: perigee altitude 100.0 km is below 100 km"),
    ("paper's perigee -57.1 km", 6450.0, 0.02, 0.5, INITIAL,
     "initial.a_km: perigee altitude -57.1 km is below 100 km"),
    ("plant's perigee -57.1 km", 6450.0, 0.02, 0.5, PLANT,
     "initial_a_km: perigee altitude -57.1 km is below 100 km"),
    ("e = 0", 6878.0, 0.0, 0.5, INITIAL, None),
    ("e just below 1: the perigee is at the centre", 6878.0, E_BELOW_1, 0.5, INITIAL,
     "initial.a_km: perigee altitude -6378.1 km"),
    ("e = 1", 6878.0, 1.0, 0.5, INITIAL, "initial.e: must be in [0, 1), got 1.0"),
    ("e < 0", 6878.0, -0.1, 0.5, INITIAL, "initial.e: must be in [0, 1), got -0.1"),
    ("inclination 0", 6878.0, 0.02, 0.0, INITIAL, None),
    ("inclination pi", 6878.0, 0.02, math.pi, INITIAL, None),
    ("inclination above pi (deg field)", 6878.0, 0.02, PI_ABOVE, INITIAL,
     "initial.i_deg: must be in [0, 180], got 180.0"),
    ("inclination below 0 (plant)", 6878.0, 0.02, -0.1, PLANT,
     "initial_inclination_deg: must be in [0, 180], got -5.7"),
    ("a = 50000 km", 50000.0, 0.0, 0.5, INITIAL, None),
    ("a above 50000 km", 50000.5, 0.0, 0.5, INITIAL,
     "initial.a_km: semimajor axis 50000.5 km is above 50000 km"),
    ("a = 0", 0.0, 0.0, 0.5, INITIAL, "initial.a_km: must be > 0, got 0.0"),
    ("NaN a", math.nan, 0.02, 0.5, INITIAL, "initial.a_km: must be finite, got nan"),
    ("NaN e", 6878.0, math.nan, 0.5, INITIAL, "initial.e: must be finite, got nan"),
    ("NaN inclination", 6878.0, 0.02, math.nan, INITIAL, "initial.i_deg: must be finite, got nan"),
    ("inf a", math.inf, 0.02, 0.5, INITIAL, "initial.a_km: must be finite, got inf"),
]


@pytest.mark.parametrize("case,a_km,e,inclination_rad,fields,start", CASES, ids=[c[0] for c in CASES])
def test_orbit_problem(case, a_km, e, inclination_rad, fields, start) -> None:
    _assert_problem(case, orbit_problem(a_km, e, inclination_rad, fields), start)


# (case, target [a_km, e, i, Omega, omega], the goal's problem's start or None)
TARGETS = [
    ("reachable", [7078.0, 0.02, 0.5, 0.0, 0.0], None),
    ("e = 1", [7078.0, 1.0, 0.5, 0.0, 0.0], "e: target eccentricity must be in [0, 1), got 1.0"),
    ("perigee below 100 km", [6428.0, 0.02, 0.5, 0.0, 0.0],
     "a_km: target perigee altitude -78.7 km is below 100 km"),
    ("perigee exactly 100 km", [AT_100_KM, 0.0, 0.5, 0.0, 0.0], None),
    ("inclination above pi", [7078.0, 0.02, 3.5, 0.0, 0.0],
     "inclination_rad: target inclination must be in [0, pi], got 3.5"),
    ("NaN inclination", [7078.0, 0.02, math.nan, 0.0, 0.0], "inclination_rad: must be finite, got nan"),
    ("a above 50000 km", [60000.0, 0.0, 0.5, 0.0, 0.0], "a_km: target semimajor axis 60000 km is above"),
]


@pytest.mark.parametrize("case,target,start", TARGETS, ids=[c[0] for c in TARGETS])
def test_goal_target_problem(case, target, start) -> None:
    _assert_problem(case, target_problem(np.array(target)), start)


def test_scenario_target_problem_names_the_block_and_quotes_degrees() -> None:
    assert target_problem([7078.0, 1.0, 0.5], prefix="change.", inclination_field="i_deg") == \
        "change.e: target eccentricity must be in [0, 1), got 1.0"
    assert target_problem([7078.0, 0.02, math.radians(190.0)], prefix="target.", inclination_field="i_deg") \
        .startswith("target.i_deg: target inclination must be in [0, 180], got 190.0")


# (case, mass [kg], tether length [km], current limit [A], dipole axis, params by hand)
VECTORS = [
    ("paper's vehicle", 1000.0, 15.0, 5.0, (0.0, 0.0, -1.0),
     [398600.4418, 8.0e6, 15.0, 1000.0, 5.0, 0.0, 0.0, -1.0]),
    ("tilted axis, made unit", 500.0, 20.0, 2.0, (0.0, 3.0, 4.0),
     [398600.4418, 8.0e6, 20.0, 500.0, 2.0, 0.0, 0.6, 0.8]),
]


@pytest.mark.parametrize("case,mass_kg,length_km,limit_a,axis,expected", VECTORS, ids=[c[0] for c in VECTORS])
def test_plant_params_layout(case, mass_kg, length_km, limit_a, axis, expected) -> None:
    assert_allclose(plant_params(mass_kg, length_km, limit_a, axis), expected, rtol=1e-15, atol=0.0,
                    err_msg=case)


def test_plant_and_guidance_model_share_the_params() -> None:
    vehicle = Vehicle(1200.0, 12.0, 3.0)
    plant = TetherPlant(np.array([6878.0, 0.02, 0.5, 0.0, 0.5, 0.0]), vehicle)
    model = PlantModel.build(Environment(), vehicle.mass_kg, vehicle.tether_length_km,
                             vehicle.current_limit_a, vehicle.resistance_ohm, vehicle.power_limit_w)
    expected = plant_params(1200.0, 12.0, 3.0)
    assert_array_equal(plant.params, expected)
    assert_array_equal(model.params, expected)
