"""A ``change:`` on a J2 truth flown by the precise guidance asks for the same mean change whatever
the start phase: it is added to the initial mean elements, checked here against an independent
orbit average (scipy's DOP853 on point gravity plus J2 written here, osculating elements averaged
over one period); the paper's mode keeps the osculating meaning."""

import math

import numpy as np
import pytest
from edt_core.physics.constants import MU_EARTH_KM3_S2
from edt_core.physics.elements import cartesian_to_elements, elements_to_cartesian
from edt_tools.inputs.scenario import MEAN, OSCULATING, scenario_from_dict
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

J2 = 1.08262668e-3
R_EARTH_KM = 6378.137
CHANGE = {"a_km": 100.0, "e": 0.0, "i_deg": 0.0, "raan_deg": 0.0, "argp_deg": 0.0}
PHASES_DEG = np.arange(12) * 30.0


def _data(nu_deg: float, mode: str = "precise") -> dict:
    return {"vehicle": {"mass_kg": 1000, "tether_length_km": 15, "current_limit_A": 5,
                        "tether_resistance_ohm": 280, "power_limit_W": 3000},
            "initial": {"a_km": 7078.0, "e": 0.001, "i_deg": 97.9, "raan_deg": 10.0, "argp_deg": 90.0,
                        "nu_deg": float(nu_deg)},
            "change": CHANGE, "environment": {"gravity": "j2", "field": "igrf", "igrf_degree": 3},
            "guidance": {"segments": 4, "mode": mode, "free": ["argp", "raan"]}}


def _independent_mean(elements: np.ndarray) -> np.ndarray:
    """Mean (a, e, i) over one orbit of the J2 coast from the osculating ``elements``."""
    r0, v0 = elements_to_cartesian(elements, MU_EARTH_KM3_S2)

    def rhs(_t: float, y: np.ndarray) -> np.ndarray:
        x, yy, z = y[:3]
        r2 = x * x + yy * yy + z * z
        r = math.sqrt(r2)
        k = 1.5 * J2 * MU_EARTH_KM3_S2 * R_EARTH_KM**2 / r**5
        f = 5.0 * z * z / r2
        acc = -MU_EARTH_KM3_S2 / r**3 * y[:3] + k * np.array([x * (f - 1.0), yy * (f - 1.0), z * (f - 3.0)])
        return np.concatenate([y[3:], acc])

    period = 2.0 * math.pi * math.sqrt(elements[0] ** 3 / MU_EARTH_KM3_S2)
    times = np.linspace(0.0, period, 361)[:-1]
    sol = solve_ivp(rhs, (0.0, period), np.concatenate([r0, v0]), method="DOP853", t_eval=times,
                    rtol=1e-11, atol=1e-11)
    rows = np.array([cartesian_to_elements(sol.y[:3, k], sol.y[3:, k], MU_EARTH_KM3_S2)
                     for k in range(times.size)])
    ex, ey = np.mean(rows[:, 1] * np.cos(rows[:, 4])), np.mean(rows[:, 1] * np.sin(rows[:, 4]))
    return np.array([rows[:, 0].mean(), math.hypot(ex, ey), rows[:, 2].mean()])


@pytest.mark.parametrize("nu_deg", PHASES_DEG)
def test_the_change_is_added_to_the_mean_elements(nu_deg: float) -> None:
    sc = scenario_from_dict(_data(nu_deg), "phase")
    case = f"start phase {nu_deg:g} deg"
    assert sc.change_from == MEAN, case
    mean = _independent_mean(sc.initial)
    asked = sc.target.elements[:3] - mean
    assert np.all(np.abs(asked - [CHANGE["a_km"], 0.0, 0.0]) <= [0.05, 2e-5, 2e-5]), (case, asked)


def test_the_mean_target_is_the_same_for_every_start_phase() -> None:
    """The same mean orbit started at 12 phases: its osculating elements at each start, taken from
    one J2 coast; the targets agree (the osculating a differs by several km between them)."""
    base = scenario_from_dict(_data(0.0), "phase")
    r0, v0 = elements_to_cartesian(base.initial, MU_EARTH_KM3_S2)
    targets, osculating_a = [], []
    from edt_core.guidance.onboard_model import PlantModel
    from edt_core.physics import dop853

    veh = base.vehicle
    model = PlantModel.build(base.environment, veh.mass_kg, veh.tether_length_km, veh.current_limit_a,
                             veh.resistance_ohm, veh.power_limit_w)
    y = np.concatenate([r0, v0])
    period = 2.0 * math.pi * math.sqrt(base.initial[0] ** 3 / MU_EARTH_KM3_S2)
    for _ in range(12):
        el = cartesian_to_elements(y[:3], y[3:], MU_EARTH_KM3_S2)
        data = _data(math.degrees(el[5]))
        data["initial"] = {"a_km": float(el[0]), "e": float(el[1]), "i_deg": math.degrees(el[2]),
                           "raan_deg": math.degrees(el[3]), "argp_deg": math.degrees(el[4]),
                           "nu_deg": math.degrees(el[5])}
        sc = scenario_from_dict(data, "phase")
        targets.append(sc.target.elements[:3])
        osculating_a.append(el[0])
        y = dop853.integrate(y, 0.0, period / 12.0, 0.0, 1e-11, 1e-11, model.params, np.zeros(5),
                             dop853.MODE_SAMPLED, 0.0, np.eye(3), 1.0, model.env)[0]
    targets = np.array(targets)
    assert np.ptp(osculating_a) > 2.0  # the start phases differ in osculating a
    spread = np.ptp(targets, axis=0)
    assert np.all(spread <= [0.02, 2e-6, 1e-6]), spread


def test_the_paper_mode_keeps_the_osculating_meaning() -> None:
    sc = scenario_from_dict(_data(45.0, mode="paper"), "paper")
    assert sc.change_from == OSCULATING
    assert_allclose(sc.target.elements[0], sc.initial[0] + CHANGE["a_km"], rtol=0, atol=1e-9)
