"""Beyond the paper, through the node graph: the precise guidance mode and the overdrive current law.

``edt transfer --guidance precise [--overdrive K]`` (separate processes; composed for K = inf;
the Transfer goal's guidance_mode and overdrive fields) against the in-process sampled flight at
the same control period: the same laws (the trim included), the same final elements to round-off, the precise
accuracy goal, and the law messages in the bag recording the mode and the overdrive.
"""

import dataclasses
import math

import numpy as np
import pytest
from edt_tools.bag_io.reader import read_bag
from edt_tools.flight.engine import fly
from edt_tools.inputs.scenario import load_scenario
from graph_runner import run_transfer
from numpy.testing import assert_allclose

GOAL = np.array([0.01, 1e-6, 1e-4, 1e-4, 0.01])  # a km, e, i deg, Omega deg, omega deg


@pytest.mark.parametrize("overdrive,compose", [("1", False), ("inf", True)],
                         ids=["1-separated", "inf-composed"])
def test_precise_orbit_raising_through_the_graph(tmp_path, overdrive: str, compose: bool) -> None:
    run = run_transfer(tmp_path, "orbit_raising", 5, 60.0,
                       extra=["--guidance", "precise", "--overdrive", overdrive,
                              *(["--compose"] if compose else [])])
    assert run.returncode == 0, run.stderr[-2000:]
    sc = load_scenario("orbit_raising")
    sc = dataclasses.replace(sc, options=dataclasses.replace(sc.options, mode="precise",
                                                             overdrive=float(overdrive)))
    ref = fly(sc, control_period_s=60.0)
    data = run.result
    assert data["guidance"] == "precise"
    assert data["overdrive"] == (overdrive if overdrive == "inf" else float(overdrive))
    assert_allclose(data["final"]["a_km"], ref.final[0], rtol=0, atol=1e-6)
    assert_allclose(data["final"]["e"], ref.final[1], rtol=0, atol=1e-9)
    assert data["steps"] == ref.steps
    err = data["error"]
    ours = np.abs([err["a_km"], err["e"], err["i_deg"], err["raan_deg"], err["argp_deg"]])
    assert np.all(ours <= GOAL), ours
    bag = read_bag(run.bag)
    active = [law for law in bag.laws if law.active]
    assert len(active) == len(ref.laws)
    assert_allclose([law.x_a for law in active], [law.x_a for law in ref.laws], rtol=0, atol=1e-12)
    assert [law.guidance_mode for law in active] == ["precise"] * len(active)
    expected_k = [math.inf if law.overdrive == math.inf else law.overdrive for law in ref.laws]
    assert [law.overdrive for law in active] == expected_k
    assert active[-1].overdrive == 1.0  # the trim
    assert np.max(np.abs(bag.current_a)) <= sc.vehicle.current_limit_a
