"""Two ``edt transfer`` at once do not meet; one told to fly where a graph runs is refused.

Both used to fly in domain 0 as ``/edt``: one was answered ``busy`` by the other's guidance, the
other deadlocked, and both bags held both graphs' messages. Now each transfer takes a free domain
under a lock (edt_tools.graph.ros_domains). A transfer given a domain (``--domain-id``,
``ROS_DOMAIN_ID``) where another transfer flies, or where a graph's ``/clock`` or namespace is
seen, exits 2 with one line before any node starts.
"""

import math
import subprocess
import sys
import time
from pathlib import Path

import pytest
from edt_tools.flight.engine import fly
from edt_tools.inputs.scenario import scenario_from_dict
from fault_graph import LiveGraph, short_scenario, short_scenario_dict
from support import ros_domains
from support.polling import wait_for
from transfer_runs import PERIOD_S, ROOT, closed_bag, scenario_file, start_transfer, transfer_env

SCENARIO = short_scenario_dict(40.0, 1, name="concurrent_raise")
"""726 steps at 60 s."""
LONG_SCENARIO = short_scenario_dict(400.0, 1, name="concurrent_long_raise")


def assert_like_the_in_process_flight(data: dict, case: str) -> None:
    """The graph's result equals ``edt simulate``'s sampled flight of the same scenario (the
    flight alone: tests/integration shows the two agree to round-off)."""
    ref = fly(scenario_from_dict(SCENARIO), segments=1, control_period_s=PERIOD_S)
    assert data["steps"] == ref.steps, case
    assert abs(data["final"]["a_km"] - ref.final[0]) <= 1e-6, f"{case}: a {data['final']['a_km']}"
    assert abs(data["final"]["e"] - ref.final[1]) <= 1e-9, case
    assert abs(data["final"]["i_deg"] - math.degrees(ref.final[2])) <= 1e-6, case
    assert abs(data["tof_s"] - ref.flight_time_s) <= 1e-6, case


def test_two_transfers_at_once_fly_apart(tmp_path: Path) -> None:
    config = scenario_file(tmp_path, SCENARIO)
    runs = [start_transfer(tmp_path / f"run{k}", config) for k in range(2)]  # both /edt, no domain
    outcomes = [run.finish(timeout_s=300.0) for run in runs]
    bags = []
    for k, (run, (code, stderr)) in enumerate(zip(runs, outcomes, strict=True)):
        assert code == 0, f"run {k}: exit {code}: {stderr[-2000:]}"
        data = run.result()
        assert_like_the_in_process_flight(data, f"run {k}")
        bag = closed_bag(run.bag)
        assert len(bag.elements_step) == data["steps"] + 1, f"run {k}: elements"
        assert len(bag.current_step) == data["steps"], f"run {k}: one command per step"
        assert set(bag.topics.values()) == {"/edt/elements", "/edt/tether_current", "/edt/current_law"}, k
        bags.append(bag)
    assert runs[0].result()["final"] == runs[1].result()["final"]
    for topic in bags[0].topics.values():  # message for message, the same flight (the health
        assert bags[0].raw[topic] == bags[1].raw[topic], topic  # topics carry wall-clock stamps)


def refusal(tmp: Path, domain: int, extra: list[str], env_domain: bool = False,
            timeout_s: float = 60.0) -> tuple[int, list[str], float]:
    """``edt transfer`` told to fly in ``domain`` (``--domain-id``, or ``ROS_DOMAIN_ID``):
    (exit status, stderr lines, wall time)."""
    cmd = [sys.executable, "-m", "edt_tools", "transfer", *scenario_file(tmp, SCENARIO), "--quiet",
           "--bag", str(tmp / "bag"), "--run-dir", str(tmp / "run"), *extra]
    if not env_domain:
        cmd += ["--domain-id", str(domain)]
    t0 = time.monotonic()
    proc = subprocess.run(cmd, cwd=ROOT, env=transfer_env(domain if env_domain else None),
                          capture_output=True, text=True, timeout=timeout_s)
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    return proc.returncode, lines, time.monotonic() - t0


def test_a_domain_another_transfer_flies_in_is_refused(tmp_path: Path) -> None:
    domain = ros_domains.unique_domain()
    # ten times the steps of SCENARIO: still flying while the second one starts on a loaded machine
    first = start_transfer(tmp_path / "first", scenario_file(tmp_path, LONG_SCENARIO),
                           extra=["--domain-id", str(domain)])
    try:
        wait_for(lambda: bool(first.look()) or first.proc.poll() is not None, 120.0, "the first graph")
        assert first.proc.poll() is None, "the first transfer ended before the second started"
        code, lines, _ = refusal(tmp_path / "second", domain, [])
        assert code == 2 and len(lines) == 1, (code, lines)
        assert f"domain {domain} is in use: another edt transfer (pid {first.proc.pid})" in lines[0], lines
        assert not (tmp_path / "second" / "bag").exists()
        code, stderr = first.finish(timeout_s=300.0)
        assert code == 0, stderr[-2000:]  # the refused one did not disturb it
        closed_bag(first.bag)
    finally:
        if first.proc.poll() is None:
            first.proc.kill()
            first.proc.wait()


# another graph in the domain: which of its nodes run, whether the transfer gets the domain by
# ROS_DOMAIN_ID (else --domain-id) and in the other graph's namespace (else /edt), the refusal
FOREIGN = {
    "a plant's /clock, --domain-id": (("plant",), False, False, "its /clock has a publisher"),
    "a plant's /clock, ROS_DOMAIN_ID": (("plant",), True, False, "its /clock has a publisher"),
    "a recorder in the namespace": (("recorder",), False, True, "namespace {ns} is in use"),
}


@pytest.mark.parametrize("case", list(FOREIGN))
def test_a_domain_with_another_graph_is_refused(tmp_path: Path, case: str) -> None:
    """The other graph is started by the test (not by edt transfer: it holds no lock); the
    transfer starts once the test's own node sees it."""
    names, env_domain, same_namespace, expected = FOREIGN[case]
    with LiveGraph(tmp_path / "other", short_scenario(), names=names) as other:
        if "plant" in names:
            other.spin_until(lambda: other.node.count_publishers("/clock") > 0, 60.0, "the plant's /clock")
        else:
            other.spin_until(lambda: other.node.count_subscribers(f"{other.namespace}/elements") > 0,
                             60.0, "the recorder's subscription")
        namespace = other.namespace if same_namespace else "/edt"
        code, lines, _ = refusal(tmp_path / "refused", other.domain, ["--namespace", namespace],
                                 env_domain=env_domain)
    assert code == 2 and len(lines) == 1, f"{case}: {code} {lines}"
    assert f"domain {other.domain}: {expected.format(ns=namespace)}" in lines[0], f"{case}: {lines[0]}"
    assert not (tmp_path / "refused" / "bag").exists(), case


def test_a_transfer_never_takes_an_id_a_test_session_holds() -> None:
    """The tests and the transfers take their ids from one pool, one lock per id."""
    from edt_tools.graph import ros_domains as pool

    held = {ros_domains.unique_domain() for _ in range(3)}
    with pool.claim_transfer_domain(None) as claim:
        assert claim.domain not in held and claim.domain in pool.IDS
        assert ros_domains.unique_domain() != claim.domain
