"""The managed nodes through their real lifecycle services, in the graph (separate processes).

- every node refuses to configure (and so to activate) with an invalid parameter, and says which,
  of what type and why; ``edt transfer`` stops its bring-up at such a node with one line;
- the bring-up order and the reverse shutdown, read from the transition events in the bag;
- a deactivate and activate mid-transfer (a supervised pause of the plant or of the controller)
  completes the transfer with the final elements of the uninterrupted flight, to the bit: the
  plant never advances without the command that answers its step.
"""

import json
import os
from pathlib import Path

import pytest
import yaml
from edt_tools.bag_io.health import read_health
from edt_tools.graph.lifecycle_manager import BRING_UP_ORDER, BringUpError
from edt_tools.graph.processes import Graph
from edt_tools.graph.transfer import graph_environment
from fault_graph import PERIOD_S, Probe, fly_faulted, short_scenario, unique_domain
from lifecycle_msgs.msg import State, Transition

ROOT = Path(__file__).resolve().parents[2]
MEASURED: dict[str, dict] = {}

BAD = {
    # node: (parameter, value in the parameter file, declared type, the reason's text)
    "plant": ("initial_e", 1.5, "double", "out of range Min: 0.0, Max: 0.5, value: 1.5"),
    "guidance": ("matrix", "bogus", "string", "must be one of corrected, paper, exact, got 'bogus'"),
    "current_controller": ("law_timeout_s", 5, "double", "wrong type: must be a double, got an integer (5)"),
}
DONE = {"configuring": "configure", "activating": "activate", "deactivating": "deactivate",
        "shuttingdown": "shutdown"}
"""A transition event out of each transition state: the transition it completed."""


@pytest.fixture(scope="module", autouse=True)
def write_measured():
    yield
    out = ROOT / "out" / "faults"
    out.mkdir(parents=True, exist_ok=True)
    (out / "measured_lifecycle.json").write_text(json.dumps(MEASURED, indent=2, default=float) + "\n")


def completed(bag_path: Path) -> list[tuple[str, str]]:
    """(node, transition) of every transition the bag's events show completed, in order."""
    return [(t.node.rsplit("/", 1)[-1], DONE[t.start]) for t in read_health(bag_path).transitions
            if t.start in DONE and t.goal in ("inactive", "active", "finalized")]


@pytest.mark.parametrize("name", BRING_UP_ORDER)
def test_a_node_with_an_invalid_parameter_refuses_to_configure_and_to_activate(tmp_path: Path,
                                                                              name: str) -> None:
    param, value, kind, reason = BAD[name]
    domain = unique_domain()
    namespace = f"/edt_lc_{os.getpid()}_{domain}"
    params = tmp_path / f"{name}.yaml"
    params.write_text(yaml.safe_dump({"/**": {"ros__parameters": {param: value}}}))
    env = graph_environment()
    env["ROS_DOMAIN_ID"] = str(domain)
    graph = Graph(log_dir=tmp_path / "run", namespace=namespace, env=env)
    probe = Probe(domain, namespace)
    try:
        graph.start(name, params)
        manager = probe.manager((name,))
        with pytest.raises(BringUpError) as refused:
            manager.bring_up()
        text = str(refused.value)
        assert text.startswith(f"node {name}: configure failed: parameter {param} ({kind}): "), text
        assert reason in text and "\n" not in text, text
        assert manager.state(name) == State.PRIMARY_STATE_UNCONFIGURED
        with pytest.raises(BringUpError, match=f"node {name}: activate failed"):
            manager.transition(name, Transition.TRANSITION_ACTIVATE, "activate")
        assert manager.state(name) == State.PRIMARY_STATE_UNCONFIGURED, "never active"
        assert graph.nodes[name].alive(), "a refused configuration leaves the process to its manager"
        MEASURED[f"refused_{name}"] = {"parameter": param, "value": value, "message": text}
    finally:
        probe.close()
        codes = graph.stop_all()
    assert codes == {name: 0}, codes


def test_edt_transfer_stops_the_bring_up_at_the_node_that_refuses(tmp_path: Path) -> None:
    run = fly_faulted(tmp_path, short_scenario(), 3, lambda view, ev: None,
                      overrides={"current_controller": {"law_timeout_s": 5}})
    assert run.data is None and run.error is not None
    text = str(run.error)
    assert text == ("bring-up stopped: node current_controller: configure failed: parameter law_timeout_s "
                    "(double): wrong type: must be a double, got an integer (5); write 5.0"), text
    done = completed(run.bag_path)
    # the guidance (before it in the order) was configured, the plant (after it) never was; then
    # every node was shut down in reverse
    assert done == [("guidance", "configure"), ("plant", "shutdown"), ("current_controller", "shutdown"),
                    ("guidance", "shutdown")], done
    MEASURED["bring_up_stopped"] = {"message": text, "transitions": done}


PAUSE_RAISE_KM = 200.0
"""The raise of the pause cases: about 3,600 steps, seconds of wall time, so that a pause sent at
a third of the transfer lands well before its end."""
PAUSE_AFTER_S = 70_000.0
"""The pauses come after this much of the transfer's sim time (about a third) [s]."""


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory) -> object:
    """The fault-free flight of the pause cases, with its bag."""
    tmp = tmp_path_factory.mktemp("uninterrupted")
    run = fly_faulted(tmp, short_scenario(PAUSE_RAISE_KM), 3, lambda view, ev: None)
    assert run.error is None, run.error
    return run


def test_bring_up_in_order_and_shutdown_in_reverse_from_the_bag(uninterrupted) -> None:
    order = list(BRING_UP_ORDER)
    expected = ([(n, "configure") for n in order] + [(n, "activate") for n in order]
                + [(n, "deactivate") for n in reversed(order)] + [(n, "shutdown") for n in reversed(order)])
    assert completed(uninterrupted.bag_path) == expected
    health = read_health(uninterrupted.bag_path)
    named = {"plant": {"step", "lockstep_waits", "command_timeouts", "republished_steps",
                       "rogue_writers_dropped"},
             "current_controller": {"law_segment", "law_lost", "stale_inputs", "current_a", "power_w",
                                    "bound"},
             "guidance": {"segment", "segment_count", "scheme", "trim", "time_to_go_s"}}
    for node, keys in named.items():
        seen = set().union(*(s.values for s in health.statuses if s.node.endswith("/" + node)))
        assert keys <= seen, f"{node}: {sorted(keys - seen)} missing from its statuses"
    levels = {s.level for s in health.statuses}
    assert levels == {"OK"}, f"a fault-free flight is OK throughout, got {levels}"
    MEASURED["bring_up_order"] = {"transitions": expected, "statuses": len(health.statuses)}


def held_steps(bag_path: Path, reason: str) -> list[int]:
    """The steps at which the plant's statuses in the bag give a reason starting with ``reason``."""
    return sorted({int(s.values["step"]) for s in read_health(bag_path).statuses
                   if s.node.endswith("/plant") and s.message.startswith(reason)})


@pytest.mark.parametrize("name", ["plant", "current_controller"])
def test_a_pause_mid_transfer_gives_the_uninterrupted_flight(tmp_path: Path, uninterrupted,
                                                              name: str) -> None:
    """The pause comes at the first feedback (every 100 steps) past a third of the transfer, hundreds
    of steps before its end; the bag says at which step the plant held."""
    held_reason = "no command for step" if name == "current_controller" else "paused at step"

    def hook(view, ev) -> None:
        if "resumed" in ev:
            return
        if "manager" not in ev:  # before the goal: its /diagnostics reader matched, the plant's status in
            ev["manager"] = ev["probe"].manager((name, "plant"))
            assert ev["probe"].spin_until(lambda: "plant" in ev["manager"].reasons, 60.0)
        manager = ev["manager"]
        if view.feedback is None or view.feedback.elapsed_s < PAUSE_AFTER_S:
            return
        manager.pause(name)
        assert manager.state(name) == State.PRIMARY_STATE_INACTIVE
        # held until the plant says it holds its step (for the controller: at 0 A, no command)
        assert ev["probe"].spin_until(lambda: manager.reasons.get("plant", "").startswith(held_reason), 60.0)
        ev["reason_during_pause"] = manager.reasons.get("plant")
        manager.resume(name)
        ev["resumed"] = True

    run = fly_faulted(tmp_path, short_scenario(PAUSE_RAISE_KM), 3, hook, overrides={
        "plant": {"command_timeout_s": 0.5}, "guidance": {"feedback_period_steps": 100}})
    assert run.error is None, run.error
    assert run.events.get("resumed"), "paused and resumed"
    held = held_steps(run.bag_path, held_reason)  # the plant's own pause: its shutdown's too, at the end
    first = PAUSE_AFTER_S / PERIOD_S
    assert held and first <= held[0] < run.data["steps"] - 300, f"held at steps {held} of {run.data['steps']}"
    assert run.data["final"] == uninterrupted.data["final"], "the same final elements, to the bit"
    assert run.data["steps"] == uninterrupted.data["steps"]
    assert run.data["tof_s"] == uninterrupted.data["tof_s"]
    done = completed(run.bag_path)
    assert done.count((name, "activate")) == 2 and done.count((name, "deactivate")) == 2, done
    MEASURED[f"pause_{name}"] = {"held_at_steps": held, "steps": run.data["steps"],
                                 "plant_during_pause": run.events["reason_during_pause"],
                                 "final": run.data["final"]}
