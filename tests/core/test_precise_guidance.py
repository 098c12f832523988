"""The precise guidance mode: whole revolutions, mid-segment exact averages, a trim.

Goal on the paper's three cases, at the start phases nu0 = 0, 30, ..., 330 deg: final osculating
errors within 0.01 km in a, 1e-6 in e, 0.01 deg in omega (Landsat, e = 0.001: 0.05 deg) and
1e-4 deg in i and Omega, in continuous and in sampled mode (the graph's algorithm; at 10 and up to
60 s control period), for at most 3 % more flight time than the paper's 5-segment scheme flown
here. Continuous mode is checked at all 12 phases; sampled mode at 60 s at four phases and at 10 s
at one (the benchmark ``benchmarks/bench_beyond_paper.py`` flies all 12 at 10, 30 and 60 s).
"""

import dataclasses
import json
import math

import numpy as np
import pytest
from edt_core.guidance.paper.segments import SegmentSchedule
from edt_core.guidance.request import GuidanceOptions
from edt_core.guidance.target import Target
from edt_core.physics.plant import Vehicle
from edt_core.physics.sim_time import NS_PER_S
from edt_tools.cli import main as cli
from edt_tools.flight.engine import FlightResult, fly
from edt_tools.inputs.scenario import Scenario, ScenarioError, load_scenario, scenario_from_dict
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

DEG = math.pi / 180.0
CASES = ("orbit_raising", "inclination_change", "landsat")
PHASES_DEG = tuple(range(0, 360, 30))
# [a km, e, i deg, Omega deg, omega deg], element order of element_errors
TOLERANCE = np.array([0.01, 1e-6, 1e-4, 1e-4, 0.01])
TO_PRINTED = np.array([1.0, 1.0, 1.0 / DEG, 1.0 / DEG, 1.0 / DEG])


def tolerance(name: str) -> np.ndarray:
    tol = TOLERANCE.copy()
    if name == "landsat":
        tol[4] = 0.05  # e = 0.001: omega is ill-conditioned
    return tol


def precise(name: str, nu0_deg: float | None = None, overdrive: float = 1.0) -> Scenario:
    sc = load_scenario(name)
    sc = dataclasses.replace(sc, options=dataclasses.replace(sc.options, mode="precise",
                                                             overdrive=overdrive))
    if nu0_deg is not None:
        initial = sc.initial.copy()
        initial[5] = nu0_deg * DEG
        sc = dataclasses.replace(sc, initial=initial)
    return sc


def check_accuracy(name: str, result: FlightResult, what: str) -> None:
    ratio = np.abs(result.errors * TO_PRINTED) / tolerance(name)
    assert np.all(ratio <= 1.0), (f"{what}: errors {result.errors * TO_PRINTED} "
                                  f"(|error| / tolerance {ratio})")


@pytest.fixture(scope="module")
def paper_times() -> dict[str, float]:
    return {name: fly(load_scenario(name)).flight_time_s for name in CASES}


@pytest.mark.parametrize("name", CASES)
def test_continuous_accuracy_at_twelve_phases(name: str, paper_times: dict) -> None:
    for nu0 in PHASES_DEG:
        result = fly(precise(name, nu0))
        check_accuracy(name, result, f"{name} nu0={nu0}")
        assert result.flight_time_s <= 1.03 * paper_times[name], (
            f"{name} nu0={nu0}: {result.flight_time_s / 3600:.2f} h vs paper "
            f"{paper_times[name] / 3600:.2f} h")
        assert result.max_abs_current_a <= result.scenario.vehicle.current_limit_a
        assert [law.kind for law in result.laws][-1] == "trim"


@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize("control_period_s,phases", [(60.0, (0, 90, 180, 270)), (10.0, (30,))])
def test_sampled_accuracy(name: str, control_period_s: float, phases: tuple,
                          paper_times: dict) -> None:
    for nu0 in phases:
        result = fly(precise(name, nu0), control_period_s=control_period_s)
        check_accuracy(name, result, f"{name} nu0={nu0} dt={control_period_s}")
        assert result.flight_time_s <= 1.03 * paper_times[name]
        # every segment a whole number of control periods, so it ends exactly at a step
        step_ns = int(round(control_period_s * NS_PER_S))
        for law in result.laws:
            assert int(round(law.duration_s * NS_PER_S)) % step_ns == 0


# Flown reductions measured here (continuous, vs the paper's 5-segment flight): K = 2 about 19, 18
# and 22 %; the sign law about 27, 21 and 27 %, both keeping the precise accuracy.
@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize("overdrive,least_reduction", [(2.0, 0.17), (math.inf, 0.20)])
def test_overdrive_flights_are_shorter_and_precise(name: str, overdrive: float,
                                                   least_reduction: float,
                                                   paper_times: dict) -> None:
    for nu0 in (0, 90):
        result = fly(precise(name, nu0, overdrive))
        check_accuracy(name, result, f"{name} nu0={nu0} K={overdrive}")
        reduction = 1.0 - result.flight_time_s / paper_times[name]
        assert reduction >= least_reduction, f"{name} K={overdrive}: {reduction:.3f}"
        assert result.max_abs_current_a <= result.scenario.vehicle.current_limit_a
        assert result.laws[-1].overdrive == 1.0  # the trim is the unclipped law


def test_schedule_ends_on_the_predicted_time_and_counts_the_trim() -> None:
    sc = precise("orbit_raising")
    veh = sc.vehicle
    schedule = SegmentSchedule(sc.target, 5, veh.current_limit_a, veh.mass_kg,
                               veh.tether_length_km, sc.options, control_period_s=30.0)
    plan = schedule.update(0, sc.initial)
    assert plan.count == 6 and plan.kind == "main" and plan.revolutions >= 1
    assert schedule.end_ns % 30_000_000_000 == 0
    assert schedule.update(schedule.end_ns - 30_000_000_000, sc.initial) is None


def test_scenario_and_cli(tmp_path, capsys) -> None:
    base = {"initial": {"a_km": 6878, "e": 0.02, "i_deg": 30, "raan_deg": 0, "argp_deg": 30},
            "change": {"a_km": 20}}
    sc = scenario_from_dict({**base, "guidance": {"mode": "precise", "overdrive": 2}})
    assert sc.options == GuidanceOptions(mode="precise", overdrive=2.0)
    assert scenario_from_dict({**base, "guidance": {"overdrive": "inf"}}).options.overdrive == math.inf
    for bad, field in (({"mode": "fast"}, "guidance.mode"), ({"overdrive": 0.9}, "guidance.overdrive"),
                       ({"overdrive": "x"}, "guidance.overdrive")):
        with pytest.raises(ScenarioError, match=rf"^{field}: "):
            scenario_from_dict({**base, "guidance": bad})
    out = tmp_path / "sim.json"
    assert cli.main(["simulate", "--scenario", "orbit_raising", "--guidance", "precise",
                     "--overdrive", "inf", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["guidance"] == "precise" and data["overdrive"] == "inf"
    assert data["ohmic_energy_A2s"] > 0.0
    assert data["laws"][-1]["kind"] == "trim"
    assert abs(data["error"]["a_km"]) <= 0.01
    capsys.readouterr()


@st.composite
def leo_transfers(draw) -> Scenario:
    """Random LEO scenarios: a 6600-7500 km, e 0.001-0.05 (perigee above 150 km), i 5-85 or
    95-175 deg, any phase, changes up to 50 km, 0.002 in e, 0.5 deg in i and Omega, 5 deg in omega."""
    a = draw(st.floats(6600.0, 7500.0))
    e = draw(st.floats(0.001, 0.05).filter(lambda v: a * (1.0 - v) >= 6528.0))
    inc = draw(st.one_of(st.floats(5.0, 85.0), st.floats(95.0, 175.0)))
    angles = [draw(st.floats(0.0, 360.0)) for _ in range(3)]
    initial = np.array([a, e, inc * DEG, angles[0] * DEG, angles[1] * DEG, angles[2] * DEG])
    change = np.array([draw(st.floats(-50.0, 50.0)), draw(st.floats(-0.5, 0.5)) * min(e, 0.004),
                       draw(st.floats(-0.5, 0.5)) * DEG, draw(st.floats(-0.5, 0.5)) * DEG,
                       draw(st.floats(-5.0, 5.0)) * DEG])
    if not np.any(np.abs(change) > 0.0):
        change[0] = 1.0
    return Scenario(name="random", vehicle=Vehicle(), initial=initial,
                    target=Target.from_change(initial[:5], change),
                    segments=draw(st.integers(1, 5)),
                    options=GuidanceOptions(mode="precise",
                                            overdrive=draw(st.sampled_from([1.0, 2.0, math.inf]))))


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(leo_transfers(), st.sampled_from([None, 60.0]))
def test_precise_mode_never_exceeds_the_current_limit(sc: Scenario, control_period_s) -> None:
    """The flown current stays within the limit, and no planned law asks for more than the limit
    on its enumeration grid (the overdriven ones are scaled to it, as the paper scales its law)."""
    result = fly(sc, control_period_s=control_period_s)
    limit = sc.vehicle.current_limit_a
    assert result.max_abs_current_a <= limit
    for law in result.laws:
        assert law.planned_max_abs_current_a <= limit * (1.0 + 1e-9), law
    assert result.laws[-1].kind == "trim"
    assert np.all(np.isfinite(result.errors))
