"""Whatever ends ``edt transfer`` ends its nodes and leaves a bag that its recorder closed.

The nodes run in sessions of their own (so that the orchestrator decides the order of their
shutdown); a SIGTERM, a SIGHUP (the terminal closed) or a second Ctrl-C used to end the
orchestrator alone, and the flight went on unsupervised with a bag that was never closed. Each
case starts ``edt transfer`` as a user would, sends the signal on an observable event (a node
process appears below the orchestrator; the bag holds steps; the plant's process is gone), and
asserts the exit status, that no process of the run is left (the process tree and every command
line that names the run directory), and that the bag, where one was started, was closed by the
recorder with every step once. A ``kill -9`` of the orchestrator is covered too: the nodes get
SIGTERM from the kernel (PR_SET_PDEATHSIG), and a transfer in the same domain and namespace then
flies.
"""

import os
import signal
from pathlib import Path

import process_tree
import pytest
from edt_tools.graph.stop_signals import Stopped, StopSignals
from fault_graph import bag_so_far, short_scenario_dict
from support import ros_domains
from support.polling import wait_for
from transfer_runs import TransferRun, closed_bag, scenario_file, start_transfer

SCENARIO = ["--scenario", "orbit_raising", "--segments", "1"]
"""3491 steps at 60 s: several seconds of flight, time enough to stop it mid-run."""
MID_RUN_STEPS = 30
START_S = 120.0
"""Limit for a transfer's start-up on a loaded machine [s] (about 8 s here)."""


def node_started(run: TransferRun) -> bool:
    return bool(run.look()) or run.proc.poll() is not None


def all_nodes_started(run: TransferRun) -> bool:
    run.look()
    return all(run.node_pid(name) is not None for name in ("recorder", "guidance",
                                                            "current_controller", "plant"))


def flying(run: TransferRun) -> bool:
    run.look()
    bag = bag_so_far(run.bag) if run.bag.exists() else None
    return (bag is not None and len(bag.elements_step) >= MID_RUN_STEPS) or run.proc.poll() is not None


def plant_exited(run: TransferRun) -> bool:
    """The plant (stopped first) has exited: the orchestrator is stopping the other nodes."""
    pid = run.node_pid("plant")
    return pid is not None and all(p != pid for p, _ in run.look())


# (first event, signal), then optionally (second event, signal)
CASES = {
    "start-up SIGTERM": [(node_started, signal.SIGTERM)],
    "start-up SIGHUP": [(node_started, signal.SIGHUP)],
    "start-up SIGINT twice": [(node_started, signal.SIGINT), (all_nodes_started, signal.SIGINT)],
    "mid-run SIGTERM": [(flying, signal.SIGTERM)],
    "mid-run SIGHUP": [(flying, signal.SIGHUP)],
    "mid-run SIGINT twice": [(flying, signal.SIGINT), (plant_exited, signal.SIGINT)],
}


def stop_run(run: TransferRun, events: list) -> tuple[int, str]:
    """Send each signal at its event; return (exit status, stderr)."""
    try:
        for event, signum in events:
            wait_for(lambda event=event: event(run), START_S, event.__name__)
            assert run.proc.poll() is None, f"edt transfer ended before {event.__name__}"
            os.kill(run.proc.pid, signum)
        return run.finish()
    finally:
        if run.proc.poll() is None:
            os.killpg(run.proc.pid, signal.SIGKILL)
            run.proc.wait()


@pytest.mark.parametrize("case", list(CASES))
def test_a_stop_signal_ends_every_node_and_closes_the_bag(tmp_path: Path, case: str) -> None:
    events = CASES[case]
    run = start_transfer(tmp_path, SCENARIO)
    code, stderr = stop_run(run, events)
    first = events[0][1]
    assert code == 128 + first, f"{case}: exit {code}: {stderr[-2000:]}"
    assert run.survivors() == [], f"{case}: processes of the run survive"
    assert len(run.seen) >= 1, case
    name = signal.Signals(first).name
    last = stderr.strip().splitlines()[-1]
    assert last.startswith(f"edt transfer: stopped by {name}: every node stopped;"), f"{case}: {last}"
    assert str(run.bag) in last or "no bag was started" in last, f"{case}: {last}"
    if case.startswith("mid-run") or run.bag.exists():
        bag = closed_bag(run.bag)
        if case.startswith("mid-run"):
            assert len(bag.elements_step) >= MID_RUN_STEPS, case


def test_a_killed_orchestrator_takes_its_nodes_down(tmp_path: Path) -> None:
    """``kill -9`` mid-run: the kernel's SIGTERM stops every node, the recorder closes the bag,
    and a transfer in the same domain and namespace then flies (nothing stale in the way)."""
    domain = ros_domains.unique_domain()
    namespace = ["--namespace", f"/edt_kill_{os.getpid()}"]
    run = start_transfer(tmp_path / "killed", SCENARIO, domain=domain, extra=namespace)
    code, _ = stop_run(run, [(flying, signal.SIGKILL)])
    assert code == -signal.SIGKILL
    try:
        wait_for(lambda: run.survivors() == [], 30.0, "the nodes to end after the orchestrator's kill")
    except AssertionError as err:
        raise AssertionError(f"{err}: {process_tree.describe(run.survivors())}") from None
    closed_bag(run.bag)
    again = start_transfer(tmp_path / "again", scenario_file(tmp_path, short_scenario_dict(10.0, 1)),
                           domain=domain, extra=namespace)
    code, stderr = again.finish(timeout_s=180.0)
    assert code == 0, stderr[-2000:]
    bag = closed_bag(again.bag)
    assert len(bag.elements_step) == again.result()["steps"] + 1


def test_stop_signals_are_noted_then_raised_and_an_ignored_one_stays_ignored() -> None:
    """The orchestrator's handlers: a signal is raised as Stopped at the next check (128 + n),
    later ones only counted; a signal ignored on entry (``nohup``) stays ignored; the previous
    handlers come back on exit."""
    before = signal.signal(signal.SIGHUP, signal.SIG_IGN)
    int_before = signal.getsignal(signal.SIGINT)
    try:
        with pytest.raises(Stopped) as stopped, StopSignals() as stops:
            assert signal.getsignal(signal.SIGHUP) is signal.SIG_IGN
            os.kill(os.getpid(), signal.SIGTERM)
            wait_for(lambda: stops.signum is not None, 10.0, "the SIGTERM to be noted")
            os.kill(os.getpid(), signal.SIGINT)
            wait_for(lambda: stops.count == 2, 10.0, "the SIGINT to be noted")
            stops.check()
        assert stopped.value.exit_code == 143 and stopped.value.name == "SIGTERM"
        assert signal.getsignal(signal.SIGINT) is int_before
    finally:
        signal.signal(signal.SIGHUP, before)
