"""Faults injected into the running graph (separate processes, kill -9 mid-transfer, lossy links).

Every case is asserted on what the recorder wrote (the bag), on the result, and on process
state; never on log text. The short transfer (orbit raising by 40 km from the paper's orbit,
3 segments at a 60 s control period: 726 steps) keeps each case to seconds.

The machine may be loaded (2 cores shared with benchmarks): a fault is injected when something
observable says the flight is where the case needs it (feedback, the bag on disk, a command in
the bag), every wait is for an observable condition with a generous limit, and what is asserted
is the invariant (no step flown without its command, a held step carries 0 A, the flight equals
the fault-free one), never a count that depends on how fast the processes ran.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from edt_ros.diagnostics import STALE_AFTER_S
from edt_tools.bag_io.health import read_health
from edt_tools.bag_io.reader import read_bag
from edt_tools.bag_io.recovery import bag_is_complete, mcap_file, reindex_bag
from edt_tools.graph.dds_network import with_discovery_range
from fault_graph import (
    HERE,
    PERIOD_S,
    LiveGraph,
    Supervision,
    alive,
    assert_flown_as_commanded,
    assert_unrecorded_only,
    bag_so_far,
    band_violations,
    cpu_seconds,
    duplicates,
    errors_printed,
    first_status,
    fly_faulted,
    last_status,
    law_window_s,
    reference,
    short_scenario,
    stamps_ns,
    unrecorded_commands,
)
from numpy.testing import assert_allclose
from support.paper_bands import TO_PRINTED
from support.ros_domains import unique_domain

ROOT = HERE.parents[1]
SEGMENTS = 3
FINE_FEEDBACK = {"guidance": {"feedback_period_steps": 20}}
MEASURED: dict[str, dict] = {}
"""Figures of each case, written to out/faults/measured.json for docs/faults.md."""
LOSSY_TIMEOUT_S = 0.1
"""The plant's command timeout behind the lossy link [s]."""
STALE_SHOWS_S = 1.0
"""A dead node's STALE status is sent within this long of the supervisor seeing it dead [s]."""


@pytest.fixture(scope="module", autouse=True)
def write_measured():
    yield
    out = ROOT / "out" / "faults"
    out.mkdir(parents=True, exist_ok=True)
    path = out / "measured_node_faults.json"
    old = json.loads(path.read_text()) if path.exists() else {}
    old.update(MEASURED)
    path.write_text(json.dumps(old, indent=2, default=float) + "\n")


def assert_same_final(data: dict, ref) -> None:
    final = data["final"]
    assert_allclose(final["a_km"], ref.final[0], rtol=0, atol=1e-6)
    assert_allclose(final["e"], ref.final[1], rtol=0, atol=1e-9)
    assert data["steps"] == ref.steps


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT], ids=["kill-9", "SIGINT"])
def test_controller_killed_plant_holds_zero_amps_then_restarted_transfer_completes(tmp_path: Path,
                                                                                   sig) -> None:
    sc = short_scenario()

    def hook(view, ev):
        fb = view.feedback
        if "kill_wall" not in ev and fb is not None and fb.elapsed_s >= 20000.0:
            view.graph.nodes["current_controller"].process.send_signal(sig)
            ev["kill_wall"], ev["kill_sim"], ev["kill_unix"] = time.monotonic(), fb.elapsed_s, time.time()
        if "kill_wall" in ev and "restart_wall" not in ev and view.restarts.get("current_controller"):
            ev["restart_wall"] = time.monotonic()

    run = fly_faulted(tmp_path, sc, SEGMENTS, hook, Supervision(restart_delay_s=2.5),
                      overrides={"plant": {"command_timeout_s": 1.0}, **FINE_FEEDBACK})
    assert run.error is None, run.error
    assert run.data["restarts"] == {"current_controller": 1}
    ref = reference(sc, SEGMENTS)
    # the plant flew nothing while no command came: the flight is the fault-free one, exactly
    assert_same_final(run.data, ref)
    bag = run.bag
    assert_allclose(np.unique(bag.elements_step), np.arange(ref.steps + 1))
    held = duplicates(bag.elements_step)
    step = max(held, key=held.get)  # the step the plant waited on while the controller was down
    assert step * PERIOD_S >= run.events["kill_sim"]
    for k in held:  # every re-published step: the same state and stamp, the flown current or 0 A
        rows = bag.elements_step == k
        assert np.all(bag.elements[rows] == bag.elements[rows][0]), f"step {k}: sim time advanced"
        assert len(set(stamps_ns(bag.elements_t_s[rows]))) == 1, k
        assert len(set(bag.elements_current_a[rows]) - {0.0}) <= 1, (k, bag.elements_current_a[rows])
    currents = bag.elements_current_a[bag.elements_step == step]
    assert len(currents) >= 2 and np.any(currents == 0.0) and np.any(currents != 0.0), (
        f"step {step}: the original carries the flown current, a re-publish after the command "
        f"timeout 0 A (held): {currents}")
    # the bag may lack the restarted controller's first commands (sent before its writer matched
    # the recorder) and, after a kill, the killed one's last (never acknowledged); the currents
    # flown for them are checked against the law
    assert_unrecorded_only(bag, starts=(0, step), ends=(step - 1,))
    assert_flown_as_commanded(bag)
    assert bag.law_active.all()
    # on /diagnostics: the supervisor marks the dead controller STALE, the plant WARNs that it holds
    # 0 A for the missing command (within its command timeout), and both are OK again at the end
    stale, stale_s = first_status(run.bag_path, "current_controller", "STALE", "process ",
                                  run.events["kill_unix"])
    held, held_s = first_status(run.bag_path, "plant", "WARN", f"no command for step {step}: holding 0 A",
                                run.events["kill_unix"])
    # SIGINT: the node flushes its writers (up to 2 s) before it exits, silent meanwhile
    shows_s = STALE_SHOWS_S if sig == signal.SIGKILL else STALE_AFTER_S + STALE_SHOWS_S
    assert stale is not None and stale_s <= shows_s, (stale, stale_s)
    assert held is not None and held_s <= 1.0 + STALE_SHOWS_S, (held, held_s)
    assert last_status(run.bag_path, "current_controller").level == "OK"
    assert last_status(run.bag_path, "plant").level == "OK"
    MEASURED[f"controller_{sig.name}"] = {
        "stale": [stale.message, stale_s], "plant_warn": [held.message, held_s],
        "held_step": step, "republished": len(currents) - 1, "unrecorded_commands": unrecorded_commands(bag),
        "dead_wall_s": run.events["restart_wall"] - run.events["kill_wall"],
        "final_a_error_km": run.data["error"]["a_km"], "reference_a_error_km": float(ref.errors[0]),
        "steps": run.data["steps"], "wall_s": run.wall_s}


def test_guidance_killed_mid_segment_controller_flies_to_segment_end_then_zero_amps_and_goal_is_resent(
        tmp_path: Path) -> None:
    sc = short_scenario()

    def hook(view, ev):
        active = [law for law in view.laws if law.active]
        fb = view.feedback
        if "kill_wall" in ev:
            if "restored" not in ev and any(law.segment_count < SEGMENTS for law in active):
                # the resent goal flies: segment boundaries wait for their law again
                ev["probe"].set_parameter("current_controller", "law_timeout_s", 30.0)
                ev["restored"] = True
            return
        # kill the guidance 20 steps into segment 1 (its law delivered to all)
        if fb is None or not active or active[-1].segment_index != 1 or fb.segment_index != 1:
            return
        if fb.elapsed_s < law_window_s(active[-1])[0] + 20 * PERIOD_S:
            return
        view.graph.nodes["guidance"].process.kill()
        ev["kill_wall"], ev["kill_unix"] = time.monotonic(), time.time()
        # until now the controller waited (30 s) at a boundary for the next law, however long a
        # re-plan took; from now on the guidance is lost 0.5 s after the segment's end
        ev["probe"].set_parameter("current_controller", "law_timeout_s", 0.5)
        # the case is a guidance still dead at the segment end: hold the orchestrator (no restart)
        # until the bag shows the controller coasting (a 0 A command without a law)
        deadline = time.monotonic() + 60.0
        while (bag := bag_so_far(tmp_path / "bag")) is None or bag.law_active.all():
            assert time.monotonic() < deadline, "the controller did not coast after the segment end"
            time.sleep(0.1)
        ev["coast_seen_wall"], ev["hook_done_unix"] = time.monotonic(), time.time()

    run = fly_faulted(tmp_path, sc, SEGMENTS, hook, Supervision(restart_delay_s=1.0), overrides=FINE_FEEDBACK)
    assert run.error is None, run.error
    assert run.data["restarts"] == {"guidance": 1}
    bag = run.bag
    active = [law for law in bag.laws if law.active]
    first = [law for law in active if law.segment_count == SEGMENTS]
    resent = active[len(first):]
    last = first[-1]  # the law in hand when the guidance died (segment 1, or 2 if the kill was late)
    assert last.segment_index >= 1 and [law.segment_index for law in first] == list(range(len(first)))
    left = SEGMENTS - last.segment_index
    assert [(law.segment_index, law.segment_count) for law in resent] == [(k, left) for k in range(left)], \
        "the resent goal asks for the interrupted segment and those after it"
    assert not bag.laws[-1].active
    start, end = law_window_s(last)
    new_start, _ = law_window_s(resent[0])
    assert end <= new_start
    t = bag.current_t_s
    # the last law flown to its segment's planned end ...
    flown = (t >= start) & (t < end)
    assert flown.sum() >= 5
    assert bag.law_active[flown].all() and np.all(np.abs(bag.current_a[flown]) > 0)
    # ... then 0 A, law inactive, until the restarted guidance's law takes over
    resumed = np.nonzero((t >= end) & bag.law_active)[0][0]
    coast = (t >= end) & (np.arange(len(t)) < resumed)
    assert coast.sum() >= 1, "the guidance was dead at the segment end"
    assert np.all(bag.current_a[coast] == 0.0) and not bag.law_active[coast].any()
    assert t[resumed] >= new_start
    assert_unrecorded_only(bag)
    assert_flown_as_commanded(bag, agree=False)  # a re-published step may meet the new law
    # the transfer completes within the bands of the same transfer without the fault
    ref = reference(sc, SEGMENTS)
    assert band_violations(sc, ref, errors_printed(run.data)) == []
    # on /diagnostics: the controller ERRORs once it lost the law (at most the coast seen in the bag
    # later), the guidance is STALE once the supervisor looks again (the hook held it until then)
    lost, lost_s = first_status(run.bag_path, "current_controller", "ERROR", "law lost",
                                run.events["kill_unix"])
    assert lost is not None and lost_s <= run.events["hook_done_unix"] - run.events["kill_unix"] + 1.0, lost_s
    stale, stale_s = first_status(run.bag_path, "guidance", "STALE", "process was killed by SIGKILL",
                                  run.events["hook_done_unix"])
    assert stale is not None and stale_s <= STALE_SHOWS_S, (stale, stale_s)
    assert last_status(run.bag_path, "current_controller").level == "OK", "a new law: OK again"
    # the restarted guidance: OK and flying once it has the resent goal
    back, back_s = first_status(run.bag_path, "guidance", "OK", "flying segment",
                                float(stale.values["wall_time_s"]))
    assert back is not None, "the restarted guidance flies the resent goal"
    MEASURED["guidance_killed"] = {
        "guidance_ok_again": [back.message, back_s], "controller_error": [lost.message, lost_s],
        "stale": [stale.message, stale_s],
        "interrupted_segment": int(last.segment_index), "segment_end_s": end, "new_law_start_s": new_start,
        "coast_steps_0A": int(coast.sum()), "steps_flown_with_last_law": int(flown.sum()),
        "final_error": run.data["error"], "reference_error_printed": (ref.errors * TO_PRINTED).tolist(),
        "flight_time_s": run.data["tof_s"], "reference_flight_time_s": ref.flight_time_s,
        "wall_s": run.wall_s}


def test_recorder_killed_bag_readable_up_to_the_kill(tmp_path: Path) -> None:
    sc = short_scenario(delta_a_km=100.0)  # about 1,700 steps: still flying when step 100 is on disk

    def hook(view, ev):
        fb = view.feedback
        if "kill" in ev or fb is None or fb.elapsed_s < 6000.0:
            return
        ev.setdefault("seen_sim", fb.elapsed_s)
        if time.monotonic() - ev.get("polled", 0.0) < 0.1:
            return
        ev["polled"] = time.monotonic()
        # kill once the bag on disk (flushed every flush_period_s) holds the step seen
        bag = bag_so_far(tmp_path / "bag")
        if bag is None or bag.elements_step.max() * PERIOD_S < ev["seen_sim"]:
            return
        ev["flushed_step"] = int(bag.elements_step.max())
        view.graph.nodes["recorder"].process.kill()
        ev["kill"] = time.monotonic()

    run = fly_faulted(tmp_path, sc, SEGMENTS, hook, overrides=FINE_FEEDBACK)
    assert run.error is not None and "node recorder was killed by SIGKILL" in str(run.error)
    assert not bag_is_complete(run.bag_path), "a killed recorder writes no summary"
    bag = run.bag  # read_bag scans the records up to the last flush
    last = int(bag.elements_step.max())
    flushed = run.events["flushed_step"]
    assert last >= flushed, f"the kill lost steps that were on disk before it ({last} < {flushed})"
    assert_allclose(bag.elements_step, np.arange(last + 1))
    # elements and commands come from two writers, in either order: the last flush may hold the
    # elements of a step without the command before it
    assert_unrecorded_only(bag, starts=(0,), ends=(last - 1,))
    assert_flown_as_commanded(bag)
    assert bag.laws and bag.laws[0].active
    out = reindex_bag(run.bag_path)
    assert bag_is_complete(out)
    again = read_bag(out)
    assert np.array_equal(again.elements, bag.elements) and np.array_equal(again.current_a, bag.current_a)
    MEASURED["recorder_killed"] = {
        "steps_in_bag": last + 1, "steps_on_disk_before_kill": flushed + 1,
        "unrecorded_commands": unrecorded_commands(bag),
        "mcap_bytes": mcap_file(run.bag_path).stat().st_size, "wall_s": run.wall_s}


def test_plant_killed_other_nodes_stay_idle(tmp_path: Path) -> None:
    sc = short_scenario()
    feedback: dict = {}
    with LiveGraph(tmp_path, sc, overrides=FINE_FEEDBACK) as g:
        _, result = g.start_flight(g.goal(segments=SEGMENTS),
                                   feedback=lambda m: feedback.update(t=m.feedback.elapsed_s))
        g.spin_until(lambda: feedback.get("t", 0.0) >= 10000.0 or result.done(), 60.0, "the flight")
        assert not result.done(), "killed mid-transfer"
        os.kill(g.pid("plant"), signal.SIGKILL)
        others = ("guidance", "current_controller", "recorder")

        def files() -> tuple[int, ...]:
            flight = bag_so_far(g.bag_path)  # the live nodes' statuses still come every second
            return (len(flight.elements_step), len(flight.current_step),
                    *(g.graph.nodes[n].log_path.stat().st_size for n in others))

        # the messages in flight land and the recorder flushes them: wait until the bag's flight
        # messages and the logs have not changed for 1 s (4 flush periods of the recorder), at most 30 s
        seen, since, deadline = files(), time.monotonic(), time.monotonic() + 30.0
        while time.monotonic() - since < 1.0:
            g.spin_for(0.1)
            if files() != seen:
                seen, since = files(), time.monotonic()
            assert time.monotonic() < deadline, "the graph did not settle after the plant was killed"
        logs0 = {n: g.graph.nodes[n].log_path.stat().st_size for n in others}
        cpu0 = {n: cpu_seconds(g.pid(n)) for n in others}
        flight0 = files()[:2]
        idle_s = 3.0
        g.spin_for(idle_s)
        logs1 = {n: g.graph.nodes[n].log_path.stat().st_size for n in others}
        cpu1 = {n: cpu_seconds(g.pid(n)) for n in others}
        flight1 = files()[:2]
        assert all(alive(g.pid(n)) for n in others)
        assert not result.done(), "the guidance waits (the goal stays open) without a plant"
        codes = g.close()
    assert {n: codes[n] for n in others} == dict.fromkeys(others, 0), codes
    growth = {n: logs1[n] - logs0[n] for n in others}
    load = {n: (cpu1[n] - cpu0[n]) / idle_s for n in others}
    assert all(v <= 512 for v in growth.values()), f"log bytes written while idle: {growth}"
    # CPU time used (not wall time: a loaded machine does not inflate it): all three sleep,
    # the guidance with its goal open too (its single-threaded executor does not resume the
    # waiting execute coroutine on every spin)
    assert all(v <= 0.15 for v in load.values()), f"CPU share while idle: {load}"
    assert flight1 == flight0, "no elements or command recorded while the plant is dead"
    bag = read_bag(g.bag_path)
    last = int(bag.elements_step.max())
    assert_allclose(bag.elements_step, np.arange(last + 1))
    assert_unrecorded_only(bag)
    assert_flown_as_commanded(bag)
    answered = np.unique(bag.current_step)
    assert len(answered) == len(bag.current_step), "each step answered once"
    # the plant publishes step k + 1 only once command k came; killed, it can take its last
    # elements message with it (not acknowledged by the recorder), not the one before
    assert answered.max() <= last + 1, (answered.max(), last)
    MEASURED["plant_killed_idle"] = {"idle_s": idle_s, "log_bytes": growth, "cpu_share": load,
                                     "steps_before_kill": last}


def cli_transfer_interrupted(tmp_path: Path, victim: str,
                             sig: int) -> tuple[subprocess.Popen, str, dict, float, float]:
    """``edt transfer`` in a subprocess; once under way (the recorder has flushed steps to the
    bag), ``sig`` to ``victim`` (a node, or ``edt`` itself); wait for the exit. Returns the process,
    its stderr, the node pids, the seconds to its exit and the Unix time of the signal."""
    config = tmp_path / "short.yaml"
    config.write_text(yaml.safe_dump({
        "initial": {"a_km": 6878, "e": 0.02, "i_deg": 30, "raan_deg": 0, "argp_deg": 30},
        "change": {"a_km": 100}, "guidance": {"segments": 3}}))
    domain = unique_domain()
    run_dir, bag = tmp_path / "run", tmp_path / "bag"
    cmd = [sys.executable, "-m", "edt_tools", "transfer", "--config", str(config), "--control-period", "60",
           "--bag", str(bag), "--run-dir", str(run_dir), "--namespace", f"/edt_cli_{os.getpid()}_{domain}",
           "--quiet"]
    env = with_discovery_range(dict(os.environ, ROS_DOMAIN_ID=str(domain)))
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=ROOT)
    try:
        deadline = time.monotonic() + 90.0
        while not ((bag / "bag.mcap").exists() and (bag / "bag.mcap").stat().st_size > 20_000):
            assert proc.poll() is None and time.monotonic() < deadline, "the flight did not start"
            time.sleep(0.05)
        pids = {p.stem: int(p.read_text()) for p in run_dir.glob("*.pid")}
        kill_unix = time.time()
        os.kill(proc.pid if victim == "edt" else pids[victim], sig)
        t_kill = time.monotonic()
        _, err = proc.communicate(timeout=60.0)
        exit_s = time.monotonic() - t_kill
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    return proc, err, pids, exit_s, kill_unix


def test_ctrl_c_mid_transfer_stops_every_node_and_closes_the_bag(tmp_path: Path) -> None:
    proc, err, pids, exit_s, _ = cli_transfer_interrupted(tmp_path, "edt", signal.SIGINT)
    assert proc.returncode == 130, err
    assert err.strip().splitlines()[-1].startswith(
        f"edt transfer: stopped by SIGINT: every node stopped; bag {tmp_path / 'bag'} closed") and \
        "Traceback" not in err
    assert not any(alive(pid) for pid in pids.values()), "every node process is stopped"
    assert bag_is_complete(tmp_path / "bag"), "the recorder closed the bag (summary, metadata.yaml)"
    bag = read_bag(tmp_path / "bag")
    last = int(bag.elements_step.max())
    assert last > 0
    assert_allclose(np.unique(bag.elements_step), np.arange(last + 1))
    assert_unrecorded_only(bag)
    assert_flown_as_commanded(bag)
    MEASURED["ctrl_c_cli"] = {"exit_code": proc.returncode, "exit_after_sigint_s": exit_s,
                              "steps_in_bag": last + 1, "bag_complete": True}


def test_plant_killed_edt_transfer_exits_nonzero_naming_it(tmp_path: Path) -> None:
    proc, err, pids, exit_s, kill_unix = cli_transfer_interrupted(tmp_path, "plant", signal.SIGKILL)
    assert proc.returncode == 1, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert lines[-1].startswith("edt transfer: error: node plant was killed by SIGKILL"), err
    assert "Traceback" not in err
    assert not any(alive(pid) for pid in pids.values()), "every node process is stopped"
    # on /diagnostics, recorded before the recorder was stopped: the supervisor's STALE of the plant
    stale, stale_s = first_status(tmp_path / "bag", "plant", "STALE",
                                  "process was killed by SIGKILL: no status", kill_unix)
    assert stale is not None and stale_s <= STALE_SHOWS_S, (stale, stale_s)
    MEASURED["plant_killed_cli"] = {"exit_code": proc.returncode, "message": lines[-1][:120],
                                    "exit_after_kill_s": exit_s, "stale": [stale.message, stale_s]}


def test_lossy_link_no_step_flown_with_a_stale_or_invented_current(tmp_path: Path) -> None:
    sc = short_scenario(delta_a_km=20.0, segments=2)
    stats_path = tmp_path / "relay_stats.json"
    remaps = {"plant": ["-r", "tether_current:=tether_current_lossy"],
              "current_controller": ["-r", "elements:=elements_lossy"]}
    with LiveGraph(tmp_path, sc, names=("recorder", "guidance", "current_controller"), remaps=remaps,
                   expected_subscribers=3,  # recorder, guidance, relay
                   overrides={"plant": {"command_timeout_s": LOSSY_TIMEOUT_S,
                                        "command_publisher": "lossy_relay"},
                              "current_controller": {"elements_publisher": "lossy_relay"}}) as g:
        result, wall = g.fly_behind_helper("lossy_relay", HERE / "lossy_relay.py", {
            "inputs": ["elements", "tether_current"], "outputs": ["elements_lossy", "tether_current_lossy"],
            "types": ["OrbitalElements", "TetherCurrent"], "drop_fraction": 0.05, "seed": 7,
            "stats_path": str(stats_path)}, g.goal(segments=2))
    stats = json.loads(stats_path.read_text())
    assert stats["elements"]["dropped"] > 0 and stats["tether_current"]["dropped"] > 0, stats
    ref = reference(sc, 2)
    fe = result.final_elements
    # waiting for every answer keeps the flight exactly the fault-free one
    assert_allclose([fe.a_km, fe.e], ref.final[:2], rtol=0, atol=1e-9)
    bag = read_bag(g.bag_path)
    assert_allclose(np.unique(bag.elements_step), np.arange(ref.steps + 1))
    assert_unrecorded_only(bag)
    assert_flown_as_commanded(bag)
    held = duplicates(bag.elements_step)
    republished = sum(c - 1 for c in held.values())
    dropped = stats["elements"]["dropped"] + stats["tether_current"]["dropped"]
    assert republished >= 1
    # on /diagnostics: every step the plant held shows WARN with its number, sent within the command
    # timeout of the step's own status (the plant's status when it published the step)
    shows = held_step_warnings(read_health(g.bag_path), "/plant")
    assert set(held) <= set(shows), sorted(set(held) - set(shows))
    worst_s = max(shows[k] for k in held)
    assert worst_s <= LOSSY_TIMEOUT_S + STALE_SHOWS_S, worst_s
    MEASURED["lossy_link"] = {"relay": stats, "dropped_total": dropped, "steps": ref.steps,
                              "republished_steps": republished, "wall_s": wall,
                              "final_a_minus_fault_free_km": fe.a_km - float(ref.final[0]),
                              "plant_warn": ["no command for step k: holding 0 A",
                                             [min(shows[k] for k in held), worst_s]], "held_steps": len(held)}


def held_step_warnings(health, node_suffix: str) -> dict[int, float]:
    """Step -> seconds from the first status of the node named ``*node_suffix`` that names the step
    to the node's first WARN 'no command for step <step>: holding 0 A' (the statuses' wall times)."""
    first: dict[int, float] = {}
    shows: dict[int, float] = {}
    for status in health.statuses:
        if not status.node.endswith(node_suffix) or "step" not in status.values:
            continue
        step, sent = int(status.values["step"]), float(status.values["wall_time_s"])
        first.setdefault(step, sent)
        if status.level == "WARN" and status.message == f"no command for step {step}: holding 0 A":
            shows.setdefault(step, sent - first[step])
    return shows
