"""A flight that ends without landing within its goals says so: exit 3 with one line naming the
element and the error the flight software believes, the same in the JSON of ``simulate`` and
``transfer`` and in the campaign's row, and the truth confirms the miss.

The case: a 5 km raise whose flight software believes the tether is 7 km long where it is 15 km:
every trim, shot on the onboard model, overshoots by about the ratio, so the terminal phase's trims
grow the error until their cap.
"""

import copy
import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from edt_tools.campaign.run import run_row
from graph_runner import ROOT, run_transfer
from support.scenarios import realistic_raise

MISSED_EXIT = 3
SCENARIO = realistic_raise(5.0, "believes_a_short_tether", onboard={"tether_length_km": 7},
                           navigation={"position_sigma_m": 10, "velocity_sigma_m_s": 0.05, "period_s": 10,
                                       "seed": 1})
GOAL_A_KM = 0.01


@pytest.fixture(scope="module")
def config(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("missed") / "scenario.yaml"
    path.write_text(yaml.safe_dump(SCENARIO))
    return path


def _one_missed_line(stderr: str, command: str) -> str:
    lines = [line for line in stderr.splitlines() if line.startswith(f"edt {command}: missed: ")]
    assert len(lines) == 1, stderr[-2000:]
    return lines[0]


def test_simulate_exits_3_naming_the_element(config: Path, tmp_path: Path) -> None:
    out = tmp_path / "result.json"
    proc = subprocess.run([sys.executable, "-m", "edt_tools", "simulate", "--config", str(config),
                           "--control-period", "10", "--json", str(out)], capture_output=True, text=True,
                          cwd=ROOT, timeout=600)
    assert proc.returncode == MISSED_EXIT, proc.stderr[-2000:]
    line = _one_missed_line(proc.stderr, "simulate")
    data = json.loads(out.read_text())  # the result is written all the same
    assert data["missed"] and data["missed"] in line
    assert " error " in line and "believed" in line and "trims" in line
    assert not data["navigation"]["converged"]
    assert abs(data["mean_error"]["a_km"]) > GOAL_A_KM  # the truth misses too
    element = line.split("missed: ")[1].split(" error")[0]
    assert element in ("a", "e", "i", "Omega", "omega")


def test_transfer_exits_3_with_the_result(config: Path, tmp_path: Path) -> None:
    run = run_transfer(tmp_path, config, 1, 10.0, extra=["--compose"], timeout_s=600.0)
    assert run.returncode == MISSED_EXIT, run.stderr[-2000:]
    line = _one_missed_line(run.stderr, "transfer")
    assert run.result is not None and run.result["missed"] and run.result["missed"] in line
    assert abs(run.result["error"]["a_km"]) > GOAL_A_KM


def test_the_campaign_row_says_so() -> None:
    data = copy.deepcopy(SCENARIO) | {"dispersions": {"runs": 1, "seed": 1}}
    row = run_row(data, "x", 1, 0, 10.0)
    assert row["error"] == "", row["error"]
    assert "believed" in row["missed"]
    assert not row["converged"] and not row["succeeded"]
