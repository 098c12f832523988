"""An error-free power-limited costate raise flies its main segments in about the least time any
current within the limits allows: the golden is ``edt bound``'s LP (``costate.least_tof``, the
averaged problem solved as a linear programme on a grid in u and the Earth's rotation), a
computation independent of the flown law, its re-plans and the truth's integration.

At e ~ 1e-3 on a J2 plant the osculating perigee runs all around the orbit within a revolution;
a law whose e row takes its nu from it does not act on the mean eccentricity the LP steers, and
the re-plans then spend the transfer undoing what it did to e and i. And a main segment lasts
whole revolutions: once less than one of the bound is left, one more would overshoot the change.
"""

import pytest
from edt_core.guidance.costate.least_tof import BoundGrid
from edt_core.guidance.target import GOALS
from edt_tools.cli.bound_command import scenario_bound
from edt_tools.flight.engine import fly
from edt_tools.flight.result import main_and_landing_s
from edt_tools.inputs.scenario import scenario_from_dict
from support.scenarios import costate_power_limited_raise

RAISE = costate_power_limited_raise(25, 40, 10)
MAIN_OVER_BOUND = 1.05
"""The main segments' time on the truth over the LP's least TOF, at most, and its inverse at least
[-]: the LP bounds the averaged problem at the mid-transfer elements, so a flight may come a
little under or over it; the main segments ending early would leave the change to the landing."""
KEPT = (0, 1, 2)
"""a, e, i: the elements judged (the node and perigee are free)."""


@pytest.mark.parametrize("segments", [10, 30], ids=["10 segments", "30 segments of one revolution"])
def test_main_segments_of_an_error_free_power_limited_raise_fly_near_the_bound(segments: int) -> None:
    """With 30 segments the bound runs out before they do (about 15 revolutions): the segment within
    whose revolution the bound ends is the last main one, not one more revolution re-planned."""
    scenario = scenario_from_dict(dict(RAISE, guidance=dict(RAISE["guidance"], segments=segments)),
                                  "i40_2kw_raise")
    bound_s = scenario_bound(scenario, BoundGrid()).variants["bound"].tof_s
    result = fly(scenario, control_period_s=30.0)
    assert not result.missed
    for k in KEPT:
        assert abs(result.mean_errors[k]) <= GOALS[k], (k, result.mean_errors)
    main_s, _landing_s = main_and_landing_s(result.laws, result.flight_time_s)
    assert bound_s / MAIN_OVER_BOUND <= main_s <= MAIN_OVER_BOUND * bound_s, (main_s / 3600.0,
                                                                             bound_s / 3600.0)
