"""The libration-safe shaping: a constant current that tumbles the tether unshaped keeps it inside
the envelope shaped; the shaping only withholds (never reverses or adds); the scenario's flight
keeps its libration inside the envelope and reports the share withheld.

Truth: the plant's librating truth (tests/core/test_libration.py checks it against independent
computations); the envelope is the scenario's, the amplitudes are the truth's.
"""

import math

import numpy as np
import pytest
from edt_core.guidance.law.libration_shaping import LibrationShaper
from edt_core.physics.elements import elements_from_degrees
from edt_core.physics.libration import Libration, MassDistribution
from edt_core.physics.plant import TetherPlant, Vehicle
from edt_tools.flight.engine import fly
from edt_tools.inputs.scenario import load_scenario

PITCH_LIMIT, ROLL_LIMIT = math.radians(20.0), math.radians(15.0)
MASSES = MassDistribution(1000.0, tip_mass_kg=50.0, tether_mass_kg=61.0)


def _max_amplitudes(shaped: bool, current_a: float, orbits: float = 15.0) -> tuple:
    el = elements_from_degrees(6961.0, 0.001, 98.2, 90.4, 4.7, 0.0)
    plant = TetherPlant(el, Vehicle(), libration=Libration(MASSES, math.radians(2.0), math.radians(1.0)))
    shaper = LibrationShaper(plant.params, plant.env, PITCH_LIMIT, ROLL_LIMIT)
    period = 2.0 * math.pi * math.sqrt(6961.0**3 / 398600.4418)
    peak = np.zeros(2)
    for _ in range(int(orbits * period / 10.0)):
        command = (shaper.shape(current_a, plant.state, plant.attitude, plant.t_s, 10.0) if shaped
                   else current_a)
        assert 0.0 <= command / current_a <= 1.0
        plant.step_sampled(10.0, command)
        peak = np.maximum(peak, np.abs(plant.attitude[:2]))
    return peak, shaper.withheld_share


@pytest.mark.parametrize("current_a", [5.0, -5.0])
def test_a_constant_current_that_tumbles_the_tether_stays_inside_the_envelope_shaped(current_a):
    unshaped, _ = _max_amplitudes(False, current_a)
    assert unshaped[0] > PITCH_LIMIT or unshaped[1] > ROLL_LIMIT
    shaped, withheld = _max_amplitudes(True, current_a)
    assert shaped[0] <= PITCH_LIMIT and shaped[1] <= ROLL_LIMIT
    assert 0.0 < withheld < 1.0


def test_landsat_libration_flies_inside_its_envelope_for_a_day():
    scenario = load_scenario("landsat_libration")
    result = fly(scenario, control_period_s=10.0, max_flight_s=86400.0)
    figures = result.libration
    assert figures["inside_envelope"] is True
    assert figures["max_abs_pitch_deg"] <= 20.0 and figures["max_abs_roll_deg"] <= 15.0
    series = figures["series"]
    assert max(abs(x) for x in series["pitch_deg"]) <= figures["max_abs_pitch_deg"]
    nominal = np.abs(series["nominal_A"])
    shaped = np.abs(series["shaped_A"])
    assert np.all(shaped <= nominal) and np.any(shaped < nominal)
    assert 0.0 < figures["withheld_share"] < 1.0
