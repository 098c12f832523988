"""The flight software's band within the modelled plasma's availability (the supply aiding the EMF
within the model's power limit): the costate law commands within it, and each cell of the bound's
grid is limited by it."""

import dataclasses
import math

import numpy as np
from edt_core.guidance.costate.least_tof import BoundGrid, rate_grid
from edt_core.guidance.law.costate_law import costate_current_a
from edt_core.guidance.onboard_model import PlantModel
from edt_core.physics import oml_aided
from edt_core.physics.environment import ENV_SIZE
from edt_core.physics.plant import TetherPlant
from edt_core.physics.plasma_environment import (
    AIDED_POWER_MARGIN,
    PB_AREA,
    PB_DROP,
    PB_H,
    PB_SIGMA,
    electron_density_m3,
)
from edt_core.physics.tether_circuit import current_band_a
from edt_tools.inputs.scenario import load_scenario

POWER_LIMIT_W = 3000.0


def _models():
    scenario = load_scenario("landsat_plasma")
    vehicle = dataclasses.replace(scenario.vehicle, power_limit_w=POWER_LIMIT_W)
    plant = TetherPlant(scenario.initial, vehicle, environment=scenario.environment)
    with_plasma = PlantModel.of(plant)
    without = dataclasses.replace(with_plasma, env=with_plasma.env[:ENV_SIZE].copy())
    return scenario, plant, with_plasma, without


def _oml_cap_a(plant, model, y, t_s, emf_v):
    """The aided availability at the grid's electron density and the supply's power limit."""
    env, b = model.env, ENV_SIZE
    from edt_core.physics.environment import ENV_OMEGA, ENV_THETA0
    ne = electron_density_m3(y, t_s, env, b, env[ENV_THETA0], env[ENV_OMEGA])
    length_m = plant.vehicle.tether_length_km * 1e3
    return oml_aided.aided_average_current(length_m, env[b + PB_SIGMA], env[b + PB_AREA], env[b + PB_H],
                                           abs(emf_v) / length_m, ne, env[b + PB_DROP],
                                           POWER_LIMIT_W * (1.0 - AIDED_POWER_MARGIN))


def test_costate_command_stays_within_the_availability():
    _, plant, with_plasma, without = _models()
    y, t = plant.state, plant.t_s
    veh = plant.vehicle
    for sign in (1.0, -1.0):
        costates = np.array([sign, 0.0, 0.0, 0.0, 0.0])
        args = (math.inf, y, t)
        free, s, emf = costate_current_a(costates, *args, without.params, without.env,
                                         veh.resistance_ohm, veh.current_limit_a, veh.power_limit_w, False)
        bounded, _, _ = costate_current_a(costates, *args, with_plasma.params, with_plasma.env,
                                          veh.resistance_ohm, veh.current_limit_a, veh.power_limit_w, False)
        lo, hi = current_band_a(emf, veh.resistance_ohm, veh.current_limit_a, veh.power_limit_w)
        assert free in (lo, hi)  # the sign law: an end of the supply's band
        if free * emf > 0.0:  # the passive end: the plasma's availability
            cap = _oml_cap_a(plant, with_plasma, y, t, emf)
            assert cap < abs(free)
            assert abs(bounded) == cap
        else:  # against the EMF: the supply's band
            assert bounded == free


def test_bound_grid_band_is_limited_by_the_availability_cell_by_cell():
    scenario, plant, with_plasma, without = _models()
    mid = np.asarray(plant.elements[:5], dtype=float)
    grid = BoundGrid(n_u=24, n_theta=4)
    free = rate_grid(mid, 0.0, without, grid, False, True)
    bounded = rate_grid(mid, 0.0, with_plasma, grid, False, True)
    passive_hi = free.emf_v > 0.0
    passive_lo = free.emf_v < 0.0
    assert np.all(bounded.hi_a[passive_hi] <= free.hi_a[passive_hi])
    assert np.all(bounded.lo_a[passive_lo] >= free.lo_a[passive_lo])
    assert np.mean(bounded.hi_a[passive_hi] < free.hi_a[passive_hi] - 1e-9) > 0.5
    assert np.array_equal(bounded.hi_a[passive_lo], free.hi_a[passive_lo])  # thrust ends unchanged
    assert np.all(bounded.band_u_hi_a <= free.band_u_hi_a)
    # the bound's variant without the power limit: the supply aids without bound, the band is the
    # current limit's
    unlimited = rate_grid(mid, 0.0, with_plasma, grid, False, False)
    assert np.array_equal(unlimited.hi_a, rate_grid(mid, 0.0, without, grid, False, False).hi_a)
