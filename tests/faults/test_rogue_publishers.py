"""Only the graph commands the tether: a rogue node in the graph's domain and namespace is ignored.

The rogue (rogue_publisher.py, its own process) answers every step with a -1000 A ``TetherCurrent``
and publishes an active ``CurrentLaw`` with X1 = -1e6 A and a 1e6 A limit. On main (23e32a3) the
plant flew it at -5 A and the result reported 1000 A; now the plant takes commands only from the
controller's writer and laws only from the guidance's (pinned GIDs), the controller laws only from
the guidance, and the guidance counts only the controller's commands for the result's largest |I|.
Asserted on the bag (which holds the rogue's messages too: the recorder takes every writer) and on
the result. The law rule the controller applies (finite, limit, physical) is tested in-process.
"""

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from edt_core.guidance.law.law_check import RMS_LIMIT_FACTOR, law_problem
from edt_ros.ros_common import LAW_QOS, LAW_TOPIC
from edt_tools.bag_io.reader import BagContents, read_bag
from fault_graph import (
    HERE,
    LiveGraph,
    assert_flown_as_commanded,
    assert_unrecorded_only,
    first_status,
    reference,
    short_scenario,
)
from in_process import InProcess, trusting
from numpy.testing import assert_allclose

from edt_msgs.msg import CurrentLaw

ROGUE_CURRENT_A = -1000.0
ROGUE_LAW = {"law_x1_a": -1e6, "law_limit_a": 1e6}
ROGUE_SHOWS_S = 1.0
"""The plant's WARN of a foreign writer is sent within this long of its first message [s] (the
plant's watchdog looks every 50 ms)."""
MEASURED: dict[str, dict] = {}


@pytest.fixture(scope="module", autouse=True)
def write_measured():
    yield
    out = HERE.parents[1] / "out" / "faults"
    out.mkdir(parents=True, exist_ok=True)
    (out / "measured_rogue_publishers.json").write_text(json.dumps(MEASURED, indent=2, default=float) + "\n")


def own_messages(bag: BagContents, limit_a: float) -> BagContents:
    """The bag without the rogue's messages (told apart by their values: the graph's commands are
    within the limit and its laws carry the vehicle's limit)."""
    own = np.abs(bag.current_a) <= limit_a
    arrays = {name: getattr(bag, name)[own] for name in (
        "current_t_s", "current_step", "current_a", "unclipped_current_a", "saturated", "law_active")}
    laws = [law for law in bag.laws if law.current_limit_a <= limit_a]
    return dataclasses.replace(bag, laws=laws, **arrays)


def test_a_rogue_command_and_law_are_never_flown(tmp_path: Path) -> None:
    sc = short_scenario(delta_a_km=20.0, segments=2)
    limit = sc.vehicle.current_limit_a
    stats_path = tmp_path / "rogue_stats.json"
    # the plant starts once the rogue's elements reader matched too: it is live from step 0
    with LiveGraph(tmp_path, sc, names=("recorder", "guidance", "current_controller"),
                   overrides={"plant": {"expected_subscribers": 4}}) as g:
        result, wall = g.fly_behind_helper(
            "rogue", HERE / "rogue_publisher.py",
            {"current_a": ROGUE_CURRENT_A, **ROGUE_LAW, "stats_path": str(stats_path)}, g.goal(segments=2))
    ref = reference(sc, 2)
    stats = json.loads(stats_path.read_text())
    assert stats["commands"] >= ref.steps and stats["laws"] >= 1, stats

    bag = read_bag(g.bag_path)
    rogue_commands = int(np.sum(bag.current_a == ROGUE_CURRENT_A))
    rogue_laws = sum(law.current_limit_a == ROGUE_LAW["law_limit_a"] for law in bag.laws)
    assert rogue_commands >= ref.steps and rogue_laws >= 1, "the rogue's messages reached the graph"
    own = own_messages(bag, limit)
    assert len(own.current_a) + rogue_commands == len(bag.current_a), "no third kind of command"
    assert np.all(np.abs(bag.elements_current_a) <= limit), "the plant flew |I| <= the vehicle's limit"
    assert_flown_as_commanded(own)  # every flown current is the controller's (or 0 while holding)
    assert_unrecorded_only(own)
    assert all(law.x_a[0] != ROGUE_LAW["law_x1_a"] for law in own.laws)

    # on /diagnostics: the plant WARNs that it drops a foreign writer's messages
    # within 1 s of the rogue's first command
    dropping, dropping_s = first_status(g.bag_path, "plant", "WARN", "dropping messages of foreign writers",
                                        stats["first_unix"])
    assert dropping is not None and int(dropping.values["rogue_messages_dropped"]) > 0, dropping
    assert int(dropping.values["rogue_writers_dropped"]) >= 1, dropping.values
    assert dropping_s <= ROGUE_SHOWS_S, dropping_s

    fe = result.final_elements
    assert_allclose([fe.a_km, fe.e, fe.inclination_rad, fe.raan_rad, fe.argp_rad],
                    ref.final[:5], rtol=0, atol=1e-9, err_msg="the rogue-free flight's final elements")
    assert math.isclose(result.flight_time_s, ref.flight_time_s, rel_tol=0, abs_tol=1e-6)
    assert result.max_abs_current_a <= limit
    assert math.isclose(result.max_abs_current_a, ref.max_abs_current_a, rel_tol=1e-12)
    MEASURED["rogue_graph"] = {
        "steps": ref.steps, "rogue_commands_sent": stats["commands"], "rogue_laws_sent": stats["laws"],
        "rogue_commands_in_bag": rogue_commands, "rogue_laws_in_bag": rogue_laws,
        "max_abs_flown_a": float(np.max(np.abs(bag.elements_current_a))),
        "result_max_abs_current_a": result.max_abs_current_a, "flight_time_s": result.flight_time_s,
        "final_a_minus_rogue_free_km": fe.a_km - float(ref.final[0]), "wall_s": wall,
        "plant_warn": [dropping.message, dropping_s]}


GOOD_X = [1.655629139072844, -0.041390728476834414, -0.01433816893683258, -3.3112582781456887, 0.0]
"""The orbit_raising law of one segment at 5 A."""
LAW_CASES = [
    # (case, x_a, law limit [A], duration [s], overdrive, refused field or None)
    ("orbit_raising law", GOOD_X, 5.0, 2.1e5, 0.0, None),
    ("sign law (overdrive inf)", GOOD_X, 5.0, 2.1e5, math.inf, None),
    ("below the vehicle's limit", [x / 2 for x in GOOD_X], 2.5, 2.1e5, 1.0, None),
    ("zero law", [0.0] * 5, 5.0, 0.0, 0.0, None),
    ("rogue X1 -1e6, limit 1e6", [-1e6, 0, 0, 0, 0], 1e6, 1e9, 0.0, "current_limit_a"),
    ("rogue X1 -1e6 at the vehicle's limit", [-1e6, 0, 0, 0, 0], 5.0, 1e9, 0.0, "x_a"),
    ("RMS just above the bound", [RMS_LIMIT_FACTOR * 5.0 * 1.001, 0, 0, 0, 0], 5.0, 10.0, 0.0, "x_a"),
    ("RMS just below the bound", [0, RMS_LIMIT_FACTOR * 5.0 * math.sqrt(2.0) * 0.999, 0, 0, 0], 5.0, 10.0,
     0.0, None),
    ("limit 5 A + 1e-6", GOOD_X, 5.0 + 1e-6, 2.1e5, 0.0, "current_limit_a"),
    ("limit 0", [0.0] * 5, 0.0, 10.0, 0.0, "current_limit_a"),
    ("negative limit", GOOD_X, -5.0, 10.0, 0.0, "current_limit_a"),
    ("NaN coefficient", [math.nan, 0, 0, 0, 0], 5.0, 10.0, 0.0, "x_a"),
    ("inf coefficient", [0, 0, math.inf, 0, 0], 5.0, 10.0, 0.0, "x_a"),
    ("NaN limit", GOOD_X, math.nan, 10.0, 0.0, "current_limit_a"),
    ("inf duration", GOOD_X, 5.0, math.inf, 0.0, "segment_duration_s"),
    ("negative duration", GOOD_X, 5.0, -1.0, 0.0, "segment_duration_s"),
    ("overdrive 0.5", GOOD_X, 5.0, 10.0, 0.5, "overdrive"),
    ("overdrive NaN", GOOD_X, 5.0, 10.0, math.nan, "overdrive"),
]


@pytest.mark.parametrize(("case", "x_a", "limit_a", "duration_s", "overdrive", "field"), LAW_CASES,
                         ids=[c[0] for c in LAW_CASES])
def test_law_rule_finite_within_the_vehicle_limit_and_physical(case, x_a, limit_a, duration_s,
                                                               overdrive, field) -> None:
    problem = law_problem(x_a, limit_a, duration_s, overdrive, vehicle_limit_a=5.0)
    if field is None:
        assert problem is None, f"{case}: {problem}"
    else:
        assert problem is not None and problem.startswith(f"{field}: "), f"{case}: {problem}"
        assert "\n" not in problem and len(problem) < 200, case


def test_controller_refuses_a_bad_law_of_its_own_guidance_and_keeps_the_good_one() -> None:
    """A law from the trusted writer (the test's node stands for the guidance) that breaks the rule
    is refused; the controller keeps the law it had."""
    from edt_guidance.controller_node import ControllerNode

    here = InProcess()
    try:
        controller = here.bind(ControllerNode, trusting("guidance_double", "law_publisher"))
        laws = here.node("guidance_double").create_publisher(CurrentLaw, LAW_TOPIC, LAW_QOS)
        here.spin_until(lambda: laws.get_subscription_count() >= 1, 10.0, "the controller's law reader")

        def law(x_a, limit_a) -> CurrentLaw:
            msg = CurrentLaw(active=True, segment_count=1, segment_duration_s=1e5, current_limit_a=limit_a)
            msg.x_a = [float(v) for v in x_a]
            return msg

        laws.publish(law(GOOD_X, 5.0))
        here.spin_until(lambda: controller.controller.law is not None, 10.0, "the good law")
        for k, (x_a, limit_a) in enumerate([([-1e6, 0, 0, 0, 0], 1e6), ([-1e6, 0, 0, 0, 0], 5.0)], start=1):
            laws.publish(law(x_a, limit_a))
            here.spin_until(lambda k=k: controller.refused_laws == k, 10.0, f"refusal {k}")
            assert list(controller.controller.law.x_a) == GOOD_X, f"refusal {k}: the good law stays"
    finally:
        here.close()
