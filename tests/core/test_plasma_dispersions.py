"""The plasma's dispersions: the truth's space weather and tether vary, the onboard model keeps
the nominal ones, and a campaign without them draws what it drew before."""

from edt_tools.inputs.dispersions import PLASMA_PCT_KEYS, dispersed_data
from edt_tools.inputs.scenario import load_scenario, load_scenario_data, scenario_from_dict


def test_truth_space_weather_and_tether_are_dispersed_and_the_onboard_keeps_the_nominal():
    data, _ = load_scenario_data("landsat_plasma_campaign")
    nominal = load_scenario("landsat_plasma_campaign")
    disp = nominal.dispersions
    f107 = []
    for run in range(12):
        out, inputs = dispersed_data(data, nominal, disp, disp.seed, run)
        scenario = scenario_from_dict(out)
        truth = scenario.environment.space_weather
        assert 0.7 * 150.0 <= truth.f107_sfu <= 1.3 * 150.0
        assert truth.f107a_sfu == truth.f107_sfu
        assert 0.5 * 15.0 <= truth.ap <= 1.5 * 15.0
        assert scenario.onboard.environment.space_weather == nominal.environment.space_weather
        tether = scenario.vehicle.conductor
        assert abs(tether.conductivity_s_m / nominal.vehicle.conductor.conductivity_s_m - 1.0) <= 0.05
        assert abs(tether.emitter_drop_v / 30.0 - 1.0) <= 0.2
        assert scenario.onboard.vehicle.conductor == nominal.vehicle.conductor
        assert inputs["f107_sfu"] == truth.f107_sfu
        f107.append(truth.f107_sfu)
    assert max(f107) - min(f107) > 30.0


def test_without_the_plasma_keys_the_draws_are_unchanged():
    data, _ = load_scenario_data("landsat_realistic_campaign")
    nominal = load_scenario("landsat_realistic_campaign")
    disp = nominal.dispersions
    assert not any(key in disp.pct for key in PLASMA_PCT_KEYS)
    out, inputs = dispersed_data(data, nominal, disp, disp.seed, 3)
    assert "space_weather" not in out.get("environment", {})
    assert "tether" not in out["vehicle"] and "f107_sfu" not in inputs
