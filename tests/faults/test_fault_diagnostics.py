"""A node that stops publishing (alive, but silent: SIGSTOP) shows STALE on /diagnostics.

The supervisor of ``edt transfer`` marks a managed node STALE once no status of it came for
``STALE_AFTER_S`` of wall time; the node's next status (SIGCONT) clears it. The flight is the
fault-free one: the plant never advances without the command of its step. The other faults of
docs/faults.md are checked on /diagnostics in the tests that inject them (test_node_faults.py,
test_rogue_publishers.py).
"""

import json
import math
import os
import signal
import time
from pathlib import Path

from edt_ros.diagnostics import STALE_AFTER_S
from fault_graph import first_status, fly_faulted, last_status, reference, short_scenario
from numpy.testing import assert_allclose

ROOT = Path(__file__).resolve().parents[2]
SEGMENTS = 3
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
