"""The composed graph (every node in one process: ``edt transfer --compose``) against the separated one.

The same scenario is flown both ways, each in a domain of its own; a second process subscribes to
the composed graph's elements while it flies. The composed graph must record the same messages
(decoded, step by step) and give the same JSON result but for the wall time, land in the paper's
bands, and serve its topics over DDS to the other process.
"""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from edt_tools.bag_io.reader import BagContents, read_bag
from edt_tools.bag_io.typestore import edt_typestore
from edt_tools.flight.engine import fly
from edt_tools.graph.dds_network import with_discovery_range
from edt_tools.inputs.scenario import load_scenario
from elements_listener import read_messages
from graph_runner import GraphRun, namespace_of, run_transfer
from support.paper_bands import NAMES, half_amplitude, verdict
from support.polling import wait_for
from support.ros_domains import unique_domain

CASE = ("orbit_raising", 1, 60.0)
"""3,491 steps: a whole transfer of the paper (Eq. 20) in seconds."""
RUN_DEPENDENT = ("wall_s", "steps_per_s", "bag")
"""JSON keys that differ between two runs of the same inputs (wall time, the bag's path)."""
LISTENER = Path(__file__).with_name("elements_listener.py")


@pytest.fixture(scope="module")
def flights(tmp_path_factory: pytest.TempPathFactory) -> tuple[GraphRun, GraphRun, list[bytes]]:
    """(separated run, composed run, the elements the second process took from the composed one)."""
    tmp = tmp_path_factory.mktemp("composed")
    separated = run_transfer(tmp / "separated", *CASE)
    assert separated.returncode == 0, f"separated: exit {separated.returncode}: {separated.stderr[-2000:]}"
    domain = unique_domain()
    ready, out = tmp / "listener.ready", tmp / "listener.bin"
    env = with_discovery_range(dict(os.environ, ROS_DOMAIN_ID=str(domain)))
    listener = subprocess.Popen([sys.executable, str(LISTENER), namespace_of(domain), str(out), str(ready)],
                                env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        wait_for(ready.exists, 60.0, "the listener's subscription")
        composed = run_transfer(tmp / "composed", *CASE, extra=["--compose"], domain=domain)
    finally:
        listener.terminate()
        output = listener.communicate(timeout=30)[0]
    assert composed.returncode == 0, f"composed: exit {composed.returncode}: {composed.stderr[-2000:]}"
    assert listener.returncode == 0, f"listener exit {listener.returncode}: {output[-2000:]}"
    return separated, composed, read_messages(out)


def per_step(steps: np.ndarray, *columns: np.ndarray) -> dict[int, tuple]:
    """Each step's values; a step recorded twice (a re-published step) must hold the same."""
    table = np.column_stack([np.asarray(c, dtype=float).reshape(len(steps), -1) for c in columns])
    rows: dict[int, tuple] = {}
    for step, row in zip(steps.tolist(), map(tuple, table.tolist()), strict=True):
        assert rows.setdefault(step, row) == row, f"step {step} recorded twice with different values"
    return rows


def elements_rows(bag: BagContents) -> dict[int, tuple]:
    return per_step(bag.elements_step, bag.elements, bag.elements_t_s, bag.elements_current_a,
                    bag.control_period_s)


def current_rows(bag: BagContents) -> dict[int, tuple]:
    return per_step(bag.current_step, bag.current_t_s, bag.current_a, bag.unclipped_current_a,
                    bag.saturated, bag.law_active)


def test_composed_records_the_separated_graphs_messages(flights) -> None:
    separated, composed = (read_bag(run.bag) for run in flights[:2])
    steps = flights[1].result["steps"]
    for name, rows in (("elements", elements_rows), ("tether_current", current_rows)):
        a, b = rows(separated), rows(composed)
        expected = steps + 1 if name == "elements" else steps
        assert sorted(b) == list(range(expected)), f"composed {name}: not one message per step"
        assert a == b, f"{name}: composed and separated messages differ"
    assert [(law.active, law.x_a.tolist()) for law in separated.laws] == \
        [(law.active, law.x_a.tolist()) for law in composed.laws]


def test_composed_gives_the_separated_result(flights) -> None:
    separated, composed = (dict(run.result) for run in flights[:2])
    for key in RUN_DEPENDENT:
        separated.pop(key)
        composed.pop(key)
    assert composed == separated


def test_composed_lands_within_the_paper_bands(flights) -> None:
    name, segments, period = CASE
    scenario = load_scenario(name)
    h = half_amplitude(scenario, fly(scenario, segments=segments, control_period_s=period))
    err = flights[1].result["error"]
    ours = [err["a_km"], err["e"], err["i_deg"], err["raan_deg"], err["argp_deg"]]
    for k in range(5):
        assert verdict((name, segments), k, ours[k], h[k]) != "FAIL", \
            f"{NAMES[k]}: composed {ours[k]:.5g}, h {h[k]:.3g}"


def test_another_process_subscribes_to_the_composed_graph(flights) -> None:
    _, composed, taken = flights
    assert taken, "the second process got no elements from the composed graph"
    store = edt_typestore()
    msgs = [store.deserialize_cdr(raw, "edt_msgs/msg/OrbitalElements") for raw in taken]
    steps = [int(m.step) for m in msgs]
    bag_rows = elements_rows(read_bag(composed.bag))
    # reliable keep-all: once matched it gets every step, to the last one, as the bag has them
    unique = sorted(set(steps))
    assert unique == list(range(unique[0], composed.result["steps"] + 1)), "steps missing"
    for m in msgs:
        row = bag_rows[int(m.step)]
        assert (m.a_km, m.e, m.inclination_rad, m.raan_rad, m.argp_rad, m.true_anomaly_rad) == row[:6], \
            f"step {m.step}: the second process got other elements than the bag"


def test_composed_refuses_a_bad_parameter_with_one_line_and_no_bag(tmp_path: Path) -> None:
    exe = Path(os.environ["EDT_ROS2_WS"]) / "install" / "edt_tools" / "lib" / "edt_tools" / "composed"
    bag = tmp_path / "bag"
    env = with_discovery_range(dict(os.environ, ROS_DOMAIN_ID=str(unique_domain())))
    proc = subprocess.run([str(exe), "--autostart", "--ros-args", "-r", "__ns:=/edt_bad",
                           "-p", f"bag_path:={bag}", "-p", "command_timeout_s:=-1.0"],
                          env=env, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr[-2000:]
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    # one line that stops the process, beside the node's own log line of its refused configuration
    fatal = [ln for ln in lines if "[FATAL]" in ln]
    assert len(fatal) == 1 and "command_timeout_s" in fatal[0] and "out of range" in fatal[0], lines
    assert all(ln in fatal or "configure failed: parameter command_timeout_s" in ln for ln in lines), lines
    assert not bag.exists()
