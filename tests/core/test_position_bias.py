"""A constant position bias of the navigation fixes never makes a silent miss: over 0-200 m each
flight lands within the goals on the truth or says that it missed (``missed``, exit 3), and none
reports success while the truth is outside the goals (the coast fit estimates the bias)."""

import math

import numpy as np
import pytest
from edt_core.guidance.target import GOALS
from edt_core.physics.constants import MU_EARTH_KM3_S2
from edt_tools.flight.engine import fly
from edt_tools.flight.result import main_and_landing_s
from edt_tools.inputs.scenario import scenario_from_dict
from support.scenarios import realistic_raise

BASE = realistic_raise(10.0, "bias")
KEPT = (0, 1, 2)
"""a, e, i: the elements judged (the node and perigee are free)."""


@pytest.mark.parametrize("bias_m", [0.0, 50.0, 120.0, 200.0])
def test_no_silent_miss_under_a_position_bias(bias_m: float) -> None:
    data = dict(BASE, navigation={"position_sigma_m": 10, "velocity_sigma_m_s": 0.05, "period_s": 10,
                                  "position_bias_m": bias_m, "seed": 3})
    result = fly(scenario_from_dict(data, "bias"), control_period_s=10.0)
    case = f"bias {bias_m:g} m"
    truth_within = all(abs(result.mean_errors[k]) <= GOALS[k] for k in KEPT)
    if not result.missed:
        assert result.navigation["converged"], case
        assert truth_within, (case, result.mean_errors)
    else:
        assert not result.navigation.get("converged", False), case
    # the estimate the flight software believes is near the truth whatever the bias
    believed = np.asarray(result.estimated_errors)
    assert abs(believed[1] - result.mean_errors[1]) < 0.3 * GOALS[1], (case, believed, result.mean_errors)
    # the landing (the terminal phase: at least one coasted revolution before its first judgement)
    # is timed apart from the main segments
    main_s, landing_s = main_and_landing_s(result.laws, result.flight_time_s)
    period_s = 2.0 * math.pi * math.sqrt(result.final[0] ** 3 / MU_EARTH_KM3_S2)
    assert landing_s >= 0.99 * period_s, (case, landing_s, period_s)
    assert main_s + landing_s == result.flight_time_s and main_s > 0.0, case
