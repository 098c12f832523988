"""The realistic mode end to end: scenario keys, the field-aware matrix, mean elements, the
environment-aware guidance and the power limit in flight.

Truths: the orbit average of the Gauss equations (``support.gauss_quadrature``: the numerical average
at the paper's dipole must equal it); the
plant flown with a constant law (the numerical average must predict its mean-element change) and
with a clipped, power-limited one (so must the clipped average); the target orbit's first-order J2
drift written out in closed form (also for a target given at its own epoch); the limits written out
(|I| <= I_limit, I (I R - V) <= P_max) checked on every control step of a flight; the issue's goals
for the final mean elements.
"""

import dataclasses
import math

import numpy as np
import pytest
from edt_core.guidance.aware.options import AwareOptions
from edt_core.guidance.aware.power_overdrive import ClippedAverage, density_grid
from edt_core.guidance.aware.schedule import plan_aware
from edt_core.guidance.onboard_model import MovingTarget, PlantModel
from edt_core.physics.elements import elements_from_degrees
from edt_core.physics.environment import Environment, environment_array
from edt_core.physics.mean_elements import mean_elements, mean_elements_under_law
from edt_core.physics.numerical_average import averaged_matrix_numeric
from edt_core.physics.plant import TetherPlant, Vehicle
from edt_core.physics.tether_circuit import current_band_on_a, supply_power_w
from edt_tools.flight.engine import fly
from edt_tools.inputs.scenario import ScenarioError, load_scenario, scenario_from_dict
from numpy.testing import assert_allclose
from support.constants import MU
from support.gauss_quadrature import orbit_averaged_rates, row_scale
from support.j2_rates import apsidal_rate, nodal_rate

PARAMS = np.array([MU, 8.0e6, 15.0, 1000.0, 5.0, 0.0, 0.0, -1.0])
BASE = {"initial": {"a_km": 6878, "e": 0.02, "i_deg": 30, "raan_deg": 0, "argp_deg": 30},
        "change": {"a_km": 200}}


@pytest.mark.parametrize("case", [(6878.0, 0.02, 30.0, 30.0), (6961.0, 0.001, 98.2, 4.7),
                                  (7200.0, 0.15, 63.0, 200.0)], ids=str)
def test_numerical_average_is_the_exact_matrix_for_the_paper_dipole(case: tuple) -> None:
    a, e, i_deg, w_deg = case
    env = environment_array(Environment(), force_realistic=True)
    el = np.array([a, e, math.radians(i_deg), 0.7, math.radians(w_deg)])
    got = averaged_matrix_numeric(el, 0.0, PARAMS, env, 192, 1)
    truth = orbit_averaged_rates(a, e, el[2], el[4], 1000.0, 15.0, el[3])
    scale = row_scale(truth)
    assert_allclose(got / scale, truth / scale, rtol=0, atol=1e-12)


@pytest.mark.parametrize("field", ["igrf", "tilted_dipole"])
def test_numerical_average_predicts_the_plant(field: str) -> None:
    """A constant law flown 2 days on the realistic plant: mean change = A X t (1 % of the largest)."""
    env = Environment(gravity="j2", field=field, tilt_deg=11.0, longitude_deg=-70.0) \
        if field == "tilted_dipole" else Environment(gravity="j2", field=field)
    plant = TetherPlant(elements_from_degrees(6878.0, 0.02, 30.0, 10.0, 30.0, 0.0), Vehicle(),
                        environment=env)
    x = np.array([1.5, 0.0, 0.0, 2.0, 1.0])
    m0 = mean_elements(plant.state, 0.0, plant.params, plant.circuit_env)
    duration = 2.0 * 86400.0
    plant.fly_law(duration, x)
    m1 = mean_elements(plant.state, plant.t_s, plant.params, plant.circuit_env)
    mid = 0.5 * (m0 + m1)
    matrix = averaged_matrix_numeric(mid[:5], 0.5 * duration, plant.params, plant.circuit_env, 96, 16)
    predicted = matrix @ x * duration
    assert abs((m1[0] - m0[0]) / predicted[0] - 1.0) < 0.01
    assert abs((m1[2] - m0[2]) / predicted[3] - 1.0) < 0.01


def test_igrf_reverses_the_paper_polarity() -> None:
    """The Earth's field points north at the equator, the paper's dipole south: A changes sign."""
    el = np.array([6878.0, 0.02, math.radians(30.0), 0.0, math.radians(30.0)])
    paper = averaged_matrix_numeric(el, 0.0, PARAMS, environment_array(Environment(), force_realistic=True),
                                    96, 1)
    igrf = averaged_matrix_numeric(el, 0.0, PARAMS, environment_array(Environment(field="igrf")), 96, 16)
    assert igrf[0, 0] / paper[0, 0] < -0.9


def test_mean_elements_without_force_are_constant_and_under_a_law_continuous() -> None:
    plant = TetherPlant(elements_from_degrees(6961.0, 0.001, 98.2, 90.4, 4.7, 0.0), Vehicle(),
                        environment=Environment(gravity="j2"))
    means = []
    for _ in range(4):
        means.append(mean_elements(plant.state, plant.t_s, plant.params, plant.circuit_env))
        plant.step_sampled(1234.0, 0.0)
    means = np.array(means)
    assert np.ptp(means[:, 0]) < 2e-3  # J2's short-period a (several km) averaged out
    assert np.ptp(means[:, 2]) < 1e-7
    law = np.array([0.0, 0.0, 0.0, 0.0, 4.0, 0.0, 0.0])
    under = [mean_elements_under_law(plant.state, plant.t_s, plant.params, plant.circuit_env, law)]
    for _ in range(3):
        plant.fly_law_mean_perigee(1234.0, law[:5], 0.0, 0.0, 0.0)
        under.append(mean_elements_under_law(plant.state, plant.t_s, plant.params, plant.circuit_env, law))
    steps = np.diff(np.array(under)[:, 0])
    assert np.ptp(steps) < 5e-3  # smooth: the law's short-period response is not in the mean


def test_moving_target_drifts_at_its_j2_rates() -> None:
    plant = TetherPlant(elements_from_degrees(7081.0, 0.0009, 98.14, 81.5, 34.0, 0.0),
                        environment=Environment(gravity="j2"))
    target = MovingTarget(np.array([7081.0, 0.0009, math.radians(98.14), math.radians(81.5),
                                    math.radians(34.0)]))
    model = PlantModel.of(plant)
    day = target.at(86400.0, model)
    orbit = (7081.0, 0.0009, math.radians(98.14))
    raan_rate, argp_rate = nodal_rate(*orbit), apsidal_rate(*orbit)
    assert_allclose(day[3], (math.radians(81.5) + raan_rate * 86400.0) % (2 * math.pi), rtol=0, atol=1e-12)
    assert_allclose(day[4], (math.radians(34.0) + argp_rate * 86400.0) % (2 * math.pi), rtol=0, atol=1e-12)
    assert 0.9 < math.degrees(raan_rate) * 86400.0 < 1.1  # about sun-synchronous (0.986 deg/day)


def test_scenario_environment_keys() -> None:
    sc = scenario_from_dict({**BASE, "environment": {"gravity": "j2", "field": "igrf", "igrf_degree": 8,
                                                     "epoch_utc": "2010-06-01T12:00:00Z",
                                                     "plasma": "corotating"},
                             "vehicle": {"tether_resistance_ohm": 100.0, "power_limit_W": 2000},
                             "guidance": {"free": ["argp", "raan"]}})
    assert sc.environment == Environment(gravity="j2", field="igrf", igrf_degree=8,
                                         epoch_utc="2010-06-01T12:00:00Z", plasma="corotating")
    assert sc.vehicle.resistance_ohm == 100.0 and sc.vehicle.power_limit_w == 2000.0
    assert sc.free == ("argp", "raan")
    assert sc.is_realistic
    paper = scenario_from_dict(BASE)
    assert paper.environment.is_ideal and not paper.is_realistic
    assert paper.vehicle.power_limit_w == math.inf and paper.vehicle.resistance_ohm == pytest.approx(280.0)


@pytest.mark.parametrize(("patch", "field"), [
    ({"environment": {"gravity": "j3"}}, "environment.gravity"),
    ({"environment": {"field": "igrf", "igrf_degree": 14}}, "environment.igrf_degree"),
    ({"environment": {"field": "igrf", "tilt_deg": 3}}, "environment.tilt_deg"),
    ({"environment": {"field": "tilted_dipole", "tilt_deg": 200}}, "environment.tilt_deg"),
    ({"environment": {"epoch_utc": "2003-01-01"}}, "environment.epoch_utc"),
    ({"environment": {"field": "igrf", "epoch_utc": "1850-01-01T00:00:00Z"}}, "environment.epoch_utc"),
    ({"environment": {"plasma": "solar"}}, "environment.plasma"),
    ({"environment": {"wind": 1}}, "environment.wind"),
    ({"environment": [1]}, "environment"),
    ({"vehicle": {"power_limit_W": 0}}, "vehicle.power_limit_W"),
    ({"vehicle": {"power_limit_W": "5kW"}}, "vehicle.power_limit_W"),
    ({"vehicle": {"tether_resistance_ohm": -1}}, "vehicle.tether_resistance_ohm"),
    ({"guidance": {"free": ["nu"]}}, "guidance.free"),
    ({"guidance": {"free": "argp"}}, "guidance.free"),
])
def test_scenario_errors_name_the_field(patch: dict, field: str) -> None:
    with pytest.raises(ScenarioError) as err:
        scenario_from_dict({**BASE, **patch})
    assert str(err.value).startswith(field), str(err.value)


@pytest.mark.parametrize("name", ["landsat_realistic", "landsat_realistic_5kw", "orbit_raising_realistic",
                                  "orbit_raising_realistic_2kw", "inclination_change_realistic",
                                  "inclination_change_realistic_2kw"])
def test_shipped_realistic_scenarios(name: str) -> None:
    sc = load_scenario(name)
    assert sc.environment == Environment(gravity="j2", field="igrf", igrf_degree=13,
                                         epoch_utc="2003-01-01T00:00:00Z", plasma="corotating")
    assert sc.vehicle.resistance_ohm == 280.0
    limits = {"5kw": 5000.0, "2kw": 2000.0}
    assert sc.vehicle.power_limit_w == limits.get(name[-3:], math.inf)
    assert sc.free == (() if name.startswith("landsat") else ("argp", "raan"))
    assert sc.options.mode == "precise"


def _errors_deg(result) -> dict[str, float]:
    return result.extra_json()["mean_error"]


def _with_phase(sc, nu0_deg: float):
    initial = sc.initial.copy()
    initial[5] = math.radians(nu0_deg)
    return dataclasses.replace(sc, initial=initial)


def _assert_goals(err: dict[str, float], targeted: tuple[str, ...]) -> None:
    """The issue's goals for the final mean elements: 0.01 km, 1e-5, 0.01 deg in omega, 1e-4 deg in
    i and Omega (the angles only where targeted)."""
    assert abs(err["a_km"]) < 0.01, err
    assert abs(err["e"]) < 1e-5, err
    assert abs(err["i_deg"]) < 1e-4, err
    if "raan" in targeted:
        assert abs(err["raan_deg"]) < 1e-4, err
    if "argp" in targeted:
        assert abs(err["argp_deg"]) < 0.01, err


@pytest.mark.parametrize("nu0_deg", [0.0, 137.0, 251.0])
def test_realistic_orbit_raising_goals_at_several_start_phases(nu0_deg: float) -> None:
    """Mean a, e and i on target (omega, Omega free); measured 72-81 h (65.5 h planned at the
    limit plus the shot trims)."""
    result = fly(_with_phase(load_scenario("orbit_raising_realistic"), nu0_deg))
    _assert_goals(_errors_deg(result), ())
    assert 60.0 * 3600 < result.flight_time_s < 100.0 * 3600


LANDSAT_5_EPOCH = "2002-12-02T06:00:00Z"
"""A target epoch 29.75 days before the scenario's (2003-01-01T00:00:00Z)."""
LANDSAT_5_EPOCH_OFFSET_S = -29.75 * 86400.0


def _landsat_with_target_at_its_own_epoch():
    """``landsat_realistic`` with the Landsat-5 orbit given at ``LANDSAT_5_EPOCH``: its elements
    there are the shipped target (at the scenario's epoch) moved back by the closed-form rates."""
    sc = load_scenario("landsat_realistic")
    tgt = np.array(sc.target.elements, dtype=float)
    raan_rate, argp_rate = nodal_rate(*tgt[:3]), apsidal_rate(*tgt[:3])
    at_epoch = tgt.copy()
    at_epoch[3] += raan_rate * LANDSAT_5_EPOCH_OFFSET_S
    at_epoch[4] += argp_rate * LANDSAT_5_EPOCH_OFFSET_S
    data = {"name": "landsat_target_epoch",
            "vehicle": {"mass_kg": 1000, "tether_length_km": 15, "current_limit_A": 5,
                        "tether_resistance_ohm": 280},
            "initial": dict(zip(("a_km", "e", "i_deg", "raan_deg", "argp_deg", "nu_deg"),
                                sc.initial_deg, strict=True)),
            "target": {"a_km": float(at_epoch[0]), "e": float(at_epoch[1]),
                       "i_deg": math.degrees(at_epoch[2]), "raan_deg": math.degrees(at_epoch[3]),
                       "argp_deg": math.degrees(at_epoch[4]), "epoch_utc": LANDSAT_5_EPOCH},
            "environment": {"gravity": "j2", "field": "igrf", "igrf_degree": 13,
                            "epoch_utc": "2003-01-01T00:00:00Z", "plasma": "corotating"},
            "guidance": {"segments": 5, "mode": "precise"}}
    return scenario_from_dict(data), at_epoch


def test_target_at_its_own_epoch_moves_with_the_closed_form_j2_rates() -> None:
    sc, at_epoch = _landsat_with_target_at_its_own_epoch()
    assert sc.target_epoch_utc == LANDSAT_5_EPOCH
    assert_allclose(sc.target_at_epoch, at_epoch, rtol=1e-13)
    raan_rate, argp_rate = nodal_rate(*at_epoch[:3]), apsidal_rate(*at_epoch[:3])
    plant = TetherPlant(sc.initial, sc.vehicle, environment=sc.environment)
    model = PlantModel.of(plant)
    target = MovingTarget(np.asarray(sc.target.elements, dtype=float))
    for t_s in (0.0, 10.0 * 86400.0, 51.3 * 86400.0):
        got = target.at(t_s, model)
        dt = t_s - LANDSAT_5_EPOCH_OFFSET_S
        assert_allclose(got[:3], at_epoch[:3], rtol=1e-15)
        for k, rate in ((3, raan_rate), (4, argp_rate)):
            assert abs(math.remainder(got[k] - (at_epoch[k] + rate * dt), 2.0 * math.pi)) < 1e-12
    # a month of drift is visible: about 0.99 deg/day of Omega, -3.1 deg/day of omega at Landsat
    assert 25.0 < math.degrees(raan_rate) * -LANDSAT_5_EPOCH_OFFSET_S < 35.0
    # without J2 the orbit does not drift: the elements as given
    no_j2 = scenario_from_dict({"initial": BASE["initial"],
                                "target": {"a_km": 7078, "epoch_utc": "2002-01-01T00:00:00Z"}})
    assert_allclose(no_j2.target.elements, no_j2.target_at_epoch, rtol=0, atol=0)


@pytest.mark.parametrize(("epoch", "message"), [("2002-12-01", "target.epoch_utc: must give the time zone"),
                                                (20021201, "target.epoch_utc: must be an ISO-8601")])
def test_target_epoch_errors_name_the_field(epoch, message: str) -> None:
    with pytest.raises(ScenarioError) as err:
        scenario_from_dict({"initial": BASE["initial"], "target": {"a_km": 7078, "epoch_utc": epoch}})
    assert str(err.value).startswith(message), str(err.value)
    with pytest.raises(ScenarioError) as err:
        scenario_from_dict({**BASE, "change": {"a_km": 1, "epoch_utc": "2003-01-01T00:00:00Z"}})
    assert str(err.value).startswith("change.epoch_utc: unknown key"), str(err.value)


@pytest.mark.parametrize("nu0_deg", [0.0, 137.0])
def test_realistic_landsat_rendezvous_goals_at_several_start_phases(nu0_deg: float) -> None:
    """The J2-drifting Landsat-5 orbit reached within the goals in all five mean elements, in
    about 1,230 h (issue; measured 1210-1232 h). At 137 deg the target is given at its own epoch a
    month earlier, and the errors are taken against the closed-form propagation of it."""
    if nu0_deg == 0.0:
        sc = load_scenario("landsat_realistic")
        result = fly(sc)
        err = _errors_deg(result)
    else:
        sc, at_epoch = _landsat_with_target_at_its_own_epoch()
        result = fly(_with_phase(sc, nu0_deg))
        raan_rate, argp_rate = nodal_rate(*at_epoch[:3]), apsidal_rate(*at_epoch[:3])
        dt = result.flight_time_s - LANDSAT_5_EPOCH_OFFSET_S
        goal = at_epoch + np.array([0.0, 0.0, 0.0, raan_rate * dt, argp_rate * dt])
        m = result.mean_final
        err = {"a_km": m[0] - goal[0], "e": m[1] - goal[1], "i_deg": math.degrees(m[2] - goal[2]),
               "raan_deg": math.degrees(math.remainder(m[3] - goal[3], 2.0 * math.pi)),
               "argp_deg": math.degrees(math.remainder(m[4] - goal[4], 2.0 * math.pi))}
    _assert_goals(err, ("argp", "raan"))
    assert 1150.0 * 3600 < result.flight_time_s < 1300.0 * 3600


def test_realistic_inclination_change_goals() -> None:
    result = fly(_with_phase(load_scenario("inclination_change_realistic"), 251.0))
    _assert_goals(_errors_deg(result), ())
    assert 900.0 * 3600 < result.flight_time_s < 1050.0 * 3600


def test_realistic_landsat_5kw_goals_power_and_overdrive() -> None:
    """At 5 kW peak: the goals, the limit on every sample, and the overdrive at work: measured
    2125-2192 h (the law kept within the power everywhere: 3087 h; the issue: about 1,850 h), the
    controller's clip (the plant's right-hand side in continuous mode) at the power bound on about
    6 % of the samples."""
    result = fly(load_scenario("landsat_realistic_5kw"))
    _assert_goals(_errors_deg(result), ("argp", "raan"))
    p = result.power
    assert p.max_power_w <= 5000.0
    assert result.max_abs_current_a <= 5.0
    assert result.flight_time_s < 2300.0 * 3600
    assert 0.01 * p.samples < p.at_limit_steps < 0.5 * p.samples


def test_power_limit_is_never_exceeded_on_any_step() -> None:
    """Orbit raising with a 2 kW peak limit in sampled mode (the controller's clip each step)."""
    sc = load_scenario("orbit_raising_realistic")
    vehicle = dataclasses.replace(sc.vehicle, power_limit_w=2000.0)
    sc = dataclasses.replace(sc, vehicle=vehicle, segments=3)
    result = fly(sc, 3, 30.0)
    p = result.power
    assert p.samples == result.steps > 0
    assert p.max_power_w <= 2000.0
    assert result.max_abs_current_a <= 5.0
    _assert_goals(_errors_deg(result), ())
    assert p.at_limit_steps > 0  # the overdriven law is clipped into the band by the controller


def test_clipped_average_predicts_the_plant() -> None:
    """The first law of the 5 kW Landsat rendezvous (overdrive 1.5: clipped into the power bound
    where the EMF is high) flown 2 days on the plant, against a coast: the averages of the clipped
    current predict the mean change of a and Omega (2 %); the unclipped matrix (Eq. 14) misses a
    by more than 30 % (the bound is tighter against the EMF than with it: the clip drags)."""
    sc = load_scenario("landsat_realistic_5kw")
    plant = TetherPlant(sc.initial, sc.vehicle, environment=sc.environment)
    model = PlantModel.of(plant)
    plan = plan_aware(0, 5, plant.state, 0.0, MovingTarget(np.asarray(sc.target.elements)), model,
                      AwareOptions())
    assert plan.nodal and plan.limiting == "power"
    duration = 2.0 * 86400.0
    m0 = mean_elements(plant.state, 0.0, plant.params, plant.circuit_env)
    coast = TetherPlant(sc.initial, sc.vehicle, environment=sc.environment)
    coast.step_sampled(duration, 0.0)
    plant.fly_law_mean_perigee(duration, plan.x_a, 0.0, 0.0, 0.0)
    m_coast = mean_elements(coast.state, duration, plant.params, plant.circuit_env)
    m_flown = mean_elements(plant.state, duration, plant.params, plant.circuit_env)
    flown = np.array([m_flown[0] - m_coast[0], math.remainder(m_flown[3] - m_coast[3], 2.0 * math.pi)])
    mid = 0.5 * (m0 + m_flown)
    dens, basis, emf = density_grid(mid[:5], 0.5 * duration, model.params, model.env, 96, 16, True)
    lo, hi = current_band_on_a(emf, 280.0, 5.0, 5000.0)
    avg = ClippedAverage(dens, basis, lo, hi)
    assert 1.4 < avg.overdrive(plan.x_a) < 1.6
    rates, _ = avg.rates(plan.x_a)
    assert_allclose(rates[[0, 4]] * duration, flown, rtol=0.02)
    matrix = averaged_matrix_numeric(mid[:5], 0.5 * duration, model.params, model.env, 96, 16, True)
    assert abs((matrix @ plan.x_a)[0] * duration / flown[0] - 1.0) > 0.3
    scale = np.abs(matrix).max(axis=1, keepdims=True)  # the same sums: equal to rounding
    assert_allclose(avg.matrix() / scale, matrix / scale, rtol=0, atol=1e-12)


def test_current_band_is_within_the_roots_of_the_supply_power() -> None:
    """lo and hi: |I| <= I_limit and R I^2 - V I = P_max at the power-limited end (written out)."""
    emf = np.linspace(-3000.0, 3000.0, 121)
    lo, hi = current_band_on_a(emf, 280.0, 5.0, 5000.0)
    for v, a, b in zip(emf, lo, hi, strict=True):
        assert -5.0 <= a < 0.0 < b <= 5.0
        for end in (a, b):
            if abs(end) < 5.0:
                assert math.isclose(end * (end * 280.0 - v), 5000.0, rel_tol=1e-11)
                assert end * (end * 280.0 - v) <= 5000.0
    # thrust against 550 V of EMF at 5 kW: (-550 + sqrt(550^2 + 4 * 280 * 5000)) / 560 = 3.357 A
    lo, hi = current_band_on_a(np.array([550.0]), 280.0, 5.0, 5000.0)
    assert math.isclose(-lo[0], (-550.0 + math.sqrt(550.0**2 + 4.0 * 280.0 * 5000.0)) / 560.0, rel_tol=1e-11)
    assert hi[0] == 5.0


def test_current_band_at_zero_resistance_is_the_half_line_of_the_power() -> None:
    """R = 0: P = -V I <= P_max is I >= -P_max / V for V > 0 and I <= -P_max / V for V < 0 (no
    limit at V = 0), within +-I_limit."""
    emf = np.array([[-2000.0, -1000.0, -500.0], [0.0, 1000.0, 2000.0]])
    lo, hi = current_band_on_a(emf, 0.0, 5.0, 1500.0)
    assert lo.shape == hi.shape == emf.shape
    for v, a, b in zip(emf.ravel(), lo.ravel(), hi.ravel(), strict=True):
        expect_lo = max(-1500.0 / v, -5.0) if v > 0.0 else -5.0
        expect_hi = min(-1500.0 / v, 5.0) if v < 0.0 else 5.0
        assert math.isclose(a, expect_lo, rel_tol=1e-11), v
        assert math.isclose(b, expect_hi, rel_tol=1e-11), v


def test_supply_power_sign_in_flight() -> None:
    """IGRF, prograde orbit: raising needs a negative (downward) current against the EMF: P > 0."""
    sc = load_scenario("orbit_raising_realistic")
    plant = TetherPlant(sc.initial, sc.vehicle, environment=sc.environment)
    emf = plant.emf_v()
    assert emf > 0.0  # the Earth's field drives an upward current in a prograde orbit
    assert supply_power_w(-5.0, emf, 280.0) > 25.0 * 280.0
