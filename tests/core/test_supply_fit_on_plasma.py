"""The supply's telemetry fit (``supply_estimate``) on a power-limited plasma truth.

The truth (landsat_plasma with a 5 kW supply, a 300 ohm tether 15 km long) is asked random
currents of both signs for a day of 60 s periods; the flight software models 280 ohm and 14.4 km
with its own ionosphere. Against the EMF the truth's supply voltage is the circuit's,
V_s = I R - V_emf, with V_emf = (15 / 14.4) times the model's on the same field; along it the OML
profile sets V_s (the supply loading or aiding the tether). So the fit must find R = 300 ohm,
k = 15 / 14.4 and b = 0, which the test knows and the flight software does not.
"""

import dataclasses

import numpy as np
from edt_core.guidance.law.supply_estimate import SupplyEstimate
from edt_core.guidance.onboard_model import PlantModel
from edt_core.physics.lockstep import LockstepPlant
from edt_core.physics.plant import TetherPlant
from edt_tools.inputs.scenario import load_scenario

TRUTH_R_OHM, TRUTH_LENGTH_KM, MODEL_LENGTH_KM = 300.0, 15.0, 14.4


def test_the_fit_finds_the_truths_circuit_through_the_aided_drag_mode() -> None:
    scenario = load_scenario("landsat_plasma")
    vehicle = dataclasses.replace(scenario.vehicle, power_limit_w=5000.0, tether_resistance_ohm=TRUTH_R_OHM,
                                  tether_length_km=TRUTH_LENGTH_KM)
    plant = TetherPlant(scenario.initial, vehicle, environment=scenario.environment)
    lockstep = LockstepPlant(plant, 60_000_000_000)
    model = PlantModel.build(scenario.environment, vehicle.mass_kg, MODEL_LENGTH_KM, vehicle.current_limit_a,
                             280.0, 5000.0, vehicle=vehicle)
    fit = SupplyEstimate(model)
    rng = np.random.default_rng(3)
    drag_steps = 0
    for _ in range(1440):
        fit.take(lockstep.step, plant.t_s, plant.state, lockstep.flown_current_a, lockstep.flown_power_w)
        ask = rng.uniform(-5.0, 5.0)
        drag_steps += ask * plant.emf_v() > 0.0
        lockstep.command(lockstep.step, ask)
    assert drag_steps > 500  # the aided and loaded drag mode is flown
    r_ohm, scale, bias_v = fit.fitted()
    assert abs(r_ohm / TRUTH_R_OHM - 1.0) < 0.01
    assert abs(scale / (TRUTH_LENGTH_KM / MODEL_LENGTH_KM) - 1.0) < 0.005
    assert abs(bias_v) < 10.0
