"""The graph never flies a truth weaker than the scenario's.

- A scenario with a truth key the plant node's parameters do not carry (here: parameters that
  lose the ionosphere) is refused by ``edt transfer`` and by the launch file's parameters before
  any process starts: exit 2, one line naming the key, no bag, no run directory.
- The plasma (``landsat_plasma``'s IRI ionosphere, NRLMSIS drag and bare tape with a 5 kW
  supply that aids the EMF within it, lowering a by 0.6 km at a 60 s control period, composed)
  flies through the graph as in process: the same steps and final elements, with the flight
  software's model the truth's and with an onboard space weather of its own (the truth at F10.7
  200, the flight software at 150); in the bag the plant never delivered more than the
  controller commanded, less on steps where the plasma is thinner than on the others, the
  supply's power never above its limit, and the truth moved as the delivered current predicts
  (replayed on a plant without the ionosphere, so without the cap), not as the commanded one;
  ``edt report`` of the bag draws the commanded and the delivered current, and its shortfall's
  shares are the count of the bag's messages.
"""

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from edt_core.physics.lockstep import LockstepPlant
from edt_core.physics.plant import TetherPlant
from edt_core.physics.sim_time import control_period_ns
from edt_tools.bag_io.reader import read_bag
from edt_tools.bag_io.steps import first_of_each_step
from edt_tools.bag_io.typestore import edt_typestore
from edt_tools.cli.main import main
from edt_tools.flight.engine import fly
from edt_tools.graph import parameters
from edt_tools.graph.parameters import launch_overlays
from edt_tools.inputs.scenario import ScenarioError, load_scenario
from edt_tools.report.transfer_report import write_report
from graph_runner import ROOT, assert_flies_as_in_process, run_transfer, step_commands
from rosbags.highlevel import AnyReader

BAD_INPUT_EXIT = 2
PLASMA_PERIOD_S = 60.0
PLASMA_CHANGE_KM = -0.6
PLASMA_POWER_LIMIT_W = 5000.0
"""The supply's power limit [W]: within it the supply aids the EMF; where the plasma is thin the
cap binds."""


def _error_lines(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if line.startswith("edt transfer: error: ")]


def _losing_the_ionosphere(monkeypatch: pytest.MonkeyPatch) -> None:
    """The plant's parameters lose the ionosphere (as a key the nodes do not carry would)."""
    original = parameters.scenario_overlay

    def lossy(scenario, control_period_s):
        out = original(scenario, control_period_s)
        out["plant"]["env_ionosphere"] = "none"
        return out
    monkeypatch.setattr(parameters, "scenario_overlay", lossy)


def test_transfer_refuses_a_truth_its_parameters_lose(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                      capsys: pytest.CaptureFixture) -> None:
    _losing_the_ionosphere(monkeypatch)
    run_dir, bag = tmp_path / "run", tmp_path / "bag"
    code = main(["transfer", "--scenario", "landsat_plasma", "--compose", "--quiet", "--run-dir",
                 str(run_dir), "--bag", str(bag)])
    assert code == BAD_INPUT_EXIT
    lines = _error_lines(capsys.readouterr().err)
    assert len(lines) == 1 and lines[0].startswith("edt transfer: error: environment.ionosphere: "), lines
    assert not bag.exists() and not run_dir.exists()  # nothing started, nothing written


def test_launch_parameters_refuse_a_truth_their_parameters_lose(monkeypatch: pytest.MonkeyPatch) -> None:
    _losing_the_ionosphere(monkeypatch)
    with pytest.raises(ScenarioError, match=r"^environment\.ionosphere: "):
        launch_overlays("landsat_plasma", "", 10.0, 0, record=False)


NOMINAL_WEATHER = {"f107_sfu": 150, "f107a_sfu": 150, "ap": 15}
PLASMA_CASES = {
    "onboard is the truth": {},
    "onboard at the nominal F10.7": {"truth_weather": {"f107_sfu": 200, "f107a_sfu": 200, "ap": 15},
                                     "onboard": {"space_weather": NOMINAL_WEATHER}},
}


@pytest.fixture(scope="module", params=list(PLASMA_CASES))
def plasma_flight(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory):
    tmp = tmp_path_factory.mktemp("plasma")
    data = yaml.safe_load((ROOT / "src/edt_tools/edt_tools/inputs/scenarios/landsat_plasma.yaml").read_text())
    data |= {"name": "plasma_short", "change": {"a_km": PLASMA_CHANGE_KM},
             "guidance": {"segments": 1, "mode": "precise", "free": ["argp", "raan"]}}
    data["vehicle"]["power_limit_W"] = PLASMA_POWER_LIMIT_W
    case = PLASMA_CASES[request.param]
    if "truth_weather" in case:
        data["environment"]["space_weather"] = case["truth_weather"]
    if "onboard" in case:
        data["onboard"] = case["onboard"]
    config = tmp / "plasma_short.yaml"
    config.write_text(yaml.safe_dump(data))
    run = run_transfer(tmp / "graph", config, 1, PLASMA_PERIOD_S, extra=["--compose"], timeout_s=600.0)
    assert run.returncode == 0, run.stderr[-3000:]
    scenario = load_scenario(path=config)
    return run, scenario, fly(scenario, control_period_s=PLASMA_PERIOD_S)


def test_the_plasma_graph_equals_the_in_process_flight(plasma_flight) -> None:
    run, _scenario, ref = plasma_flight
    assert_flies_as_in_process(run.result, ref)


def _steps(run):
    """Per flown step k: (the command of step k, the current delivered over it, the density at its
    start, the truth's state at step k + 1) from the bag."""
    bag = read_bag(run.bag)
    commands = np.array([c.current_a for c in step_commands(run.bag)])
    first = first_of_each_step(bag.elements_step)
    delivered = bag.elements_current_a[first][1:]
    density = bag.electron_density_m3[first][1:]
    n = min(len(commands), len(delivered))
    return commands[:n], delivered[:n], density[:n], bag


def test_the_plant_delivers_what_the_plasma_allows_where_it_is_thin(plasma_flight) -> None:
    """Never more than commanded; less on some steps, at densities below the other steps' (the
    aided cap falls with N_e), and the supply's power never above its limit."""
    run, _scenario, ref = plasma_flight
    commanded, delivered, density, bag = _steps(run)
    assert len(commanded) == ref.steps
    assert np.all(density > 0.0)  # the ionosphere was on at every step
    assert np.all(np.abs(delivered) <= np.abs(commanded) + 1e-12)
    assert np.all(delivered * commanded >= 0.0)
    short = np.abs(delivered) < np.abs(commanded) - 1e-6
    assert short.sum() >= 10, short.sum()
    assert np.median(density[short]) < np.median(density[~short])
    assert np.max(bag.supply_power_w) <= PLASMA_POWER_LIMIT_W


def _replay(scenario, currents: np.ndarray) -> np.ndarray:
    """The truth's elements after flying ``currents`` step by step on the scenario's plant without
    its ionosphere (the drag kept): nothing caps what it is asked."""
    environment = scenario.environment.__class__(**{**scenario.environment.__dict__, "ionosphere": "none"})
    plant = TetherPlant(scenario.initial, scenario.vehicle, environment=environment)
    lockstep = LockstepPlant(plant, control_period_ns(PLASMA_PERIOD_S))
    for step, current in enumerate(currents):
        lockstep.command(step, float(current))
    return plant.elements


def test_the_truth_moves_as_the_delivered_current_predicts(plasma_flight) -> None:
    run, scenario, _ref = plasma_flight
    commanded, delivered, _density, bag = _steps(run)
    final_a = bag.elements[-1][0]
    by_delivered = _replay(scenario, delivered)[0]
    by_commanded = _replay(scenario, commanded)[0]
    lowered = scenario.initial[0] - final_a
    assert abs(final_a - by_delivered) < 0.05 * lowered, (final_a, by_delivered)
    assert abs(final_a - by_commanded) > 4.0 * abs(final_a - by_delivered), (final_a, by_commanded)


def _first_per_step(bag_path: Path, msgtype: str, topic_end: str) -> dict[int, object]:
    """The first message of each step on the topic ending in ``topic_end``, deserialised by rosbags."""
    out: dict[int, object] = {}
    with AnyReader([bag_path], default_typestore=edt_typestore()) as reader:
        conns = [c for c in reader.connections if c.msgtype == msgtype and c.topic.endswith(topic_end)]
        for conn, _t, data in reader.messages(connections=conns):
            msg = reader.deserialize(data, conn.msgtype)
            out.setdefault(int(msg.step), msg)
    return out


def test_the_report_draws_the_delivered_current_and_counts_the_shortfall(plasma_flight,
                                                                        tmp_path: Path) -> None:
    """plasma.png and a Plasma section; the share of the steps short and of the commanded charge not
    delivered are those counted on the bag's messages: step k's command against the current the
    elements of step k + 1 say was delivered."""
    run, _scenario, _ref = plasma_flight
    _summary, files = write_report(run.bag, tmp_path / "report", run_dir=run.run_dir)
    assert files["plasma"].read_bytes().startswith(b"\x89PNG") and files["plasma"].stat().st_size > 20_000
    assert "## Plasma: the current commanded and delivered" in files["summary"].read_text()
    assert "](plasma.png)" in files["summary"].read_text()
    plasma = json.loads(files["json"].read_text())["plasma"]
    commands = _first_per_step(run.bag, "edt_msgs/msg/TetherCurrent", "/tether_current")
    elements = _first_per_step(run.bag, "edt_msgs/msg/OrbitalElements", "/elements")
    pairs = [(commands[k].current_a, elements[k + 1].current_a, elements[k + 1].control_period_s)
             for k in sorted(commands) if k + 1 in elements]
    short = sum(1 for asked, given, _dt in pairs if abs(given) < abs(asked) - 1e-9)
    asked = sum(abs(a) * dt for a, _g, dt in pairs)
    given = sum(abs(g) * dt for _a, g, dt in pairs)
    assert (plasma["steps"], plasma["short_steps"]) == (len(pairs), short)
    assert short >= 10  # the night's cap shows
    assert plasma["short_share"] == pytest.approx(short / len(pairs), rel=1e-12)
    assert plasma["undelivered_share"] == pytest.approx(1.0 - given / asked, rel=1e-9)
    densities = [elements[k + 1].electron_density_m3 for k in sorted(commands) if k + 1 in elements]
    assert plasma["density_min_m3"] == min(densities) and plasma["density_max_m3"] == max(densities)
