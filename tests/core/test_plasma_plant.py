"""The truth with the ionosphere and the atmosphere: a night pass, drag, and bit-identical flights
without them."""

import dataclasses
import math

import numpy as np
import pytest
from edt_core.physics import constants, plasma_grid
from edt_core.physics.environment import ENV_SIZE, Environment
from edt_core.physics.lockstep import LockstepPlant
from edt_core.physics.plant import TetherPlant, Vehicle
from edt_core.physics.plasma_environment import PB_MSIS
from edt_core.physics.tether_circuit import BOUND_PLASMA, clip_current
from edt_tools.inputs.scenario import load_scenario

GOLDEN = {
    # the elements after 120 periods of 10 s at 5 sin(0.05 k) A, flown by main 493e7b9's plant
    "landsat_realistic": ["0x1.b1f2d20307032p+12", "0x1.b17a6d70810e0p-10", "0x1.b6d341390dfbep+0",
                          "0x1.93f8d2596a736p+0", "0x1.30fada7423441p+2", "0x1.7401cc4e6bd6ep+1"],
    "orbit_raising_realistic_2kw": ["0x1.ad99984c9b800p+12", "0x1.37766680d0f5ep-6",
                                    "0x1.0be163856957ep-1", "0x1.91f5b4f298a0ap+2",
                                    "0x1.1ab3c49cdb89dp-1", "0x1.576800e9b6b54p+0"],
    "landsat": ["0x1.b30fecb295c67p+12", "0x1.03265e3d7c7d5p-10", "0x1.b6bf53f494a1bp+0",
                "0x1.93e9505230927p+0", "0x1.8658ab99201adp-4", "0x1.4b0c3fd97f5c2p+0"],
}


@pytest.mark.parametrize("name", sorted(GOLDEN))
def test_without_the_plasma_keys_the_plant_is_bit_identical(name):
    scenario = load_scenario(name)
    plant = TetherPlant(scenario.initial, scenario.vehicle, environment=scenario.environment)
    assert plant.env.size in (1, ENV_SIZE)
    lockstep = LockstepPlant(plant, 10_000_000_000)
    for k in range(120):
        lockstep.command(lockstep.step, 5.0 * math.sin(0.05 * k))
    assert [float(x).hex() for x in plant.elements] == GOLDEN[name]


def _fly(plant: TetherPlant, commands, dt_ns: int) -> list[float]:
    lockstep = LockstepPlant(plant, dt_ns)
    delivered = []
    for command in commands:
        lockstep.command(lockstep.step, command(plant))
        delivered.append(lockstep.flown_current_a)
    return delivered


NIGHT_POWER_LIMIT_W = 1500.0
"""The supply's power limit of the night pass: the supply aids the EMF within it."""


def test_night_pass_delivers_less_and_the_elements_follow_the_delivered_current():
    """One orbit asking 5 A along the EMF (the drag mode) of a 1.5 kW supply: at night the plasma
    delivers far less; a plant without the ionosphere asked for the delivered currents ends where
    the plasma's plant does, one asked for the commanded 5 A does not."""
    scenario = load_scenario("landsat_plasma")
    env = scenario.environment
    vehicle = dataclasses.replace(scenario.vehicle, power_limit_w=NIGHT_POWER_LIMIT_W)
    dt_ns, steps = 5_000_000_000, 1160
    truth = TetherPlant(scenario.initial, vehicle, environment=env)
    asked = []

    def along_emf(plant):
        asked.append(math.copysign(5.0, plant.emf_v()))
        return asked[-1]

    delivered = np.array(_fly(truth, [along_emf] * steps, dt_ns))
    asked = np.array(asked)
    no_plasma = dataclasses.replace(env, ionosphere="none")
    replay = TetherPlant(scenario.initial, vehicle, environment=no_plasma)
    _fly(replay, [lambda _p, c=c: c for c in delivered], dt_ns)
    commanded = TetherPlant(scenario.initial, vehicle, environment=no_plasma)
    _fly(commanded, [lambda _p, c=c: c for c in asked], dt_ns)
    ratio = np.abs(delivered) / 5.0
    assert ratio.min() < 0.3  # the night side
    assert np.mean(ratio < 0.99) > 0.3
    follow = abs(truth.elements[0] - replay.elements[0])
    ideal = abs(truth.elements[0] - commanded.elements[0])
    assert ideal > 0.1  # km: the shortfall matters
    assert follow < 0.02 * ideal


def test_the_supply_reports_the_plasma_bound():
    scenario = load_scenario("landsat_plasma")
    vehicle = dataclasses.replace(scenario.vehicle, power_limit_w=NIGHT_POWER_LIMIT_W)
    plant = TetherPlant(scenario.initial, vehicle, environment=scenario.environment)
    emf = plant.emf_v()
    ask = math.copysign(5.0, emf)
    current, _, bound = plant.supply(ask)
    assert abs(current) < 5.0 and bound == BOUND_PLASMA
    # against the EMF the supply drives it within its own limits
    driven, _ = clip_current(-ask, emf, vehicle.resistance_ohm, 5.0, NIGHT_POWER_LIMIT_W)
    assert plant.supply(-ask)[0] == driven


def test_drag_decays_a_circular_orbit_as_the_closed_form():
    """da/dt = -rho (C_D A / m) sqrt(mu a) (1 - w a / v)^2 for an equatorial circular orbit in a
    co-rotating atmosphere of constant density."""
    rho = 1e-11
    env = Environment(atmosphere="nrlmsis")
    vehicle = Vehicle(mass_kg=1000.0, tether_length_km=1e-6, drag_area_m2=10.0, drag_coefficient=2.0)
    a0 = 6778.0
    plant = TetherPlant(np.array([a0, 0.0, 0.0, 0.0, 0.0, 0.0]), vehicle, environment=env)
    start = int(plant.env[ENV_SIZE + PB_MSIS])
    plant.env[start:start + plasma_grid.GRID_SIZE] = math.log(rho)
    mu = constants.MU_EARTH_KM3_S2
    period = 2.0 * math.pi * math.sqrt(a0 ** 3 / mu)
    orbits = 8
    for _ in range(orbits * 20):
        plant.step_sampled(period / 20.0, 0.0)
    b_km = rho * (2.0 * vehicle.drag_area_m2 / vehicle.mass_kg) * 1e3  # [1/km]
    slip = 1.0 - 7.292115e-5 * a0 / math.sqrt(mu / a0)
    expected = -b_km * math.sqrt(mu * a0) * slip ** 2 * orbits * period
    assert plant.elements[0] - a0 == pytest.approx(expected, rel=1e-2)
