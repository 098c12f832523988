"""Soak: ten transfers back to back through one running graph, goal after goal.

The same four node processes fly ten orbit-raising goals (a change of +15 km each, one segment,
60 s control period: about 260 steps each). After each transfer the resident memory of every node
is read from /proc/<pid>/status; none may grow by more than 10 % over its value after the first
transfer. The bag must hold every message of every step of all ten: each step once, one command
per step, the law of each goal and its end.
"""

import json
import math
import time
from pathlib import Path

import numpy as np
from edt_tools.bag_io.reader import read_bag
from fault_graph import (
    LiveGraph,
    assert_exact_copies,
    assert_flown_as_commanded,
    assert_unrecorded_only,
    duplicates,
    rss_kib,
    short_scenario,
)
from numpy.testing import assert_allclose

ROOT = Path(__file__).resolve().parents[2]
GOALS = 10
NODES = ("plant", "guidance", "current_controller", "recorder")


def test_ten_transfers_through_one_graph_without_memory_growth_or_lost_messages(tmp_path: Path) -> None:
    sc = short_scenario(delta_a_km=15.0, segments=1)
    change = [15.0, 0.0, 0.0, 0.0, 0.0]
    rss: list[dict[str, int]] = []
    results = []
    t0 = time.monotonic()
    with LiveGraph(tmp_path, sc) as g:
        for k in range(GOALS):
            result = g.fly(g.goal(segments=1, change=change), timeout_s=120.0)
            assert result.error_code == 0, f"goal {k}: {result.message}"
            results.append(result)
            g.spin_for(0.3)  # the recorder drains and flushes
            rss.append({n: rss_kib(g.pid(n)) for n in NODES})
        wall = time.monotonic() - t0
        codes = g.close()
    assert all(c == 0 for c in codes.values()), codes
    growth = {n: rss[-1][n] / rss[0][n] - 1.0 for n in NODES}
    assert all(v <= 0.10 for v in growth.values()), f"resident memory growth after the first: {growth}"
    # each goal raised a by 15 km (to its osculating band) from where the last one ended
    finals = np.array([r.final_elements.a_km for r in results])
    assert_allclose(np.diff(finals), 15.0, atol=3.0)
    bag = read_bag(g.bag_path)
    last = int(bag.elements_step.max())
    assert_allclose(np.unique(bag.elements_step), np.arange(last + 1), err_msg="every step recorded")
    assert set(bag.current_step.tolist()) <= set(range(last)), "commands only for steps flown"
    assert_unrecorded_only(bag)  # a command for every step (but the start-up race of fault_graph)
    assert_exact_copies(bag)  # a step re-published for a late subscriber is the same message
    assert_flown_as_commanded(bag)
    republished = sum(c - 1 for c in duplicates(bag.elements_step).values())
    steps = sum(int(round(r.flight_time_s / 60.0)) for r in results)
    assert steps == last, f"the goals flew {steps} steps, the bag holds {last}"
    active = [law for law in bag.laws if law.active]
    assert len(active) == GOALS and sum(not law.active for law in bag.laws) == GOALS
    out = ROOT / "out" / "faults"
    out.mkdir(parents=True, exist_ok=True)
    (out / "measured_soak.json").write_text(json.dumps({
        "goals": GOALS, "steps": last, "wall_s": wall, "republished_steps": republished,
        "rss_kib_after_each": rss,
        "growth_after_first": growth,
        "max_abs_growth_kib": {n: max(r[n] for r in rss) - rss[0][n] for n in NODES},
        "final_a_km": finals.tolist(), "messages": {t: len(v) for t, v in bag.raw.items()},
        "steps_per_goal": [int(round(r.flight_time_s / 60.0)) for r in results],
        "max_abs_current_a": float(np.max(np.abs(bag.current_a))), "limit_ok": bool(
            np.max(np.abs(bag.current_a)) <= sc.vehicle.current_limit_a + 1e-12),
        "first_final_error_a_km": float(finals[0] - (6878.0 + 15.0)),
        "mean_steps_per_s": last / wall if wall else math.nan}, indent=2) + "\n")
