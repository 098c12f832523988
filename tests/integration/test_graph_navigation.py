"""The graph with a navigation sensor: the flight software sees only measured elements.

``edt transfer`` on an IGRF/J2 plant with a GPS-grade ``navigation:`` block (the real
executables: as separate processes for Eq. 11, composed in one process for the costate law, as
test_composed.py shows the same messages). Truths used here, outside the code under test:
- the plant publishes the measurement on ``elements`` and the truth on ``elements_truth`` for the
  same steps; at a fix the measurement is the truth plus Gaussian noise of the configured sigma
  per axis, so the RMS of (measured - truth) over ~10^3 fixes is sigma within 15 %;
- the controller never saw the truth: every command in the bag is, to the bit, what a
  ``CurrentController`` on the onboard model computes from the law in hand and that step's
  *measured* elements, and for most steps not what it computes from the truth's;
- the graph flies what ``edt simulate`` flies (the same seed, the same sensor draws): the same
  steps and the same truth at the end; the transfer's errors are the truth's, the flight
  software's belief is reported beside them;
- the truth's mean a moved towards the target (the flight did its job on the truth).
"""

import copy
from itertools import pairwise
from pathlib import Path

import numpy as np
import pytest
import yaml
from edt_core.guidance.law.current_controller import CurrentController
from edt_core.physics.sim_time import NS_PER_S
from edt_guidance.law_message import law_of_message
from edt_tools.bag_io.typestore import edt_typestore
from edt_tools.flight.engine import fly
from edt_tools.inputs.scenario import load_scenario
from graph_runner import run_transfer
from numpy.testing import assert_allclose
from rosbags.highlevel import AnyReader

PERIOD_S = 10.0
SIGMA_M = 10.0
RAISE_KM = 5.0
SCENARIO = {
    "name": "navigation_graph",
    "vehicle": {"mass_kg": 1000, "tether_length_km": 15, "current_limit_A": 5, "tether_resistance_ohm": 280},
    "initial": {"a_km": 6878.0, "e": 0.02, "i_deg": 30, "raan_deg": 0, "argp_deg": 30, "nu_deg": 0},
    "change": {"a_km": RAISE_KM},
    "environment": {"gravity": "j2", "field": "igrf", "igrf_degree": 13, "epoch_utc": "2003-01-01T00:00:00Z",
                    "plasma": "corotating"},
    "guidance": {"segments": 1, "mode": "precise", "free": ["argp", "raan"]},
    "navigation": {"position_sigma_m": SIGMA_M, "velocity_sigma_m_s": 0.05, "period_s": 10, "seed": 7},
}


def topic_messages(bag: Path) -> dict[str, list]:
    """Every message of the bag by topic's last name, in order."""
    out: dict[str, list] = {}
    with AnyReader([bag], default_typestore=edt_typestore()) as reader:
        for conn, _t, data in reader.messages():
            out.setdefault(conn.topic.rsplit("/", 1)[-1], []).append(reader.deserialize(data, conn.msgtype))
    return out


def state(msg) -> np.ndarray:
    return np.concatenate([np.asarray(msg.position_km, dtype=float),
                           np.asarray(msg.velocity_km_s, dtype=float)])


def elements(msg) -> np.ndarray:
    return np.array([msg.a_km, msg.e, msg.inclination_rad, msg.raan_rad, msg.argp_rad, msg.true_anomaly_rad])


def stamp_ns(msg) -> int:
    return msg.header.stamp.sec * NS_PER_S + msg.header.stamp.nanosec


LAWS = {"eq11": {}, "costate": {"law": "costate", "overdrive": "inf"}}
"""The main segment's law: Eq. 11, or the costate law (the Landsat campaigns' main segments)."""
NOISY_SHARE = {"eq11": 0.5, "costate": 0.2}
"""Least share of the commands that the noise changes: Eq. 11's current is a smooth function of
the state; the bang-bang costate law sits on +-I_max away from its switches, so there it is
mostly the trims' commands (Eq. 11) and the switches that the noise moves."""
COMPOSED = {"costate"}
"""The laws flown composed (``--compose``); the others as separate processes."""


@pytest.fixture(scope="module", params=list(LAWS))
def flown(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory):
    tmp = tmp_path_factory.mktemp(f"navigation_{request.param}")
    config = tmp / "scenario.yaml"
    data = copy.deepcopy(SCENARIO)
    data["guidance"].update(LAWS[request.param])
    config.write_text(yaml.safe_dump(data))
    run = run_transfer(tmp / "graph", config, 1, PERIOD_S, timeout_s=900.0,
                       extra=["--compose"] if request.param in COMPOSED else None)
    assert run.returncode == 0, f"edt transfer exited {run.returncode}: {run.stderr[-2000:]}"
    scenario = load_scenario(path=config)
    return scenario, run, topic_messages(run.bag), fly(scenario, control_period_s=PERIOD_S), request.param


def test_the_bag_holds_the_measured_and_the_true_elements_of_every_step(flown) -> None:
    _, _, bag, _, _ = flown
    measured, truth = bag["elements"], bag["elements_truth"]
    assert [m.step for m in measured] == [t.step for t in truth] == list(range(len(truth)))
    assert [stamp_ns(m) for m in measured] == [stamp_ns(t) for t in truth]
    assert not any(t.fix for t in truth) and sum(m.fix for m in measured) > 0.9 * len(measured)
    noise_m = np.array([1e3 * (state(m)[:3] - state(t)[:3]) for m, t in zip(measured, truth, strict=True)
                        if m.fix])
    rms_m = np.sqrt(np.mean(noise_m**2, axis=0))
    assert_allclose(rms_m, SIGMA_M, rtol=0.15, err_msg="RMS of measured - truth per axis at the fixes")


def test_every_command_is_computed_from_the_measured_elements_only(flown) -> None:
    scenario, _, bag, _, law_name = flown
    by_step = {m.step: m for m in bag["elements"]}
    truth_by_step = {t.step: t for t in bag["elements_truth"]}
    laws = [law for law in map(law_of_message, bag["current_law"]) if law is not None]
    controller = CurrentController(scenario.onboard.model, scenario.onboard.vehicle.current_limit_a)
    commands = [c for c in bag["tether_current"] if c.law_active]
    assert len(commands) > 100
    spans = [(law.start_ns, law.end_ns) for law in laws]
    assert all(b[0] == a[1] for a, b in pairwise(spans)), f"a law is missing from the bag: {spans}"
    differs = 0
    for command in commands:
        msg = by_step[command.step]
        t_ns = stamp_ns(msg)
        law = [law for law in laws if law.covers(t_ns)][-1]
        seen = controller.command(law, t_ns, state(msg), elements(msg), PERIOD_S)
        assert seen.current_a == command.current_a, f"step {command.step}"
        true_msg = truth_by_step[command.step]
        on_truth = controller.command(law, t_ns, state(true_msg), elements(true_msg), PERIOD_S)
        differs += on_truth.current_a != seen.current_a
    assert differs > NOISY_SHARE[law_name] * len(commands), (
        f"only {differs} of {len(commands)} commands depend on the noise")


def test_the_graph_flies_what_simulate_flies_and_reports_the_truths_errors(flown) -> None:
    scenario, run, bag, ref, _ = flown
    result = run.result
    assert result["steps"] == ref.steps
    assert_allclose(result["tof_s"], ref.flight_time_s, rtol=0, atol=1e-6)
    final_truth = bag["elements_truth"][-1]
    assert_allclose(result["final"]["a_km"], final_truth.a_km, rtol=0, atol=0)
    assert_allclose(result["final"]["a_km"], ref.final[0], rtol=0, atol=1e-6)
    assert_allclose(result["final"]["e"], ref.final[1], rtol=0, atol=1e-9)
    assert result["error_kind"] == ref.error_kind == "mean"
    for key, index in (("a_km", 0), ("e", 1)):
        assert_allclose(result["error"][key], ref.errors[index], rtol=0, atol=1e-6, err_msg=key)
        assert_allclose(result["estimated_error"][key], ref.estimated_errors[index], rtol=0, atol=1e-6,
                        err_msg=f"estimated {key}")
    # on the truth the orbit was raised: from 5 km short of the target to well within 1 km of it
    assert abs(result["error"]["a_km"]) < 0.2 * RAISE_KM


def test_the_report_of_the_bag_gives_the_truths_final_elements(flown, tmp_path: Path) -> None:
    import json

    from edt_tools.cli.main import main as edt_main

    _, run, bag, _, _ = flown
    out = tmp_path / "report"
    assert edt_main(["report", str(run.bag), "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    final_truth = bag["elements_truth"][-1]
    assert summary["final"]["a_km"] == final_truth.a_km
    assert summary["final"]["a_km"] != bag["elements"][-1].a_km, "the measurement is not the final"


def test_the_guidance_reports_its_estimated_errors_on_diagnostics(flown) -> None:
    """The guidance's last status carries the terminal phase's estimate at its last judgement: the
    transfer's estimated errors (the belief at the end, from the same fixes) to a thousandth of
    each goal, and the truth's errors within the goals."""
    _, run, bag, _, law_name = flown
    statuses = [s for array in bag["diagnostics"] for s in array.status if s.name.endswith("guidance")]
    judged = [{kv.key: kv.value for kv in s.values} for s in statuses
              if any(kv.key == "estimated_error_a_km" for kv in s.values)]
    assert judged, f"{law_name}: no guidance status with an estimated error"
    last = judged[-1]
    result = run.result
    for key, goal in (("a_km", 0.01), ("e", 1e-5), ("i_deg", 1e-4)):
        assert_allclose(float(last[f"estimated_error_{key}"]), result["estimated_error"][key], rtol=0,
                        atol=1e-3 * goal, err_msg=f"{law_name}: {key}")
        assert abs(float(last[f"estimated_error_{key}"]) - result["error"][key]) < goal, (law_name, key)


SSO_ONE_REVOLUTION = {
    "name": "navigation_sso_60s",
    "vehicle": {"mass_kg": 1000, "tether_length_km": 15, "current_limit_A": 5, "tether_resistance_ohm": 280},
    "initial": {"a_km": 6961, "e": 0.001, "i_deg": 98.2, "raan_deg": 90.4, "argp_deg": 4.7, "nu_deg": 0},
    "change": {"a_km": -0.6},
    "environment": SCENARIO["environment"],
    "guidance": {"segments": 1, "mode": "precise", "free": ["argp", "raan"]},
    "navigation": {"position_sigma_m": 10, "velocity_sigma_m_s": 0.05, "period_s": 60, "seed": 1},
}
"""A main segment of exactly one revolution of 60 s fixes: the first trim's estimate takes every
fix of that revolution, the start's included."""


def test_the_graph_keeps_the_fix_of_the_goals_start(tmp_path: Path) -> None:
    """The first trim is estimated from the fixes of the main segment's revolution, the one taken at
    the goal's start included: the graph flies the in-process flight's laws and final elements."""
    config = tmp_path / "scenario.yaml"
    config.write_text(yaml.safe_dump(SSO_ONE_REVOLUTION))
    run = run_transfer(tmp_path / "graph", config, 1, 60.0, bag=False, extra=["--compose"], timeout_s=600.0)
    assert run.returncode == 0, run.stderr[-2000:]
    ref = fly(load_scenario(path=config), control_period_s=60.0)
    laws = run.result["laws"]
    assert len(laws) == len(ref.laws) >= 2
    for k, (flown, planned) in enumerate(zip(laws, ref.laws, strict=True)):
        assert_allclose(flown["X_A"], planned.x_a, rtol=0, atol=1e-12, err_msg=f"law {k}")
    assert_allclose(run.result["final"]["a_km"], ref.final[0], rtol=0, atol=1e-9)
    assert_allclose(np.radians(run.result["final"]["argp_deg"]), ref.final[4], rtol=0, atol=1e-9)
