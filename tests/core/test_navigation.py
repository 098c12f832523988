"""Navigation noise, onboard estimation and the closed-loop terminal phase.

Truths used here, outside the code under test:
- a sensor adding N(0, sigma^2) per axis and a constant bias: the sample mean of (measured - truth)
  is the bias and its standard deviation sigma, within the chi-square spread of the sample;
- on a two-body orbit the elements are constant, and to first order a state error (dr, dv) moves
  a by da = 2 a^2 / r^3 (r . dr) + 2 a^2 / mu (v . dv) (the vis-viva equation differentiated), so one
  fix's sigma of a is 2 a^2 sqrt((|r| sigma_r / r^3)^2 + (|v| sigma_v / mu)^2); the mean of N
  independent fixes has that sigma over sqrt(N);
- the terminal phase is judged on the truth's mean elements (``truth_errors``), not on the estimate.
"""

import copy
import math

import numpy as np
import pytest
from edt_core.guidance.navigation.estimation import window_mean
from edt_core.guidance.navigation.terminal import TerminalOptions
from edt_core.guidance.target import GOALS
from edt_core.physics.elements import elements_to_cartesian
from edt_core.physics.navigation import Fix, NavigationConfig, NavigationSensor, kepler_propagate
from edt_tools.cli.main import main as edt_main
from edt_tools.flight.engine import fly
from edt_tools.inputs.scenario import ScenarioError, scenario_from_dict
from numpy.testing import assert_allclose, assert_array_equal
from support.constants import MU
from support.scenarios import realistic_raise

ORBIT = np.array([7000.0, 0.001, 1.0, 0.3, 0.5, 0.2])
PERIOD_S = 2.0 * math.pi * math.sqrt(ORBIT[0] ** 3 / MU)
SHORT = realistic_raise(10.0, "navigation_case", navigation={"seed": 1})
"""A 10 km raise on the realistic plant, the flight software on IGRF degree 3."""


def truth_state() -> np.ndarray:
    r, v = elements_to_cartesian(ORBIT, MU)
    return np.concatenate([r, v])


def measure(config: NavigationConfig, count: int, step_s: float | None = None) -> np.ndarray:
    """The sensor's output at ``count`` calls ``step_s`` apart (default its period) on a fixed truth."""
    sensor = NavigationSensor(config)
    y = truth_state()
    return np.array([sensor.measure(k * (step_s or config.period_s), y) for k in range(count)])


def test_noise_and_bias_statistics() -> None:
    config = NavigationConfig(position_sigma_m=10.0, velocity_sigma_m_s=0.05, position_bias_m=3.0,
                              seed=7, propagation="hold")
    n = 20000
    error = measure(config, n) - truth_state()
    sigma = np.array([10.0e-3] * 3 + [0.05e-3] * 3)
    bias = np.array([3.0e-3] * 3 + [0.0] * 3)
    assert_allclose(error.std(axis=0), sigma, rtol=4.0 * math.sqrt(0.5 / n))
    assert np.all(np.abs(error.mean(axis=0) - bias) < 4.0 * sigma / math.sqrt(n))


def test_deterministic_for_a_seed() -> None:
    one, again, other = (measure(NavigationConfig(seed=s), 50) for s in (5, 5, 6))
    assert_array_equal(one, again)
    assert not np.allclose(one, other)


def test_dropouts_keep_the_last_fix() -> None:
    config = NavigationConfig(dropout_probability=0.5, seed=3, propagation="hold")
    sensor = NavigationSensor(config)
    y = truth_state()
    out = np.array([sensor.measure(10.0 * k, y) for k in range(4000)])
    repeated = np.all(out[1:] == out[:-1], axis=1)
    assert sensor.dropouts == int(repeated.sum()) and sensor.fixes + sensor.dropouts == 4000
    assert abs(repeated.mean() - 0.5) < 4.0 * math.sqrt(0.25 / 4000)


def test_between_fixes_the_last_is_propagated_on_a_kepler_orbit() -> None:
    assert_allclose(kepler_propagate(truth_state(), PERIOD_S), truth_state(), rtol=0, atol=1e-9)
    config = NavigationConfig(period_s=60.0, seed=2)
    sensor = NavigationSensor(config)
    y = truth_state()
    first = sensor.measure(0.0, y)
    assert_allclose(sensor.measure(20.0, y), kepler_propagate(first, 20.0), rtol=0, atol=1e-12)
    assert sensor.fixes == 1


def test_estimate_sigma_falls_as_one_over_sqrt_n() -> None:
    """Constant elements (two-body) plus white noise: the fitted mean a over N fixes of one
    revolution has the closed-form one-fix sigma over sqrt(N), and no bias."""
    sigma_r_km, sigma_v_km_s = 10.0e-3, 0.05e-3
    y0 = truth_state()
    rng = np.random.default_rng(11)
    trials = 200
    for n in (30, 120, 480):
        times = np.arange(n) * PERIOD_S / n
        clean = [kepler_propagate(y0, t) for t in times]
        r, v = np.linalg.norm(y0[:3]), np.linalg.norm(y0[3:])
        one_fix = 2.0 * ORBIT[0] ** 2 * math.hypot(r * sigma_r_km / r**3, v * sigma_v_km_s / MU)
        estimates = []
        for _ in range(trials):
            noise = rng.standard_normal((n, 6)) * np.array([sigma_r_km] * 3 + [sigma_v_km_s] * 3)
            fixes = [Fix(t, y + d) for t, y, d in zip(times, clean, noise, strict=True)]
            estimates.append(window_mean(fixes, times[-1], MU, PERIOD_S)[0])
        expected = one_fix / math.sqrt(n)
        spread = float(np.std(estimates, ddof=1))
        assert abs(spread / expected - 1.0) < 0.2, (n, spread, expected)
        assert abs(np.mean(estimates) - ORBIT[0]) < 4.0 * expected / math.sqrt(trials), n


@pytest.fixture(scope="module")
def flights():
    """The short raise without the scheme's open-loop trims (which on this case land it alone), so
    that the terminal phase's own trims do the landing; capped at 6 and at 0 trims."""
    scenario = scenario_from_dict(copy.deepcopy(SHORT))
    return {cap: fly(scenario, 1, 10.0, terminal=TerminalOptions(max_trims=cap, open_loop_trims=False))
            for cap in (6, 0)}


def test_terminal_phase_lands_within_the_goals_on_the_truth(flights) -> None:
    result = flights[6]
    nav = result.extra_json()["navigation"]
    assert nav["converged"] and 1 <= nav["terminal_trims"] <= 6, nav
    kinds = [law.kind for law in result.laws]
    assert kinds[-1] == "coast" and kinds.count("coast") == nav["terminal_trims"] + 1, kinds
    for k in range(3):  # a, e, i (argp and raan free)
        assert abs(result.mean_errors[k]) <= GOALS[k], (k, result.mean_errors)
        assert abs(result.estimated_errors[k]) <= GOALS[k], (k, result.estimated_errors)
    assert not np.array_equal(result.estimated_errors, result.mean_errors)


def test_terminal_trims_are_capped(flights) -> None:
    full, capped = flights[6], flights[0]
    nav, needed = capped.extra_json()["navigation"], full.extra_json()["navigation"]["terminal_trims"]
    assert needed >= 1  # the open loop on the wrong field model misses
    assert nav["terminal_trims"] == 0 and not nav["converged"], nav
    assert len(nav["estimated_error_history"]) == 1, nav
    # the same seed: the capped flight is the full one up to its end, to the last bit
    for law_full, law_capped in zip(full.laws, capped.laws, strict=False):
        assert_array_equal(law_full.x_a, law_capped.x_a)
    assert len(capped.laws) < len(full.laws)


def test_costate_main_segments_end_with_the_terminal_phase() -> None:
    """The costate law's main segments with navigation (a ``CostatePlanner`` schedule in the
    ``TerminalSchedule``): the coast and the judged trims follow the main segment directly (no
    open-loop trims planned from the estimate over a powered revolution), and the truth lands
    within the goals."""
    data = copy.deepcopy(SHORT)
    data["guidance"] = dict(SHORT["guidance"], law="costate", overdrive="inf")
    result = fly(scenario_from_dict(data), 1, 10.0)
    nav = result.extra_json()["navigation"]
    kinds = [law.kind for law in result.laws]
    # the costate law's record carries its K (inf) and no Eq. 11 coefficients
    assert math.isinf(result.laws[0].overdrive) and not any(result.laws[0].x_a), result.laws[0]
    assert kinds[:2] == ["main", "coast"], kinds
    assert nav["converged"] and kinds.count("coast") == nav["terminal_trims"] + 1, (nav, kinds)
    assert all(math.isfinite(law.overdrive) for law in result.laws[1:]), result.laws
    for k in range(3):  # a, e, i (argp and raan free)
        assert abs(result.mean_errors[k]) <= GOALS[k], (k, result.mean_errors)


BAD_ROWS = [
    ("unknown key", {"sigma_m": 1}, "navigation.sigma_m: unknown key"),
    ("negative sigma", {"position_sigma_m": -1}, "navigation.position_sigma_m: must be in [0, "),
    ("string sigma", {"velocity_sigma_m_s": "x"}, "navigation.velocity_sigma_m_s: must be a number"),
    ("nan bias", {"position_bias_m": float("nan")}, "navigation.position_bias_m: must be finite"),
    ("zero period", {"period_s": 0}, "navigation.period_s: must be in [0.001, "),
    ("dropout above 1", {"dropout_probability": 1.5}, "navigation.dropout_probability: must be in [0, 0.99]"),
    ("negative seed", {"seed": -1}, "navigation.seed: must be an integer"),
    ("bool seed", {"seed": True}, "navigation.seed: must be an integer"),
    ("float seed", {"seed": 1.5}, "navigation.seed: must be an integer"),
    ("bad propagation", {"propagation": "ekf"}, "navigation.propagation: must be one of kepler, hold"),
    ("not a mapping", [1, 2], "navigation: must be a mapping, got list"),
]


@pytest.mark.parametrize("block,start", [pytest.param(b, s, id=c) for c, b, s in BAD_ROWS])
def test_bad_navigation_rows(block, start) -> None:
    with pytest.raises(ScenarioError) as err:
        scenario_from_dict(dict(copy.deepcopy(SHORT), navigation=block))
    assert str(err.value).startswith(start) and "\n" not in str(err.value), str(err.value)


def test_navigation_without_a_control_period_is_refused(tmp_path, capsys) -> None:
    import yaml

    config = tmp_path / "nav.yaml"
    config.write_text(yaml.safe_dump(SHORT))
    code = edt_main(["simulate", "--config", str(config), "--json", str(tmp_path / "out.json")])
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert code == 2 and err == ["edt simulate: error: navigation: needs --control-period (the sensor "
                                 "feeds the sampled controller)"], err
    assert not (tmp_path / "out.json").exists()


def test_simulate_reports_the_estimate_beside_the_truth(tmp_path) -> None:
    """``simulate`` flies one noisy flight and writes the estimated errors beside the true ones
    (the graph's flight of the same block: tests/integration/test_graph_navigation.py)."""
    import json

    import yaml

    data = dict(copy.deepcopy(SHORT), change={"a_km": 2.0}, onboard={"field": "igrf", "igrf_degree": 13})
    config = tmp_path / "nav.yaml"
    config.write_text(yaml.safe_dump(data))
    out = tmp_path / "out.json"
    assert edt_main(["simulate", "--config", str(config), "--control-period", "10", "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    assert set(result["estimated_error"]) == set(result["mean_error"]) and result["navigation"]["fixes"] > 0
    assert result["estimated_error"] != result["mean_error"], "the belief is the estimate, not the truth"
