"""Under a power limit the landing after costate main segments flies the costate law clipped into
the band (``costate_guidance.plan_costate_trim``) and adds a few revolutions, not the tens an Eq. 11
trim held inside the band everywhere needs; it lands within the goals on the truth, open loop and
closed loop (onboard field of degree 3, GPS-grade fixes), and the truth's supply stays within its
limit."""

import math

import pytest
from edt_core.guidance.target import GOALS
from edt_core.physics.constants import MU_EARTH_KM3_S2
from edt_tools.flight.engine import fly
from edt_tools.flight.result import main_and_landing_s
from edt_tools.inputs.scenario import scenario_from_dict
from support.scenarios import costate_power_limited_raise

BASE = costate_power_limited_raise(8, 97.9, 4)
ERRORS = {"onboard": {"field": "igrf", "igrf_degree": 3},
          "navigation": {"position_sigma_m": 10, "velocity_sigma_m_s": 0.05, "period_s": 10, "seed": 1}}
KEPT = (0, 1, 2)
"""a, e, i: the elements judged (the node and perigee are free)."""


@pytest.mark.parametrize(("case", "extra", "max_revolutions"), [
    ("open loop", {}, 8),  # two trims of at least two revolutions each
    ("closed loop", ERRORS, 12),  # with a one-revolution coast before each judgement
])
def test_landing_under_a_power_limit_takes_a_few_revolutions(case: str, extra: dict,
                                                              max_revolutions: int) -> None:
    result = fly(scenario_from_dict(dict(BASE, **extra), "costate_landing"), control_period_s=30.0)
    assert not result.missed, case
    for k in KEPT:
        assert abs(result.mean_errors[k]) <= GOALS[k], (case, k, result.mean_errors)
    assert result.power.above_limit_steps == 0, case
    a_km = BASE["initial"]["a_km"] + BASE["change"]["a_km"]
    period_s = 2.0 * math.pi * math.sqrt(a_km**3 / MU_EARTH_KM3_S2)
    _main_s, landing_s = main_and_landing_s(result.laws, result.flight_time_s)
    assert 0.0 < landing_s <= max_revolutions * period_s, (case, landing_s / period_s)
