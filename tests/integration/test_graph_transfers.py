"""Full transfers through the node graph, asserted on the recorded bag and the JSON result.

Each case flies ``edt transfer`` (plant, guidance, controller and recorder in a domain of their
own: as separate processes, or composed in one process for the long transfers, which
test_composed.py shows record the same messages) and the same scenario with ``edt simulate``'s
sampled mode in-process at the same control period. The graph only transports messages between
the same algorithms, so the final elements must agree to round-off; the flight must land in the
paper's bands; and the bag must hold every message of every step.
"""

import math
from pathlib import Path

import numpy as np
import pytest
from edt_tools.bag_io.reader import read_bag
from edt_tools.flight.engine import FlightResult, fly
from edt_tools.inputs.scenario import load_scenario
from graph_runner import GraphRun, run_transfer
from numpy.testing import assert_allclose
from support.paper_bands import NAMES, PAPER, TO_PRINTED, half_amplitude, verdict

# (scenario, segments, control period [s], composed): every case at the default 10 s but the
# inclination change (290,000 steps at 10 s), flown at 60 s to bound the run time; Landsat at 10 s
# is the 302,800-step transfer of the throughput goal. The shortest flies separated, the long
# ones composed.
CASES = [("orbit_raising", 1, 10.0, False), ("orbit_raising", 5, 10.0, True),
         ("inclination_change", 5, 60.0, True), ("landsat", 5, 10.0, True)]


@pytest.fixture(scope="module", params=CASES,
                ids=lambda c: f"{c[0]}-{c[1]}seg-{c[2]:g}s-{'composed' if c[3] else 'separated'}")
def flown(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
          ) -> tuple[tuple, GraphRun, FlightResult]:
    name, segments, period, composed = request.param
    run = run_transfer(tmp_path_factory.mktemp(f"{name}_{segments}"), name, segments, period,
                       extra=["--compose"] if composed else None)
    assert run.returncode == 0, f"edt transfer exited {run.returncode}: {run.stderr[-2000:]}"
    reference = fly(load_scenario(name), segments=segments, control_period_s=period)
    return request.param, run, reference


def test_final_elements_equal_in_process_sampled_flight(flown) -> None:
    case, run, ref = flown
    final = run.result["final"]
    assert_allclose(final["a_km"], ref.final[0], rtol=0, atol=1e-6, err_msg=f"{case} a")
    assert_allclose(final["e"], ref.final[1], rtol=0, atol=1e-9, err_msg=f"{case} e")
    for key, k in (("i_deg", 2), ("raan_deg", 3), ("argp_deg", 4)):
        diff = (final[key] - math.degrees(ref.final[k]) + 180.0) % 360.0 - 180.0
        assert abs(diff) <= 1e-6, f"{case} {key}: graph {final[key]}, in-process {math.degrees(ref.final[k])}"
    assert_allclose(run.result["tof_s"], ref.flight_time_s, rtol=0, atol=1e-6, err_msg=str(case))
    assert run.result["steps"] == ref.steps, case


def test_lands_within_the_paper_bands(flown) -> None:
    case, run, ref = flown
    key = (case[0], case[1])
    scenario = load_scenario(case[0])
    h = half_amplitude(scenario, ref)
    err = run.result["error"]
    ours = np.array([err["a_km"], err["e"], err["i_deg"], err["raan_deg"], err["argp_deg"]])
    for k in range(5):
        label = f"{case} {NAMES[k]}: graph {ours[k]:.5g}, paper {PAPER[key].values[k]:.5g}, h {h[k]:.3g}"
        assert verdict(key, k, ours[k], h[k]) != "FAIL", label


def test_bag_has_every_step_and_respects_the_limit(flown) -> None:
    case, run, ref = flown
    bag = read_bag(run.bag)
    steps = run.result["steps"]
    assert_allclose(bag.elements_step, np.arange(steps + 1), err_msg=f"{case} elements per step")
    assert_allclose(bag.current_step, np.arange(steps), err_msg=f"{case} one command per step")
    assert np.all(np.diff(bag.elements_t_s) > 0), case
    limit = load_scenario(case[0]).vehicle.current_limit_a
    assert np.max(np.abs(bag.current_a)) <= limit, case
    # the guidance polls the commands: its largest |I| is still the bag's, exactly
    assert run.result["max_abs_current_A"] == np.max(np.abs(bag.current_a)), case
    assert np.all(bag.law_active), case
    active = [law for law in bag.laws if law.active]
    assert len(active) == case[1] and not bag.laws[-1].active, case
    assert_allclose([law.x_a for law in active], [law.x_a for law in ref.laws], rtol=0, atol=1e-12,
                    err_msg=f"{case} laws")
    # the elements message carries the current flown over the period that ended there
    assert_allclose(bag.elements_current_a[1:], bag.current_a, rtol=0, atol=0, err_msg=str(case))
    assert_allclose(bag.elements[-1, 0], ref.final[0], rtol=0, atol=1e-6, err_msg=str(case))


def test_same_inputs_give_the_same_bag(tmp_path: Path) -> None:
    runs = [run_transfer(tmp_path / f"run{k}", "orbit_raising", 1, 60.0, extra=["--compose"])
            for k in range(2)]
    for run in runs:
        assert run.returncode == 0, run.stderr[-2000:]
    first, second = (read_bag(run.bag) for run in runs)
    for field in ("elements_step", "elements", "elements_t_s", "current_step", "current_a",
                  "unclipped_current_a", "saturated"):
        a, b = getattr(first, field), getattr(second, field)
        assert a.shape == b.shape and np.array_equal(a, b), field
    assert [law.x_a.tolist() for law in first.laws] == [law.x_a.tolist() for law in second.laws]


def test_errors_scale_like_the_json_result(flown) -> None:
    """The JSON error is final minus target in degrees, angles in (-180, 180]."""
    case, run, ref = flown
    err = run.result["error"]
    expected = ref.errors * TO_PRINTED
    assert_allclose([err["a_km"], err["e"], err["i_deg"], err["raan_deg"], err["argp_deg"]], expected,
                    rtol=0, atol=1e-6, err_msg=str(case))
    assert all(-180.0 < err[k] <= 180.0 for k in ("i_deg", "raan_deg", "argp_deg"))
