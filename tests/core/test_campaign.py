"""Campaign pieces in-process: the Clopper-Pearson interval, the dispersions block, the per-run
seeds, and ``edt simulate --run K --seed S`` against the campaign's own row K.

Truths used here, outside the code under test: the Clopper-Pearson bounds of 0 or n successes in n
trials are closed forms ((alpha/2)^(1/n)); the other values are the published table values
(e.g. 5 of 10: 0.1871 to 0.8129)."""

import io
import json
import math
from pathlib import Path

import numpy as np
import pytest
from campaign_case import CASE, case, run_edt, write_case
from edt_tools.campaign.run import run_row, run_scenario
from edt_tools.cli.campaign_command import CampaignProgress
from edt_tools.inputs.dispersions import run_rng
from edt_tools.inputs.scenario import ScenarioError, scenario_from_dict
from edt_tools.report.campaign_report import clopper_pearson
from numpy.testing import assert_allclose
from scipy.stats import binom

KNOWN_CI = [  # (successes, trials, low, high)
    (0, 10, 0.0, 1.0 - 0.025 ** 0.1),
    (10, 10, 0.025 ** 0.1, 1.0),
    (5, 10, 0.187086, 0.812914),
    (1, 20, 0.001265, 0.248733),
]


@pytest.mark.parametrize("successes, trials, low, high", KNOWN_CI, ids=[f"{c[0]}of{c[1]}" for c in KNOWN_CI])
def test_clopper_pearson_known_values(successes: int, trials: int, low: float, high: float) -> None:
    lo, hi = clopper_pearson(successes, trials)
    assert math.isclose(lo, low, abs_tol=2e-6) and math.isclose(hi, high, abs_tol=2e-6), (lo, hi)


@pytest.mark.parametrize("successes, trials", [(198, 200), (3, 7), (150, 151)])
def test_clopper_pearson_bounds_solve_the_binomial_tails(successes: int, trials: int) -> None:
    """The definition: P(X >= k | lo) = P(X <= k | hi) = 2.5 %."""
    lo, hi = clopper_pearson(successes, trials)
    assert math.isclose(binom.sf(successes - 1, trials, lo), 0.025, rel_tol=1e-6)
    assert math.isclose(binom.cdf(successes, trials, hi), 0.025, rel_tol=1e-6)


def test_run_seeds_are_the_spawned_children_of_the_campaign_seed() -> None:
    children = np.random.SeedSequence(7).spawn(4)
    for k, child in enumerate(children):
        assert run_rng(7, k).random() == np.random.default_rng(child).random(), k


def test_the_truth_varies_and_the_onboard_model_keeps_the_nominal_vehicle() -> None:
    nominal = scenario_from_dict(CASE)
    scenario, inputs = run_scenario(CASE, "x", 1, 3)
    assert scenario.vehicle.tether_length_km != nominal.vehicle.tether_length_km
    assert abs(scenario.vehicle.tether_length_km / nominal.vehicle.tether_length_km - 1) <= 0.05
    assert abs(scenario.vehicle.resistance_ohm / nominal.vehicle.resistance_ohm - 1) <= 0.05
    assert scenario.vehicle.mass_kg == nominal.vehicle.mass_kg  # mass_pct 0
    assert scenario.onboard.vehicle.tether_length_km == nominal.vehicle.tether_length_km
    assert scenario.onboard.vehicle.resistance_ohm == nominal.vehicle.resistance_ohm
    assert scenario.onboard.environment.igrf_degree == 3 and scenario.environment.igrf_degree == 13
    assert scenario.initial_deg[0] == inputs["a_km"] != nominal.initial_deg[0]
    assert 0.0 <= inputs["nu_deg"] < 360.0
    # an injection error, the same goal: the nominal request at the run's start phase, the change
    # added to those elements' mean ones (a J2 truth, precise guidance)
    at_phase = scenario_from_dict(dict(CASE, initial=dict(CASE["initial"], nu_deg=inputs["nu_deg"])))
    assert_allclose(scenario.target.elements, at_phase.target.elements, rtol=1e-12, atol=1e-12)
    assert at_phase.change_from == "mean"
    again, _ = run_scenario(CASE, "x", 1, 3)
    assert (again.initial == scenario.initial).all() and again.vehicle == scenario.vehicle
    other, _ = run_scenario(CASE, "x", 2, 3)
    assert other.initial_deg != scenario.initial_deg


def test_simulate_run_k_seed_s_equals_row_k(tmp_path: Path) -> None:
    config = write_case(tmp_path)
    row = run_row(CASE, "tiny_campaign", 7, 3, None)
    assert row["error"] == "" and row["converged"], row
    proc = run_edt("simulate", "--config", str(config), "--run", "3", "--seed", "7", "--json", "-")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["tof_s"] / 3600.0 == row["tof_h"]
    for name, value in data["error"].items():
        assert value == row[f"err_{name}"], name
    assert data["initial"]["nu_deg"] == pytest.approx(row["nu_deg"], abs=1e-9)


def test_simulate_with_dispersions_and_no_run_flies_the_nominal_case_and_says_so(tmp_path: Path) -> None:
    config = write_case(tmp_path)
    proc = run_edt("simulate", "--config", str(config), "--json", "-")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["initial"]["a_km"] == CASE["initial"]["a_km"]
    assert proc.stderr.count("\n") == 1 and "nominal" in proc.stderr


BAD_BLOCKS = [  # (case id, the scenario mapping, the field the error must start with)
    ("unknown key", case(dispersions={"sigma": 1}), "dispersions.sigma"),
    ("unknown initial key", case(dispersions={"initial": {"nu": 1}}), "dispersions.initial.nu"),
    ("negative sigma", case(dispersions={"initial": {"a_km": -0.5}}), "dispersions.initial.a_km"),
    ("negative pct", case(dispersions={"tether_length_pct": -5}), "dispersions.tether_length_pct"),
    ("runs 0", case(dispersions={"runs": 0}), "dispersions.runs"),
    ("bad phase", case(dispersions={"nu_deg": "sometimes"}), "dispersions.nu_deg[0]"),
    ("bad degree", case(dispersions={"onboard_igrf_degree": 14}), "dispersions.onboard_igrf_degree[0]"),
    ("navigation key", case(navigation={"sigma_m": 10}), "navigation.sigma_m"),
    ("navigation sign", case(navigation={"position_sigma_m": -1}), "navigation.position_sigma_m"),
]


@pytest.mark.parametrize("data, field", [c[1:] for c in BAD_BLOCKS], ids=[c[0] for c in BAD_BLOCKS])
def test_bad_blocks_name_the_field(data: dict, field: str) -> None:
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data)
    assert str(info.value).startswith(f"{field}:"), str(info.value)


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.mark.parametrize("tty", [True, False], ids=["terminal", "pipe"])
def test_progress_is_a_bar_on_a_terminal_and_lines_otherwise(tty: bool) -> None:
    stream = _Terminal() if tty else io.StringIO()
    progress = CampaignProgress(total=4, done=1, stream=stream, line_period_s=0.0)
    for _ in range(3):
        progress.advance()
    text = stream.getvalue()
    if tty:
        assert text.startswith("\r[") and text.endswith("4/4 runs  ETA    0.0 s\n") and text.count("\n") == 1
    else:
        assert text.splitlines()[-1] == "campaign: 4/4 runs  ETA    0.0 s" and "\r" not in text
