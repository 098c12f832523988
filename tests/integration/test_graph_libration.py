"""The librating tether through the graph: the plant node integrates the dumbbell, publishes the
libration the flight software sees on ``libration`` (the attitude sensor's measurement, the
truth's attitude without ``navigation:``), and the controller shapes each command to the envelope
with the core's shaper, as in process.

Cases (``landsat_libration``'s truth, lowered by 0.6 km at a 60 s control period, composed):
- shaped: an envelope tight enough that the shaping withholds a large share of the
  law's current: the graph flies the in-process flight (the same steps, final elements to 1e-6 km
  and 1e-9), the bag holds one measured attitude per step, equal to the in-process truth's attitude
  at each step, inside the envelope;
- measured: with ``navigation:``'s attitude sensor (0.1 deg and 1e-4 deg/s of noise, a
  measurement every 120 s): the bag's attitudes are held for two 60 s steps and differ from the
  in-process truth's attitude by the sensor's noise.

``edt report`` of either bag draws pitch and roll against the envelope and gives the largest
|pitch| and |roll| read from the bag's LibrationState messages, their p99 and the share withheld.
"""

import copy
import json

import numpy as np
import pytest
import yaml
from edt_tools.bag_io.health import read_health
from edt_tools.bag_io.reader import read_bag
from edt_tools.bag_io.typestore import edt_typestore
from edt_tools.flight.engine import fly
from edt_tools.inputs.scenario import load_scenario
from edt_tools.report.transfer_report import write_report
from graph_runner import ROOT, assert_flies_as_in_process, run_transfer
from numpy.testing import assert_allclose
from rosbags.highlevel import AnyReader

PERIOD_S = 60.0
ENVELOPE_DEG = 3.0
SENSOR = {"libration_angle_sigma_deg": 0.1, "libration_rate_sigma_deg_s": 1e-4, "libration_period_s": 120}
NAVIGATION = {"position_sigma_m": 10, "velocity_sigma_m_s": 0.05, "period_s": 60, "seed": 1, **SENSOR}


def _scenario(navigation: bool) -> dict:
    path = ROOT / "src/edt_tools/edt_tools/inputs/scenarios/landsat_libration.yaml"
    data = yaml.safe_load(path.read_text())
    data |= {"name": "libration_short", "change": {"a_km": -0.6},
             "guidance": {"segments": 1, "mode": "precise", "free": ["argp", "raan"]},
             "libration": {"pitch_limit_deg": ENVELOPE_DEG, "roll_limit_deg": ENVELOPE_DEG}}
    if navigation:
        data["navigation"] = copy.deepcopy(NAVIGATION)
    return data


def _fly(tmp, navigation: bool):
    config = tmp / "libration_short.yaml"
    config.write_text(yaml.safe_dump(_scenario(navigation)))
    run = run_transfer(tmp / "graph", config, 1, PERIOD_S, extra=["--compose"], timeout_s=600.0)
    assert run.returncode == 0, run.stderr[-3000:]
    reference = fly(load_scenario(path=config), control_period_s=PERIOD_S)
    return run, read_bag(run.bag), reference


@pytest.fixture(scope="module")
def shaped(tmp_path_factory: pytest.TempPathFactory):
    return _fly(tmp_path_factory.mktemp("shaped"), navigation=False)


@pytest.fixture(scope="module")
def measured(tmp_path_factory: pytest.TempPathFactory):
    return _fly(tmp_path_factory.mktemp("measured"), navigation=True)


def _truth_attitude_deg(reference) -> np.ndarray:
    """The in-process truth's pitch and roll at every step (its series: one sample per 60 s) [deg]."""
    series = reference.libration["series"]
    assert_allclose(np.diff(series["t_s"]), PERIOD_S, rtol=0, atol=1e-9)
    return np.column_stack([series["pitch_deg"], series["roll_deg"]])


def _step_attitudes(bag) -> np.ndarray:
    """The first measured attitude of each step (a re-published step repeats it), in step order."""
    steps = np.unique(bag.elements_step)
    assert np.array_equal(np.unique(bag.libration_step), steps)
    return bag.libration[[np.nonzero(bag.libration_step == k)[0][0] for k in steps]]


def test_the_graph_flies_the_librating_truth_as_in_process(shaped) -> None:
    run, _bag, ref = shaped
    assert ref.libration["withheld_share"] > 0.1  # the shaping works on this flight
    assert_flies_as_in_process(run.result, ref)


def test_the_bag_holds_the_truths_attitude_inside_the_envelope(shaped) -> None:
    _run, bag, ref = shaped
    measured_deg = np.degrees(_step_attitudes(bag)[:, :2])
    truth_deg = _truth_attitude_deg(ref)
    assert len(measured_deg) == len(truth_deg) + 1  # and the final step's
    assert_allclose(measured_deg[:-1], truth_deg, rtol=0, atol=1e-9)
    assert np.max(np.abs(measured_deg)) <= ENVELOPE_DEG


def test_the_bag_holds_the_attitude_sensors_measurements(measured) -> None:
    _run, bag, ref = measured
    held = _step_attitudes(bag)
    n = (len(held) - 1) // 2 * 2
    assert np.array_equal(held[0:n:2], held[1:n:2])  # one measurement per 120 s, held for 2 steps
    assert not np.array_equal(held[0:n - 2:2], held[2:n:2])
    truth_deg = _truth_attitude_deg(ref)
    noise = (np.degrees(held[0:n:2, :2]) - truth_deg[0:n:2]).ravel()
    sigma = SENSOR["libration_angle_sigma_deg"]
    assert 0.7 * sigma < np.std(noise) < 1.3 * sigma, np.std(noise)
    assert abs(np.mean(noise)) < 0.3 * sigma


def test_the_controllers_status_reports_the_envelope_and_the_current_withheld(shaped) -> None:
    """The controller's statuses on /diagnostics carry the measured pitch and roll of the step it
    shaped (inside the envelope here), the envelope's limits and the share of the law's current
    withheld, which at the end is the in-process flight's."""
    run, _bag, ref = shaped
    values = [s.values for s in read_health(run.bag).statuses if s.node.endswith("current_controller")]
    envelope = [v for v in values if "withheld_share" in v]
    assert envelope, "no controller status with the envelope's values"
    for v in envelope:
        assert float(v["pitch_limit_deg"]) == pytest.approx(ENVELOPE_DEG, rel=1e-9)
        assert float(v["roll_limit_deg"]) == pytest.approx(ENVELOPE_DEG, rel=1e-9)
        assert abs(float(v["pitch_deg"])) <= ENVELOPE_DEG and abs(float(v["roll_deg"])) <= ENVELOPE_DEG
    assert float(envelope[-1]["withheld_share"]) == pytest.approx(ref.libration["withheld_share"], rel=1e-6)


def _bag_angles_deg(bag_path) -> np.ndarray:
    """|pitch|, |roll| of each step's first LibrationState, deserialised by rosbags [deg]."""
    first: dict[int, tuple[float, float]] = {}
    with AnyReader([bag_path], default_typestore=edt_typestore()) as reader:
        conns = [c for c in reader.connections if c.msgtype == "edt_msgs/msg/LibrationState"]
        for conn, _t, data in reader.messages(connections=conns):
            msg = reader.deserialize(data, conn.msgtype)
            first.setdefault(int(msg.step), (msg.pitch_rad, msg.roll_rad))
    return np.abs(np.degrees(np.array([first[k] for k in sorted(first)])))


@pytest.mark.parametrize("case", ["shaped", "measured"])
def test_the_report_draws_the_libration_against_the_envelope(case: str, request: pytest.FixtureRequest,
                                                             tmp_path) -> None:
    """libration.png and a Libration section; the largest |pitch| and |roll| and their p99 are the
    bag's, the envelope and the share withheld the controller's (the in-process flight's share)."""
    run, _bag, ref = request.getfixturevalue(case)
    _summary, files = write_report(run.bag, tmp_path / "report", run_dir=run.run_dir)
    image = files["libration"]
    assert image.read_bytes().startswith(b"\x89PNG") and image.stat().st_size > 20_000
    text = files["summary"].read_text()
    assert "## Libration" in text and "](libration.png)" in text
    lib = json.loads(files["json"].read_text())["libration"]
    angles = _bag_angles_deg(run.bag)
    assert lib["max_abs_pitch_deg"] == np.max(angles[:, 0])
    assert lib["max_abs_roll_deg"] == np.max(angles[:, 1])
    assert lib["p99_abs_pitch_deg"] == pytest.approx(np.percentile(angles[:, 0], 99), rel=1e-12)
    assert lib["p99_abs_roll_deg"] == pytest.approx(np.percentile(angles[:, 1], 99), rel=1e-12)
    assert lib["steps"] == len(angles)
    assert lib["attitude"] == ("measured" if case == "measured" else "truth")
    assert lib["envelope_deg"] == [ENVELOPE_DEG, ENVELOPE_DEG] and lib["envelope_from"] == "/diagnostics"
    assert lib["withheld_share"] == pytest.approx(ref.libration["withheld_share"], rel=1e-6)
    assert "plasma" not in json.loads(files["json"].read_text())  # no ionosphere on this truth
