"""A node that stops publishing (alive, but silent: SIGSTOP) shows STALE on /diagnostics, and the
controller's status tells the current the supply did not deliver.

The supervisor of ``edt transfer`` marks a managed node STALE once no status of it came for
``STALE_AFTER_S`` of wall time; the node's next status (SIGCONT) clears it. The flight is the
fault-free one: the plant never advances without the command of its step. The other faults of
docs/faults.md are checked on /diagnostics in the tests that inject them (test_node_faults.py,
test_rogue_publishers.py).

A supply weaker than the flight software believes (the truth's power limit, the plant's own; the
controller knows none) delivers less than commanded: the controller's status gives, per step the
plant reported flown, the commanded and delivered current and the shortfall, checked against the
bag's commands and elements.
"""

import json
import math
import os
import signal
import time
from pathlib import Path

import numpy as np
from edt_ros.diagnostics import STALE_AFTER_S
from edt_tools.bag_io.health import read_health
from edt_tools.bag_io.reader import read_bag
from fault_graph import LiveGraph, first_status, fly_faulted, last_status, reference, short_scenario
from numpy.testing import assert_allclose

ROOT = Path(__file__).resolve().parents[2]
SEGMENTS = 3
SUPPLY_W = 5000.0
"""The truth's supply limit [W]: the paper's 5 A against kilovolts of EMF needs more."""
STOPPED_S = STALE_AFTER_S + 1.0
"""How long the guidance is kept stopped [s]: past the staleness limit, within the DDS
participant lease (5 s)."""


def test_a_silent_node_goes_stale_and_back_to_ok(tmp_path: Path) -> None:
    sc = short_scenario()

    def hook(view, ev) -> None:
        fb = view.feedback
        pid = view.graph.nodes["guidance"].process.pid
        if "stopped_unix" not in ev and fb is not None and fb.elapsed_s >= 15000.0:
            os.kill(pid, signal.SIGSTOP)
            ev["stopped_unix"] = time.time()
        elif "continued_unix" not in ev and time.time() - ev.get("stopped_unix", math.inf) > STOPPED_S:
            os.kill(pid, signal.SIGCONT)
            ev["continued_unix"] = time.time()

    run = fly_faulted(tmp_path, sc, SEGMENTS, hook)
    assert run.error is None, run.error
    assert "continued_unix" in run.events, "stopped and continued mid-flight"
    stale, stale_s = first_status(run.bag_path, "guidance", "STALE", "no status for",
                                  run.events["stopped_unix"])
    assert stale is not None, "STALE on /diagnostics"
    assert STALE_AFTER_S <= stale_s <= STALE_AFTER_S + 1.5, stale_s
    back, back_s = first_status(run.bag_path, "guidance", "OK", "", run.events["continued_unix"])
    assert back is not None and back_s <= 1.5, (back, back_s)
    assert last_status(run.bag_path, "guidance").level == "OK"
    ref = reference(sc, SEGMENTS)
    assert_allclose(run.data["final"]["a_km"], ref.final[0], rtol=0, atol=1e-6)
    assert run.data["steps"] == ref.steps
    out = ROOT / "out" / "faults"
    out.mkdir(parents=True, exist_ok=True)
    (out / "measured_fault_diagnostics.json").write_text(json.dumps(
        {"silent_guidance": {"stale": stale.message, "stale_after_s": stale_s, "ok_again_after_s": back_s}},
        indent=2) + "\n")


def test_the_controller_reports_the_current_the_supply_did_not_deliver(tmp_path: Path) -> None:
    sc = short_scenario(delta_a_km=10.0, segments=1)
    with LiveGraph(tmp_path, sc, overrides={"plant": {"power_limit_w": SUPPLY_W}}) as g:
        g.fly(g.goal(segments=1))
        codes = g.close()
    assert all(code == 0 for code in codes.values()), codes
    bag = read_bag(g.bag_path)
    commanded = dict(zip(bag.current_step.tolist(), bag.current_a.tolist(), strict=True))
    delivered: dict[int, float] = {}
    for step, current_a in zip(bag.elements_step.tolist(), bag.elements_current_a.tolist(), strict=True):
        delivered.setdefault(step, current_a)  # a re-publish carries the 0 A held meanwhile
    reported = [s.values for s in read_health(g.bag_path).statuses
                if s.node.endswith("/current_controller") and int(s.values.get("delivered_step", -1)) >= 0]
    checked = [int(v["delivered_step"]) for v in reported if int(v["delivered_step"]) in commanded]
    assert len(set(checked)) >= 0.9 * len(commanded), (len(set(checked)), len(commanded))
    shortfalls = []
    for values in reported:
        step = int(values["delivered_step"])
        if step not in commanded:
            continue  # a command the recorder never got
        asked, flown = commanded[step], delivered[step + 1]
        assert_allclose([float(values["commanded_current_a"]), float(values["delivered_current_a"])],
                        [asked, flown], rtol=1e-8, atol=1e-12, err_msg=f"step {step}")
        assert_allclose(float(values["current_shortfall_a"]), abs(asked) - abs(flown), rtol=1e-8, atol=1e-7)
        shortfalls.append(abs(asked) - abs(flown))
    assert max(shortfalls) > 0.1, "the supply delivered less than commanded"
    assert np.max(np.abs(bag.elements_current_a)) <= sc.vehicle.current_limit_a
