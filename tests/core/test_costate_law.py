"""The costate current law (``costate_law``): b, the switching function and the command in the band.

Truths independent of the code: on the paper's aligned dipole (Eq. 3, along -z) and a circular
orbit the force per ampere is S = k cos i, W = -k sin i cos u (k = (L/m) mu_m / a^3), so by Gauss's
equations lambda . b = X1 + X2 cos u + X3 sin u + X4 cos 2u + X5 sin 2u with X written below by hand:
the linear costate law is Eq. 11, the same current to round-off. The band is checked against the
limits themselves (|I| <= I_max, I (I R - V_emf) <= P_max) on a realistic (IGRF, 2 kW) orbit.
"""

import math

import numpy as np
import pytest
from edt_guidance.core.costate_law import band_a, command_a, costate_current_a
from edt_guidance.core.j2_targeting import PlantModel
from edt_sim.core import dop853
from edt_sim.core.elements import elements_to_cartesian, orbit_angles
from edt_sim.core.environment import Environment

MU = 398600.4418
MU_M = 8.0e6  # T km^3, the paper's dipole moment
L_KM, MASS_KG, I_MAX, R_OHM = 15.0, 1000.0, 5.0, 280.0
IDEAL = Environment(gravity="point", field="aligned_dipole", plasma="inertial")
REALISTIC = Environment(gravity="j2", field="igrf", igrf_degree=13, epoch_utc="2003-01-01T00:00:00Z",
                        plasma="corotating")


def _state(elements: list[float]) -> np.ndarray:
    r, v = elements_to_cartesian(np.array(elements, dtype=float), MU)
    return np.concatenate([r, v])


def _eq11_of_costates(costates: np.ndarray, a_km: float, inc_rad: float) -> np.ndarray:
    """X of Eq. 11 equal to lambda . b on the circular orbit of the aligned dipole (by hand)."""
    h = math.sqrt(MU * a_km)
    c = L_KM / MASS_KG * MU_M / a_km**3 / h
    ci, si = math.cos(inc_rad), math.sin(inc_rad)
    l0, l1, l2, l3, l4 = costates
    return np.array([2.0 * a_km**2 * c * ci * l0 - 0.5 * a_km * c * si * l3, 2.0 * a_km * c * ci * l1,
                     2.0 * a_km * c * ci * l2, -0.5 * a_km * c * si * l3, -0.5 * a_km * c * l4])


@pytest.mark.parametrize("a_km,inc_deg", [(6878.0, 28.5), (7200.0, 98.2), (6961.0, 60.0)],
                         ids=["leo", "sun-sync", "mid"])
def test_linear_law_on_the_aligned_dipole_is_eq11(a_km: float, inc_deg: float) -> None:
    model = PlantModel.build(IDEAL, MASS_KG, L_KM, I_MAX, R_OHM, math.inf)
    costates = np.array([3e6, -2e9, 5e9, 4e8, -7e8])  # A per (element/s per A): s in A at K = 1
    x_a = _eq11_of_costates(costates, a_km, math.radians(inc_deg))
    for u in np.linspace(0.0, 2.0 * math.pi, 37):
        y = _state([a_km, 0.0, math.radians(inc_deg), 0.7, 0.0, u])
        current, s, _ = costate_current_a(costates, 1.0, y, 0.0, model.params, model.env, R_OHM,
                                          1e9, math.inf, True)
        eq11 = dop853.law_current_a(x_a, *orbit_angles(*y, MU))
        np.testing.assert_allclose(current, eq11, rtol=1e-11, atol=1e-12 * np.abs(x_a).sum(),
                                   err_msg=f"u={u}")
        assert current == s


@pytest.mark.parametrize("power_limit_w", [2000.0, 5000.0, math.inf], ids=["2kW", "5kW", "no-limit"])
def test_command_within_both_limits_and_at_the_band_end(power_limit_w: float) -> None:
    model = PlantModel.build(REALISTIC, MASS_KG, L_KM, I_MAX, R_OHM, power_limit_w)
    costates = np.array([1e5, 3e7, -2e7, 4e6, 1e6])
    ends = {"current": 0, "power": 0}
    for k, u in enumerate(np.linspace(0.0, 2.0 * math.pi, 61)):
        y = _state([6961.0, 0.001, math.radians(98.2), 1.58, 0.08, u])
        t_s = 3000.0 * k
        for gain in (0.3, 1.0, 30.0, math.inf):
            case = f"u={u} K={gain}"
            sign = 1.0 if k % 2 else -1.0  # both ends of the band
            current, s, emf = costate_current_a(sign * costates, gain, y, t_s, model.params, model.env,
                                                R_OHM, I_MAX, power_limit_w, True)
            assert abs(current) <= I_MAX * (1.0 + 1e-15), case
            assert current * (current * R_OHM - emf) <= power_limit_w * (1.0 + 1e-12), case
            lo, hi = band_a(emf, R_OHM, I_MAX, power_limit_w)
            if math.isinf(gain):
                assert current == (hi if s > 0.0 else lo), case
                is_power = abs(current) < I_MAX * (1.0 - 1e-9)
                ends["power" if is_power else "current"] += 1
            elif lo < gain * s < hi:
                assert current == gain * s, case
            else:
                assert current in (lo, hi), case
    if math.isfinite(power_limit_w):
        assert ends["power"] > 0 and ends["current"] > 0, ends
    else:
        assert ends["power"] == 0, ends


def test_zero_switching_commands_no_current() -> None:
    assert command_a(0.0, math.inf, -5.0, 5.0) == 0.0
    assert command_a(-1.0, math.inf, -2.5, 5.0) == -2.5
    assert command_a(1.0, 2.0, -2.5, 5.0) == 2.0
