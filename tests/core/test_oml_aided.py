"""The OML profile of a tether whose supply aids the EMF, against an independent shooting solution
of the dimensionless problem, and the supply's power at the aided cap against closed forms.

The reference integrates di/dxi = (3/4) sqrt(max(phi, 0) + delta), dphi/dxi = i - 1 from the
anodic end (i = 0, phi = phi_A) with scipy's DOP853 and shoots phi_A until the end reaches the
bias the supply leaves it, phi(l) = v_s - eta; it uses neither the first integral nor the tables
of ``oml_collection`` and ``oml_aided``. delta = 1e-8 on wholly anodic tethers lets the shooting
leave the rest point (i = 1, phi = 0) that a long tether's profile holds for a stretch (its effect
on the currents is below 1e-7 here); delta = 0 where a cathodic segment remains.
"""

import dataclasses
import math

import numpy as np
import pytest
from edt_core.physics import oml_aided as aided
from edt_core.physics import oml_collection as oml
from edt_core.physics.environment import ENV_SIZE
from edt_core.physics.lockstep import LockstepPlant
from edt_core.physics.plant import TetherPlant
from edt_core.physics.plasma_environment import PB_AREA, PB_DROP, PB_H, PB_SIGMA
from edt_core.physics.tether_circuit import BOUND_PLASMA
from edt_tools.inputs.scenario import load_scenario
from scipy.integrate import solve_ivp
from scipy.optimize import brentq


def _profile(phi_a: float, length: float, delta: float) -> tuple[float, float, float]:
    """(phi(l), i(l), average of i over [0, l]) of the profile that starts at phi_A."""

    def rhs(_xi, y):
        return [0.75 * math.sqrt(max(y[1], 0.0) + delta), y[0] - 1.0, y[0]]

    sol = solve_ivp(rhs, (0.0, length), [0.0, phi_a, 0.0], method="DOP853", rtol=1e-12, atol=1e-14)
    i_end, phi_end, integral = sol.y[:, -1]
    return phi_end, i_end, integral / length


def _shooting(length: float, eta: float, v_s: float) -> tuple[float, float]:
    """(average, end current) of the tether of length l whose end sits at phi(l) = v_s - eta."""
    end_bias = v_s - eta
    delta = 1e-8 if end_bias > 0.0 else 0.0
    hi = 1.0
    while _profile(hi, length, delta)[0] < end_bias:  # phi(l) rises with phi_A
        hi *= 2.0
    phi_a = brentq(lambda p: _profile(p, length, delta)[0] - end_bias, 1e-12, hi, xtol=1e-15, rtol=1e-14)
    _, i_end, average = _profile(phi_a, length, delta)
    return average, i_end


CASES = [  # (l, eta, v_s): a cathodic segment left (v_s < eta), the end just anodic (the profile
    # would cross phi = 0 below i = 1 further on: C < 0), well above
    (0.5, 0.05, 0.03), (0.5, 0.05, 0.1), (1.0, 0.05, 0.1), (2.0, 0.0, 0.05),
    (0.5, 0.2, 20.0), (1.0, 0.05, 0.5), (1.0, 0.0, 3.0), (2.0, 0.05, 0.03),
    (2.0, 0.05, 0.5), (2.0, 0.2, 20.0), (4.0, 0.0, 3.0), (4.0, 0.05, 0.5), (10.0, 0.2, 20.0),
    (10.0, 0.05, 0.5), (10.0, 0.0, 3.0), (20.0, 0.1, 1.0),  # the last three hold i = 1 for a stretch
]


@pytest.mark.parametrize("length, eta, v_s", CASES)
def test_aided_currents_match_shooting(length, eta, v_s):
    expected_av, expected_end = _shooting(length, eta, v_s)
    got_av, got_end = aided.aided_dimensionless(length, eta, v_s)
    assert got_av == pytest.approx(expected_av, rel=1e-3)
    assert got_end == pytest.approx(expected_end, rel=1e-3)


@pytest.mark.parametrize("length", [1.0, 2.0, 4.0, 10.0])
@pytest.mark.parametrize("eta", [0.0, 0.05])
def test_no_supply_voltage_is_the_passive_tether(length, eta):
    """v_s = 0: the passive value of ``oml_collection``, bit for bit, and the shooting's."""
    assert aided.aided_dimensionless(length, eta, 0.0) == oml.passive_dimensionless(length, eta)
    assert aided.aided_dimensionless(length, eta, 0.0)[0] == pytest.approx(_shooting(length, eta, 0.0)[0],
                                                                           rel=1e-3)


def test_short_aided_tether_collects_the_oml_current_at_its_power_limit():
    """L << L*: the bias is V_s - dV_emitter + E_m (L - x) along the tether (the ohmic drop
    negligible), so I_end = e N_e (p / pi) sqrt(2 e / m_e) int_0^L sqrt(dV) dx in closed form and
    the supply spends P = I_end V_s. Given that P as the power limit, the aided cap is that
    profile's average current (and the power figure of its average current is P)."""
    sigma, h, area, field, ne, length, drop, v_s = 3.5e7, 5e-5, 1.5e-6, 0.15, 1e9, 300.0, 30.0, 200.0
    e, me = oml.ELEMENTARY_CHARGE_C, oml.ELECTRON_MASS_KG
    k = e * ne * (2.0 * area / h) / math.pi * math.sqrt(2.0 * e / me)
    low, high = v_s - drop, v_s - drop + field * length  # the bias at the cathodic and anodic end
    i_end = k * (2.0 / 3.0) * (high ** 1.5 - low ** 1.5) / field
    # I(x) = k int_0^x sqrt(high - E x') dx'; its average over [0, L]
    i_av = k * (2.0 / 3.0) / field * (high ** 1.5
                                       - (2.0 / 5.0) * (high ** 2.5 - low ** 2.5) / (field * length))
    power = i_end * v_s
    got = aided.aided_average_current(length, sigma, area, h, field, ne, drop, power)
    assert got == pytest.approx(i_av, rel=1e-3)
    assert aided.aided_supply_power_w(got, length, sigma, area, h, field, ne, drop) == pytest.approx(power,
                                                                                                     rel=1e-3)


def test_long_aided_tether_at_its_power_limit_is_the_closed_form_plateau():
    """L >> L*: the profile holds the short circuit (i = 1, phi = 0) and its end collects
    i_end = 1 + psi^(3/4) at the end bias psi, with i_av = 1 + (psi - 1) / l; at the power limit
    p = i_end (psi + eta) (the root taken here by brentq on that closed form)."""
    length, eta, p = 40.0, 0.3, 12.0
    psi = brentq(lambda s: (1.0 + s ** 0.75) * (s + eta) - p, 0.0, p)
    assert length >= 4.0 * (1.0 + psi ** 0.25)
    i_av, i_end, v_s = aided.power_limited_dimensionless(length, eta, p)
    assert i_av == pytest.approx(1.0 + (psi - 1.0) / length, rel=1e-9)
    assert i_end * v_s <= p
    assert i_end * v_s == pytest.approx(p, rel=1e-9)


def _plant(power_limit_w: float) -> tuple[TetherPlant, LockstepPlant]:
    scenario = load_scenario("landsat_plasma")
    vehicle = dataclasses.replace(scenario.vehicle, power_limit_w=power_limit_w)
    plant = TetherPlant(scenario.initial, vehicle, environment=scenario.environment)
    return plant, LockstepPlant(plant, 10_000_000_000)


def test_the_truth_aids_within_its_power_limit_and_never_spends_more():
    """Asked 5 A along the EMF for an orbit with a 3 kW supply: where the passive tether carries
    less, the supply aids to its power limit (the figure P = I_end V_s at the limit, never above);
    the currents lie between the passive tether's and 5 A."""
    limit = 3000.0
    plant, lockstep = _plant(limit)
    env = plant.env
    b = ENV_SIZE
    powers, aided_steps = [], 0
    for _ in range(600):
        emf = plant.emf_v()
        ne = plant.electron_density_m3()
        length_m = plant.vehicle.tether_length_km * 1e3
        passive = oml.passive_average_current(length_m, env[b + PB_SIGMA], env[b + PB_AREA], env[b + PB_H],
                                              abs(emf) / length_m, ne, env[b + PB_DROP])
        lockstep.command(lockstep.step, math.copysign(5.0, emf))
        delivered = abs(lockstep.flown_current_a)
        assert passive <= delivered <= 5.0
        powers.append(lockstep.flown_power_w)
        if delivered < 5.0:
            assert lockstep.flown_bound == BOUND_PLASMA
            assert lockstep.flown_power_w == pytest.approx(limit, rel=1e-6)
            aided_steps += passive < delivered
    assert max(powers) <= limit
    assert aided_steps > 100


def test_without_a_power_limit_the_supply_drives_the_commanded_current_along_the_emf():
    plant, lockstep = _plant(math.inf)
    for _ in range(50):
        ask = math.copysign(5.0, plant.emf_v())
        lockstep.command(lockstep.step, ask)
        assert lockstep.flown_current_a == ask
    assert np.isfinite(lockstep.flown_power_w) and lockstep.flown_power_w > 0.0


@pytest.mark.parametrize("length, eta, v_s", [(0.5, 0.05, -0.1), (2.0, 0.05, -0.5), (10.0, 0.2, -3.0),
                                              (4.0, 0.0, -1.0)])
def test_within_the_passive_current_the_supply_loads_the_tether_and_harvests(length, eta, v_s):
    """A current below the passive tether's: the power figure is I_end V_s of the profile whose
    supply loads it (V_s < 0), as the shooting gives it for that V_s."""
    sigma, h, area, field, ne = 3.57e7, 5e-5, 1.5e-6, 0.15, 3e10
    lstar = oml.characteristic_length_m(sigma, h, field, ne)
    short, volt = sigma * field * area, field * lstar
    i_av, i_end = _shooting(length, eta, v_s)
    power = aided.aided_supply_power_w(short * i_av, length * lstar, sigma, area, h, field, ne,
                                       eta * volt)
    assert power == pytest.approx(short * i_end * volt * v_s, rel=2e-3)
    assert power < 0.0


def test_the_power_figure_is_continuous_at_the_passive_current():
    """At the passive tether's current V_s = 0 from both sides: the loaded figure below and the
    aided one above both tend to 0, and the figure rises with the current through it."""
    sigma, h, area, field, ne, length, drop = 3.57e7, 5e-5, 1.5e-6, 0.15, 3e10, 15e3, 30.0
    passive = oml.passive_average_current(length, sigma, area, h, field, ne, drop)
    currents = passive * (1.0 + np.array([-1e-2, -1e-4, -1e-7, 1e-7, 1e-4, 1e-2]))
    powers = [aided.aided_supply_power_w(c, length, sigma, area, h, field, ne, drop) for c in currents]
    assert np.all(np.diff(powers) > 0.0)
    scale = abs(powers[0])  # the figure 1 % below the passive current
    assert abs(powers[2]) < 1e-3 * scale and abs(powers[3]) < 1e-3 * scale
    assert powers[2] <= 0.0 <= powers[3]


def test_the_truth_harvests_less_than_the_circuit_within_the_passive_current():
    """Asked a tenth of the passive tether's current along the EMF, the truth's supply loads the
    tether: it harvests (the figure < 0), less than the circuit's I (I R - V_emf) would, since the
    emitter and the anodic end take their biases out of the EMF."""
    plant, lockstep = _plant(3000.0)
    env, b = plant.env, ENV_SIZE
    length_m = plant.vehicle.tether_length_km * 1e3
    for _ in range(100):
        emf = plant.emf_v()
        ne = plant.electron_density_m3()
        passive = oml.passive_average_current(length_m, env[b + PB_SIGMA], env[b + PB_AREA], env[b + PB_H],
                                              abs(emf) / length_m, ne, env[b + PB_DROP])
        ask = math.copysign(0.1 * passive, emf)
        circuit = ask * (ask * plant.vehicle.resistance_ohm - emf)
        lockstep.command(lockstep.step, ask)
        assert lockstep.flown_current_a == ask
        if abs(ask) > 1e-3:
            assert circuit < lockstep.flown_power_w < 0.0
