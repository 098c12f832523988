"""The costate current law (``costate_law``): b, the switching function and the command in the band.

Truths independent of the code: on the paper's aligned dipole (Eq. 3, along -z) and a circular
orbit the force per ampere is S = k cos i, W = -k sin i cos u (k = (L/m) mu_m / a^3), so by Gauss's
equations lambda . b = X1 + X2 cos u + X3 sin u + X4 cos 2u + X5 sin 2u with X written below by hand:
the linear costate law is Eq. 11, the same current to round-off. The band is checked against the
limits themselves (|I| <= I_max, I (I R - V_emf) <= P_max) on a realistic (IGRF, 2 kW) orbit.
"""

import dataclasses
import json
import math
from importlib import resources

import numpy as np
import pytest
import yaml
from edt_core.guidance.costate.least_tof import BoundGrid
from edt_core.guidance.law.costate_law import band_bound, command_a, costate_current_a
from edt_core.guidance.onboard_model import PlantModel
from edt_core.guidance.target import Target
from edt_core.physics import dop853
from edt_core.physics.elements import elements_to_cartesian, orbit_angles
from edt_core.physics.environment import Environment
from edt_core.physics.tether_circuit import BOUND_CURRENT, BOUND_POWER, current_band_a
from edt_tools.cli.bound_command import scenario_bound
from edt_tools.cli.costate_plan import first_costate_plan
from edt_tools.cli.main import main as edt_main
from edt_tools.flight.engine import fly
from edt_tools.inputs.scenario import ScenarioError, load_scenario, scenario_from_dict
from support.constants import MU

MU_M = 8.0e6  # T km^3, the paper's dipole moment
L_KM, MASS_KG, I_MAX, R_OHM = 15.0, 1000.0, 5.0, 280.0
IDEAL = Environment(gravity="point", field="aligned_dipole", plasma="inertial")
REALISTIC = Environment(gravity="j2", field="igrf", igrf_degree=13, epoch_utc="2003-01-01T00:00:00Z",
                        plasma="corotating")


def _state(elements: list[float]) -> np.ndarray:
    r, v = elements_to_cartesian(np.array(elements, dtype=float), MU)
    return np.concatenate([r, v])


def _eq11_of_costates(costates: np.ndarray, a_km: float, inc_rad: float) -> np.ndarray:
    """X of Eq. 11 equal to lambda . b on the circular orbit of the aligned dipole (by hand)."""
    h = math.sqrt(MU * a_km)
    c = L_KM / MASS_KG * MU_M / a_km**3 / h
    ci, si = math.cos(inc_rad), math.sin(inc_rad)
    l0, l1, l2, l3, l4 = costates
    return np.array([2.0 * a_km**2 * c * ci * l0 - 0.5 * a_km * c * si * l3, 2.0 * a_km * c * ci * l1,
                     2.0 * a_km * c * ci * l2, -0.5 * a_km * c * si * l3, -0.5 * a_km * c * l4])


@pytest.mark.parametrize("a_km,inc_deg", [(6878.0, 28.5), (7200.0, 98.2), (6961.0, 60.0)],
                         ids=["leo", "sun-sync", "mid"])
def test_linear_law_on_the_aligned_dipole_is_eq11(a_km: float, inc_deg: float) -> None:
    model = PlantModel.build(IDEAL, MASS_KG, L_KM, I_MAX, R_OHM, math.inf)
    costates = np.array([3e6, -2e9, 5e9, 4e8, -7e8])  # A per (element/s per A): s in A at K = 1
    x_a = _eq11_of_costates(costates, a_km, math.radians(inc_deg))
    for u in np.linspace(0.0, 2.0 * math.pi, 37):
        y = _state([a_km, 0.0, math.radians(inc_deg), 0.7, 0.0, u])
        current, s, _ = costate_current_a(costates, 1.0, y, 0.0, model.params, model.env, R_OHM,
                                          1e9, math.inf, True)
        eq11 = dop853.law_current_a(x_a, *orbit_angles(*y, MU))
        np.testing.assert_allclose(current, eq11, rtol=1e-11, atol=1e-12 * np.abs(x_a).sum(),
                                   err_msg=f"u={u}")
        assert current == s


@pytest.mark.parametrize("power_limit_w", [2000.0, 5000.0, math.inf], ids=["2kW", "5kW", "no-limit"])
def test_command_within_both_limits_and_at_the_band_end(power_limit_w: float) -> None:
    model = PlantModel.build(REALISTIC, MASS_KG, L_KM, I_MAX, R_OHM, power_limit_w)
    costates = np.array([1e5, 3e7, -2e7, 4e6, 1e6])
    ends = {"current": 0, "power": 0}
    for k, u in enumerate(np.linspace(0.0, 2.0 * math.pi, 61)):
        y = _state([6961.0, 0.001, math.radians(98.2), 1.58, 0.08, u])
        t_s = 3000.0 * k
        for gain in (0.3, 1.0, 30.0, math.inf):
            case = f"u={u} K={gain}"
            sign = 1.0 if k % 2 else -1.0  # both ends of the band
            current, s, emf = costate_current_a(sign * costates, gain, y, t_s, model.params, model.env,
                                                R_OHM, I_MAX, power_limit_w, True)
            assert abs(current) <= I_MAX * (1.0 + 1e-15), case
            assert current * (current * R_OHM - emf) <= power_limit_w * (1.0 + 1e-12), case
            lo, hi = current_band_a(emf, R_OHM, I_MAX, power_limit_w)
            if math.isinf(gain):
                assert current == (hi if s > 0.0 else lo), case
                kind = band_bound(current, emf, R_OHM, I_MAX, power_limit_w)
                is_power = abs(current) < I_MAX * (1.0 - 1e-9)
                assert kind == (BOUND_POWER if is_power else BOUND_CURRENT), case
                ends["power" if is_power else "current"] += 1
            elif lo < gain * s < hi:
                assert current == gain * s, case
            else:
                assert current in (lo, hi), case
    if math.isfinite(power_limit_w):
        assert ends["power"] > 0 and ends["current"] > 0, ends
    else:
        assert ends["power"] == 0, ends


def test_zero_switching_commands_no_current() -> None:
    assert command_a(0.0, math.inf, -5.0, 5.0) == 0.0
    assert command_a(-1.0, math.inf, -2.5, 5.0) == -2.5
    assert command_a(1.0, 2.0, -2.5, 5.0) == 2.0


def _short_raise(law: str, gain: float, segments: int = 2):
    """A 10 km raise of the initial osculating a on orbit_raising_realistic_2kw (IGRF, J2, 2 kW) in
    the precise mode, the other elements at their initial osculating values."""
    base = load_scenario(name="orbit_raising_realistic_2kw")
    target = Target.from_change(base.initial, np.array([10.0, 0.0, 0.0, 0.0, 0.0]))
    options = dataclasses.replace(base.options, mode="precise", law=law, overdrive=gain)
    return dataclasses.replace(base, target=target, options=options, segments=segments)


@pytest.mark.parametrize("gain", [math.inf, 4.0], ids=["bang-bang", "K=4"])
def test_short_raise_lands_within_limits_and_never_beats_the_bound(gain: float) -> None:
    scenario = _short_raise("costate", gain)
    bound_s = scenario_bound(scenario, BoundGrid()).variants["bound"].tof_s
    result = fly(scenario, scenario.segments, None)
    assert not result.stopped, result.stopped
    # a flight can never beat the time-optimal bound (the LP's optimum within both limits)
    assert result.flight_time_s >= bound_s, (result.flight_time_s, bound_s)
    # a sanity ceiling: on a 14 h transfer the precise landing's trims (whole revolutions at a
    # reduced current) are as long as the main segments
    assert result.flight_time_s <= 3.0 * bound_s, (result.flight_time_s, bound_s)
    assert abs(result.mean_errors[0]) < 0.01, result.mean_errors
    assert abs(result.mean_errors[1]) < 1e-5, result.mean_errors
    assert abs(math.degrees(result.mean_errors[2])) < 1e-4, result.mean_errors
    # both limits on every sample (the maxima over the flown control steps)
    assert result.max_abs_current_a <= I_MAX * (1.0 + 1e-12)
    assert result.power.max_power_w <= scenario.vehicle.power_limit_w * (1.0 + 1e-9)
    assert [law.kind for law in result.laws][:2] == ["main", "main"]


BAD_LAW = [
    ("paper-mode", ["--scenario", "orbit_raising_realistic_2kw", "--guidance", "paper", "--law", "costate"],
     "edt simulate: error: law"),
    ("unknown-law", ["--scenario", "orbit_raising_realistic_2kw", "--law", "eq12"],
     "edt simulate: error: argument --law: invalid choice"),
]


@pytest.mark.parametrize("case,argv,start", BAD_LAW, ids=[c[0] for c in BAD_LAW])
def test_bad_law_exits_2_with_one_line(case: str, argv: list[str], start: str, tmp_path, capsys) -> None:
    out = tmp_path / "flight.json"
    try:
        code = edt_main(["simulate", *argv, "--json", str(out)])
    except SystemExit as stop:  # argparse's choices
        code = stop.code
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert code == 2, f"{case}: exit {code}, {err}"
    assert len(err) == 1 and err[0].startswith(start), f"{case}: {err}"
    assert not out.exists(), case


@pytest.mark.parametrize("law,message", [("bang", r"^guidance\.law: must be one of eq11, costate"),
                                         (3, r"^guidance\.law: must be one of")], ids=["name", "number"])
def test_scenario_law_key_is_checked(law: object, message: str) -> None:
    shipped = resources.files("edt_tools.inputs") / "scenarios"
    text = (shipped / "orbit_raising_realistic_2kw.yaml").read_text()
    data = yaml.safe_load(text)
    data["guidance"]["law"] = law
    with pytest.raises(ScenarioError, match=message):
        scenario_from_dict(data, default_name="bad")
    data["guidance"].update(law="costate", mode="paper")
    with pytest.raises(ScenarioError, match=r"^guidance\.law: costate needs the precise guidance"):
        scenario_from_dict(data, default_name="bad")


def test_plan_prints_the_costates_and_the_bound(tmp_path, capsys) -> None:
    out, bound = tmp_path / "plan.json", tmp_path / "bound.json"
    common = ["--scenario", "orbit_raising_realistic_2kw"]
    assert edt_main(["plan", *common, "--guidance", "precise", "--law", "costate", "--overdrive", "inf",
                     "--json", str(out)]) == 0
    assert edt_main(["bound", *common, "--json", str(bound)]) == 0
    capsys.readouterr()
    plan, lp = json.loads(out.read_text()), json.loads(bound.read_text())
    assert plan["law"] == "costate" and plan["overdrive"] == "inf"
    assert len(plan["costates"]) == 5 and any(c != 0.0 for c in plan["costates"])
    # K = inf flies the LP's optimum: the first plan's TOF is the bound
    np.testing.assert_allclose(plan["tof_s"] / 3600.0, lp["bound_h"], rtol=1e-9)
    assert 0.0 < plan["duration_s"] < plan["tof_s"]


def test_finite_gain_costs_time_and_less_as_k_grows() -> None:
    """K finite solved by Newton: never faster than the bang-bang's bound, faster as K grows (a
    fallback to the LP's duals would return the bound itself)."""
    base = load_scenario(name="orbit_raising_realistic_2kw")
    # the scenario's change added to the initial osculating elements (e asked up by 1e-3 in mean)
    base = dataclasses.replace(base, target=Target.from_change(base.initial, np.array([200.0, 0, 0, 0, 0])))
    tofs = []
    for gain in (math.inf, 16.0, 4.0, 1.0):
        scenario = dataclasses.replace(base, options=dataclasses.replace(
            base.options, mode="precise", law="costate", overdrive=gain))
        plan = first_costate_plan(scenario)
        tofs.append(plan.tof_s)
        assert np.all(np.isfinite(plan.costates)) and np.any(plan.costates != 0.0), gain
    bound_s = tofs[0]
    assert all(t > bound_s for t in tofs[1:]), tofs
    assert tofs[1] < tofs[2] < tofs[3], tofs



def test_simulate_flies_the_costate_law_on_the_paper_plant(tmp_path, capsys) -> None:
    """``edt simulate --law costate`` on the paper's plant (aligned dipole, no power limit): the
    LP's optimum there is the sign law at I_max; a 10 km raise lands and never beats the bound."""
    text = (resources.files("edt_tools.inputs") / "scenarios" / "orbit_raising.yaml").read_text()
    data = yaml.safe_load(text)
    data["change"]["a_km"] = 10.0
    config, out, bound = tmp_path / "raise.yaml", tmp_path / "flight.json", tmp_path / "bound.json"
    config.write_text(yaml.safe_dump(data))
    assert edt_main(["simulate", "--config", str(config), "--guidance", "precise", "--law", "costate",
                     "--overdrive", "inf", "--segments", "2", "--json", str(out)]) == 0
    assert edt_main(["bound", "--config", str(config), "--json", str(bound)]) == 0
    capsys.readouterr()
    flight, lp = json.loads(out.read_text()), json.loads(bound.read_text())
    assert flight["law"] == "costate" and not flight["stopped"]
    flight_h = flight["laws"][-1]["t_start_s"] / 3600.0 + flight["laws"][-1]["duration_s"] / 3600.0
    assert flight_h >= lp["bound_h"], (flight_h, lp["bound_h"])
    assert abs(flight["mean_error"]["a_km"]) < 0.01, flight["mean_error"]
    assert abs(flight["mean_error"]["e"]) < 1e-5, flight["mean_error"]
    assert flight["max_abs_current_A"] <= I_MAX * (1.0 + 1e-12)
