"""The plant's lockstep and its command watchdog, without DDS (``edt_core.physics.lockstep``).

Truths used here: a step is flown only with the command that answers it, so after n answering
commands the sim time is exactly n control periods in integer nanoseconds and the plant's state is
that of n ``step_sampled`` calls with the same (clipped) currents on an independent plant; the
watchdog's decisions follow the rules documented for the plant node (docs/faults.md): a node that
joins while a command is awaited gets the step again, a transfer without a command for longer
than the timeout holds 0 A once and then keeps re-requesting, an idle plant does nothing.
"""

import math

import numpy as np
import pytest
from edt_core.physics.lockstep import (
    FLOWN,
    JOINED,
    NON_FINITE,
    NONE,
    STALE,
    STILL_WAITING,
    TIMEOUT,
    CommandWatchdog,
    LockstepPlant,
)
from edt_core.physics.plant import TetherPlant
from numpy.testing import assert_array_equal

INITIAL = np.array([6878.0, 0.02, math.radians(30.0), 0.0, math.radians(30.0), 0.0])
PERIOD_NS = 10 * 10**9


def test_only_the_answer_to_the_pending_step_is_flown() -> None:
    lockstep = LockstepPlant(TetherPlant(INITIAL), PERIOD_NS)
    reference = TetherPlant(INITIAL)
    sequence = [(0, 1.0, FLOWN), (0, 2.0, STALE), (2, 2.0, STALE), (1, math.nan, NON_FINITE),
                (1, math.inf, NON_FINITE), (1, 9.0, FLOWN), (2, -7.5, FLOWN), (1, 3.0, STALE),
                (3, 0.5, FLOWN)]
    flown = []
    for step, current, outcome in sequence:
        case = f"command {current} A for step {step}"
        assert lockstep.command(step, current) == outcome, case
        if outcome == FLOWN:
            flown.append(min(max(current, -5.0), 5.0))
            assert lockstep.flown_current_a == flown[-1], case
    for current in flown:
        reference.step_sampled(10.0, current)
    assert lockstep.step == len(flown) == 4
    assert lockstep.t_ns == 4 * PERIOD_NS
    assert_array_equal(lockstep.plant.state, reference.state)
    lockstep.hold()
    assert lockstep.flown_current_a == 0.0 and lockstep.step == 4


def test_the_warm_up_moves_nothing() -> None:
    """``TetherPlant.warm_up`` (the node's, before the flight) leaves the flight it precedes as it
    would be without it: the same state, time, step size and counters, step for step."""
    warmed, reference = TetherPlant(INITIAL), TetherPlant(INITIAL)
    warmed.warm_up()
    for current in (1.0, -2.5, 0.0):
        assert (warmed.t_s, warmed.rhs_evaluations, warmed.ohmic_energy_a2s) == (
            reference.t_s, reference.rhs_evaluations, reference.ohmic_energy_a2s), f"before {current} A"
        assert_array_equal(warmed.state, reference.state, err_msg=f"before {current} A")
        warmed.step_sampled(10.0, current)
        reference.step_sampled(10.0, current)
    assert_array_equal(warmed.state, reference.state)


TICKS = [
    # label, [(waited_s, subscribers, publishers, transfer_active)], expected actions (timeout 5 s)
    ("idle: nothing", [(0.5, 1, 1, False), (60.0, 1, 1, False)], [NONE, NONE]),
    ("a reader joins while waiting", [(0.5, 2, 1, False)], [JOINED]),
    ("a reader joins at once: not yet", [(0.05, 2, 1, True), (0.5, 2, 1, True)], [NONE, NONE]),
    ("a controller restarts mid-transfer", [(0.5, 1, 2, True)], [JOINED]),
    ("a new publisher when idle does not count", [(0.5, 1, 2, False)], [NONE]),
    ("timeout once, then keep asking", [(4.9, 1, 1, True), (5.1, 1, 1, True), (5.2, 1, 1, True)],
     [NONE, TIMEOUT, STILL_WAITING]),
]


@pytest.mark.parametrize("case", TICKS, ids=[t[0] for t in TICKS])
def test_the_watchdog_asks_for_the_step_again_only_when_it_must(case) -> None:
    label, ticks, expected = case
    watchdog = CommandWatchdog(known_subscribers=1, known_publishers=1)
    got = [watchdog.tick(waited, 5.0, subs, pubs, active) for waited, subs, pubs, active in ticks]
    assert got == expected, label


def test_a_flown_command_ends_the_timeout() -> None:
    watchdog = CommandWatchdog(1, 1)
    assert watchdog.tick(6.0, 5.0, 1, 1, True) == TIMEOUT
    assert watchdog.resumed() and not watchdog.resumed()
    assert watchdog.tick(6.0, 5.0, 1, 1, True) == TIMEOUT, "a new timeout after the resume"
