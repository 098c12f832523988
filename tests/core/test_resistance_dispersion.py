"""The truth's resistance matters: under a power limit the supply delivers less through a more
resistive tether, and the flight software, which fits the resistance to the supply's telemetry,
plans its laws with what it fitted; so a campaign whose resistance is dispersed +-15 % flies other
trajectories than the same campaign at +-5 % (the same draws scaled), and the truth's power stays
within its limit."""

import copy

from campaign_case import CASE
from edt_tools.campaign.run import run_row

POWER_LIMIT_W = 2000.0


def _row(resistance_pct: float) -> dict:
    data = copy.deepcopy(CASE)
    data["vehicle"]["power_limit_W"] = POWER_LIMIT_W
    data["dispersions"]["tether_resistance_pct"] = resistance_pct
    # the costate law at K = inf: the band's ends, where the power limit binds
    data["guidance"] = dict(data["guidance"], law="costate", overdrive="inf", segments=2)
    return run_row(data, "resistance", 1, 2, 10.0)


def test_a_wider_resistance_dispersion_changes_the_flight() -> None:
    narrow, wide = _row(5.0), _row(15.0)
    for row in (narrow, wide):
        assert row["error"] == "", row["error"]
        assert row["max_power_w"] <= POWER_LIMIT_W and row["power_above_limit_steps"] == 0
        assert row["power_at_limit_share"] > 0.1
    # the same uniform draw, three times as far from the nominal 280 ohm
    offsets = [row["tether_resistance_ohm"] - 280.0 for row in (narrow, wide)]
    assert abs(offsets[1] - 3.0 * offsets[0]) < 1e-9
    assert wide["tof_h"] != narrow["tof_h"] or wide["err_a_km"] != narrow["err_a_km"]
