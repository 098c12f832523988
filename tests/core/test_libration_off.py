"""Without ``environment.libration`` the plant is the rigid tether's, bit for bit.

Golden: the final osculating elements of four hours of two shipped scenarios flown by the code
before the librating tether was added (the paper's continuous law on ``orbit_raising``; the
sampled controller on ``landsat_realistic``), as float hex strings; reproduce them with
``edt_tools.flight.engine.fly(load_scenario(name), control_period_s=dt, max_flight_s=14400)``
on a checkout without ``edt_core.physics.libration``.
"""

import pytest
from edt_tools.flight.engine import fly
from edt_tools.inputs.scenario import load_scenario

GOLDEN = {
    ("orbit_raising", None): ["0x1.b074dd39fd8b7p+12", "0x1.4b61e4d1c2dc2p-6", "0x1.0c122fc35011dp-1",
                              "0x1.921fb4762a4ffp+2", "0x1.15860ed75c9aep-1", "0x1.171b1703bdfe8p+1"],
    ("landsat_realistic", 10.0): ["0x1.b328c05c044a1p+12", "0x1.02aa9c1a024fap-14", "0x1.b6c485609f3bdp+0",
                                  "0x1.94850e69db93fp+0", "0x1.ad761248278a5p+0", "0x1.832fa43114f74p+0"],
}


@pytest.mark.parametrize(("name", "control_period_s"), list(GOLDEN))
def test_shipped_flights_without_libration_are_bit_identical(name, control_period_s):
    result = fly(load_scenario(name), control_period_s=control_period_s, max_flight_s=4 * 3600.0)
    assert [float(x).hex() for x in result.final] == GOLDEN[(name, control_period_s)]
