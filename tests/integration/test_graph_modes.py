"""Guidance modes through the graph against the in-process flight, and checked on the truth.

Cases (orbit raising by 10 km, one segment, sampled at 10 s):
- ``paper on IGRF``: the paper's guidance on J2 and IGRF-14 degree 13. IGRF points the other way
  from the paper's dipole (north at the equator), so the paper's law must be flown negated
  (``environment.field_polarity``). Until the guidance node applied that sign, ``edt transfer
  --guidance paper`` on such a plant lowered the orbit it was asked to raise while ``edt simulate``
  raised it: a bug that a graph-against-in-process comparison alone cannot see when both sides
  share it. So the truth is checked too: the plant's elements move towards the target, by about
  the requested change;
- ``onboard differs``: the precise guidance believing a tilted dipole (the ``onboard:`` block)
  while the plant flies IGRF: the guidance and the controller get the onboard parameters;
- ``free on the ideal plant``: a precise goal with free elements on the paper's plant (it was
  refused by the graph while ``edt simulate`` flew it);
- ``costate on IGRF 2 kW``: the costate law (K = inf, the bang-bang) on ``orbit_raising_realistic_2kw``'s
  plant: the guidance publishes the costates, the controller evaluates the law on its onboard
  field each step and clips it into both limits; the published costates are those of the
  in-process plan, and every command of the bag is within both limits;
- ``costate 2 kW, resistance believed 10 % low``: the same with a controller that believes in more
  power than the supply has: the plant node's supply cuts its commands to its own limit.

``paper on IGRF`` flies as separate processes (the graph in which the sign bug was seen), the
others composed in one process (``--compose``: the same node classes, the same messages, as
test_composed.py shows), which flies these short transfers in less wall time.
"""

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml
from edt_core.guidance.paper.segments import SegmentSchedule
from edt_tools.bag_io.reader import read_bag
from edt_tools.bag_io.steps import first_of_each_step
from edt_tools.cli.costate_plan import first_costate_plan
from edt_tools.flight.engine import fly
from edt_tools.inputs.scenario import load_scenario, scenario_from_dict
from graph_runner import run_transfer, step_commands
from numpy.testing import assert_allclose

PERIOD_S = 10.0
RAISE_KM = 10.0
A0_KM = 6878.0
IGRF = {"gravity": "j2", "field": "igrf", "igrf_degree": 13, "epoch_utc": "2003-01-01T00:00:00Z",
        "plasma": "corotating"}
BASE = {
    "vehicle": {"mass_kg": 1000, "tether_length_km": 15, "current_limit_A": 5},
    "initial": {"a_km": A0_KM, "e": 0.02, "i_deg": 30, "raan_deg": 0, "argp_deg": 30, "nu_deg": 0},
    "change": {"a_km": RAISE_KM},
}
CASES = {
    "paper on IGRF": {"environment": IGRF, "guidance": {"segments": 1, "mode": "paper"}},
    "onboard differs": {"environment": IGRF, "guidance": {"segments": 1, "mode": "precise",
                                                          "free": ["argp", "raan"]},
                        "onboard": {"field": "tilted_dipole", "tilt_deg": 170.3, "longitude_deg": 107.3,
                                    "tether_resistance_ohm": 250.0}},
    "free on the ideal plant": {"guidance": {"segments": 1, "mode": "precise", "free": ["argp", "raan"]}},
    "costate on IGRF 2 kW": {"environment": IGRF,
                             "vehicle": {"mass_kg": 1000, "tether_length_km": 15, "current_limit_A": 5,
                                         "tether_resistance_ohm": 280, "power_limit_W": 2000},
                             "guidance": {"segments": 1, "mode": "precise", "law": "costate",
                                          "overdrive": "inf", "free": ["argp", "raan"]}},
    "costate 2 kW, resistance believed 10 % low": {
        "environment": IGRF,
        "vehicle": {"mass_kg": 1000, "tether_length_km": 15, "current_limit_A": 5,
                    "tether_resistance_ohm": 280, "power_limit_W": 2000},
        "onboard": {"tether_resistance_ohm": 252},
        "guidance": {"segments": 1, "mode": "precise", "law": "costate", "overdrive": "inf",
                     "free": ["argp", "raan"]}},
}
SEPARATED = "paper on IGRF"
"""The case flown as separate processes; the others are composed."""
CURRENT_LIMIT_A = 5.0
SHORT_PERIOD_KM = 1.5
"""Half-amplitude bound of the short-period oscillation of osculating a here (J2 and the
tether; about 1 km in the paper's orbit raising) [km]."""


def case_data(case: str) -> dict:
    return copy.deepcopy(BASE) | {"name": case.replace(" ", "_")} | copy.deepcopy(CASES[case])


@pytest.fixture(scope="module", params=list(CASES))
def flown(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory):
    case = request.param
    tmp = tmp_path_factory.mktemp(case_data(case)["name"])
    config = Path(tmp) / "scenario.yaml"
    config.write_text(yaml.safe_dump(case_data(case)))
    run = run_transfer(tmp / "graph", config, 1, PERIOD_S, timeout_s=600.0,
                       extra=None if case == SEPARATED else ["--compose"])
    assert run.returncode == 0, f"{case}: edt transfer exited {run.returncode}: {run.stderr[-2000:]}"
    reference = fly(load_scenario(path=config), control_period_s=PERIOD_S)
    return case, run, reference


def test_graph_equals_the_in_process_flight(flown) -> None:
    case, run, ref = flown
    assert_allclose(run.result["tof_s"], ref.flight_time_s, rtol=0, atol=1e-6, err_msg=case)
    assert run.result["steps"] == ref.steps, case
    final = run.result["final"]
    for key, index, tol in (("a_km", 0, 1e-6), ("e", 1, 1e-9)):
        assert_allclose(final[key], ref.final[index], rtol=0, atol=tol, err_msg=f"{case}: {key}")
    for key, index in (("i_deg", 2), ("raan_deg", 3), ("argp_deg", 4)):
        assert_allclose(final[key], np.degrees(ref.final[index]), rtol=0, atol=1e-6, err_msg=f"{case}: {key}")
    assert_allclose(run.result["X_A"], ref.laws[0].x_a, rtol=0, atol=1e-12, err_msg=case)
    assert run.result["error_kind"] == ref.error_kind, case
    laws = run.result["laws"]
    assert [law["duration_s"] for law in laws] == [law.duration_s for law in ref.laws], case


def test_the_costate_law_is_published_as_planned(flown) -> None:
    """The costate case's laws: the main segment's costates are the in-process plan's, under the
    power limit the first landing trim flies the costate law too and the others are Eq. 11 laws
    (as in-process); the bag's laws say so too."""
    case, run, ref = flown
    laws = run.result["laws"]
    costate = case_data(case)["guidance"].get("law") == "costate"
    kinds = [law.law_kind for law in ref.laws]
    mains = sum(law.kind == "main" for law in ref.laws)
    assert kinds == ["costate" if costate and k <= mains else "eq11" for k in range(len(ref.laws))], case
    assert [law["law"] for law in laws] == kinds, case
    if not costate:
        assert all(law["costates"] == [] for law in laws), case
        return
    planned = first_costate_plan(scenario_from_dict(case_data(case))).costates
    assert_allclose(laws[0]["costates"], planned, rtol=1e-12, atol=0, err_msg=case)
    bag_laws = [law for law in read_bag(run.bag, raw=False).laws if law.active]
    assert [law.law_kind for law in bag_laws] == kinds, case
    assert_allclose(bag_laws[0].costates, planned, rtol=1e-12, atol=0, err_msg=case)
    assert bag_laws[0].overdrive == np.inf, case


def test_every_bag_sample_is_within_both_limits(flown) -> None:
    """|I| <= the limit on every command of the bag; with a power limit, P <= P_max too, and P
    is I (I R - V_emf) of the message's own fields."""
    case, run, ref = flown
    commands = step_commands(run.bag)
    assert len(commands) == run.result["steps"] == ref.steps, case
    current = np.array([m.current_a for m in commands])
    assert np.max(np.abs(current)) <= CURRENT_LIMIT_A, case
    vehicle = case_data(case)["vehicle"]
    if "power_limit_W" not in vehicle:
        assert all(m.power_limit_w == 0.0 for m in commands), case  # 0: no power limit
        return
    power = np.array([m.power_w for m in commands])
    emf = np.array([m.emf_v for m in commands])
    assert np.max(power) <= vehicle["power_limit_W"], case
    believed_ohm = case_data(case).get("onboard", {}).get("tether_resistance_ohm",
                                                          vehicle["tether_resistance_ohm"])
    # the controller's circuit: its own R (the fit to the supply's telemetry where it believes
    # another) and V_emf: P = I V_supply, V_supply = I R - V_emf
    supply_v = np.array([m.supply_voltage_v for m in commands])
    assert_allclose(power, current * supply_v, rtol=1e-12, atol=1e-9, err_msg=case)
    if believed_ohm == vehicle["tether_resistance_ohm"]:  # the fit of the truth's R, to its rounding
        assert_allclose(power, current * (current * believed_ohm - emf), rtol=1e-6,
                        atol=1e-6, err_msg=case)
    bounds = {m.limit_bound for m in commands}
    assert "power" in bounds and bounds <= {"none", "current", "power"}, (case, bounds)
    if believed_ohm == vehicle["tether_resistance_ohm"]:  # the controller's power is the truth's
        assert_allclose(np.max(power), ref.power.max_power_w, rtol=1e-12, atol=0, err_msg=case)


def test_the_plant_nodes_supply_holds_its_own_limit(flown) -> None:
    """The truth's supply power of every step in the bag (the plant node's) is within the truth's
    limit, its delivered current within the command; the JSON's figures are the bag's."""
    case, run, ref = flown
    vehicle = case_data(case)["vehicle"]
    if "power_limit_W" not in vehicle:
        return
    bag = read_bag(run.bag, raw=False)
    limit = vehicle["power_limit_W"]
    assert bag.supply_power_w.size == bag.elements_step.size > 0, case
    assert np.max(bag.supply_power_w) <= limit, case
    # each step's delivered current and its supply power, on the truth's own circuit
    first = first_of_each_step(bag.elements_step)[1:]
    delivered = bag.elements_current_a[first]
    commanded = {int(m.step): m.current_a for m in step_commands(run.bag)}
    asked = np.array([commanded[int(s) - 1] for s in bag.elements_step[first]])
    assert np.all(np.abs(delivered) <= np.abs(asked) + 1e-12), case
    cut = np.abs(delivered) < np.abs(asked) - 1e-6  # more than the rounding of a fitted band
    believes_more = "low" in case
    assert bool(cut.any()) == believes_more, case
    if believes_more:  # cut exactly to the limit: P = I (I R - V) = P_max with the truth's R, V
        assert_allclose(bag.supply_power_w[first][cut], limit, rtol=1e-9, err_msg=case)
    figures = run.result["power"]
    assert figures["above_limit_steps"] == 0, case
    assert_allclose(figures["max_power_W"], np.max(bag.supply_power_w), rtol=0, atol=0, err_msg=case)
    assert_allclose(figures["max_power_W"], ref.power.max_power_w, rtol=1e-9, err_msg=case)


def test_the_truth_is_raised_towards_the_target(flown) -> None:
    case, run, _ = flown
    final_a = run.result["final"]["a_km"]
    assert abs(final_a - (A0_KM + RAISE_KM)) < SHORT_PERIOD_KM + 0.2 * RAISE_KM, (case, final_a)
    a_km = read_bag(run.bag, raw=False).elements[:, 0]
    rev_s = 2 * np.pi * np.sqrt(A0_KM**3 / 398600.4418)
    per_rev = int(round(rev_s / PERIOD_S))
    first, last = a_km[:per_rev].mean(), a_km[-per_rev:].mean()
    # revolution means, one revolution less apart than the flight: the secular change between them
    between_km = RAISE_KM * (run.result["tof_s"] - rev_s) / run.result["tof_s"]
    assert last - first > 0.5 * between_km, (case, first, last, between_km)


@pytest.mark.parametrize("flown", ["paper on IGRF"], indirect=True)
def test_the_paper_law_is_flown_with_the_fields_sign(flown) -> None:
    """The paper's plan (Eqs. 14-16, the paper's dipole) of the same request, negated on IGRF,
    whose dipole term points north at the equator (only this case flies the paper's law)."""
    case, run, _ = flown
    ideal = scenario_from_dict({k: v for k, v in case_data(case).items() if k != "environment"})
    veh = ideal.vehicle
    plan = SegmentSchedule(ideal.target, 1, veh.current_limit_a, veh.mass_kg, veh.tether_length_km,
                           ideal.options).update(0, ideal.initial)
    assert plan.solution.x_a[0] > 0.0  # raising: X1 > 0 on the paper's dipole (Eq. 19)
    assert_allclose(run.result["X_A"], -plan.solution.x_a, rtol=1e-12, atol=1e-12)
