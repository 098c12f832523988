"""A realistic transfer through the graph: J2, IGRF-14, co-rotating plasma, 280 ohm and a 2 kW peak
power limit (``orbit_raising_realistic_2kw``), flown by ``edt transfer`` with the
environment-aware guidance, against the in-process sampled flight of the same algorithm. The graph
is composed in one process (test_composed.py: the same messages as separate processes; separated,
these 43,392 steps took 23 s of wall time and 30 s of CPU instead of 8.5 s and 9 s); the realistic
plant flies as separate processes in test_graph_modes.py (``paper on IGRF``).

Truths: the in-process flight (``edt simulate --control-period``, the same guidance and the same
controller clip, step for step); the limits written out here, checked on every ``TetherCurrent``
of the bag (|I| <= 5 A, P <= 2000 W, and P = I (I R - V_emf) from the message's own fields); the
issue's goals for the final mean elements.
"""

import math

import numpy as np
import pytest
from edt_tools.flight.engine import fly
from edt_tools.inputs.scenario import load_scenario
from graph_runner import run_transfer, step_commands
from numpy.testing import assert_allclose

SCENARIO = "orbit_raising_realistic_2kw"
PERIOD_S = 30.0


@pytest.fixture(scope="module")
def flown(tmp_path_factory: pytest.TempPathFactory):
    run = run_transfer(tmp_path_factory.mktemp("realistic"), SCENARIO, 5, PERIOD_S, timeout_s=1200.0,
                       extra=["--compose"])
    assert run.returncode == 0, f"edt transfer exited {run.returncode}: {run.stderr[-2000:]}"
    reference = fly(load_scenario(SCENARIO), control_period_s=PERIOD_S)
    return run, reference


def test_graph_equals_the_in_process_flight(flown) -> None:
    run, ref = flown
    assert_allclose(run.result["tof_s"], ref.flight_time_s, rtol=0, atol=1e-6)
    assert run.result["steps"] == ref.steps
    final = run.result["final"]
    assert_allclose(final["a_km"], ref.final[0], rtol=0, atol=1e-6)
    assert_allclose(final["e"], ref.final[1], rtol=0, atol=1e-9)


def test_graph_meets_the_goals_in_mean_elements(flown) -> None:
    run, ref = flown
    err = run.result["error"]  # the guidance node reports mean elements against the target
    assert abs(err["a_km"]) < 0.01, err
    assert abs(err["e"]) < 1e-5, err
    assert abs(err["i_deg"]) < 1e-4, err
    for key in ("a_km", "e", "i_deg"):
        assert_allclose(err[key], ref.extra_json()["mean_error"][key], rtol=0, atol=1e-9)


def test_every_bag_sample_is_within_both_limits(flown) -> None:
    run, ref = flown
    msgs = step_commands(run.bag)
    assert len(msgs) == run.result["steps"]
    current = np.array([m.current_a for m in msgs])
    emf = np.array([m.emf_v for m in msgs])
    power = np.array([m.power_w for m in msgs])
    assert np.max(np.abs(current)) <= 5.0
    assert np.max(power) <= 2000.0
    # the controller's R is its fit to the supply's telemetry: the truth's 280 ohm to its rounding
    supply_v = np.array([m.supply_voltage_v for m in msgs])
    assert_allclose(power, current * supply_v, rtol=1e-12, atol=1e-9)
    assert_allclose(power, current * (current * 280.0 - emf), rtol=1e-6, atol=1e-6)
    assert all(m.power_limit_w == 2000.0 for m in msgs)
    bounds = {m.limit_bound for m in msgs}
    assert bounds <= {"none", "current", "power"}, bounds
    assert math.isclose(np.max(power), ref.power.max_power_w, rel_tol=1e-12)
    assert np.max(np.abs(emf)) > 2000.0  # 15 km at 30 deg: kilovolts


def test_the_report_measures_the_errors_as_the_transfer_does(flown, tmp_path) -> None:
    """``edt report`` with the run's parameter files (the ``run`` folder beside the bag) knows the
    truth (J2): its errors are the truth's mean elements against the moved target, the transfer's
    own; a bag alone gives the osculating ones, and says so."""
    import json
    import shutil

    from edt_tools.cli.main import main as edt_main

    run, _ = flown
    alone = tmp_path / "alone" / "bag"
    shutil.copytree(run.bag, alone)
    for bag, kind, extra in ((run.bag, "mean", ["--run-dir", str(run.run_dir)]), (alone, "osculating", [])):
        out = tmp_path / f"report_{kind}"
        assert edt_main(["report", str(bag), "--out", str(out), "--quiet", *extra]) == 0, kind
        summary = json.loads((out / "summary.json").read_text())
        assert summary["error_kind"] == kind
        if kind == "mean":
            for key in ("a_km", "e", "i_deg", "raan_deg", "argp_deg"):
                assert_allclose(summary["error"][key], run.result["error"][key], rtol=0, atol=1e-9,
                                err_msg=key)
        else:
            assert abs(summary["error"]["a_km"] - run.result["error"]["a_km"]) > 1e-6
