"""Orbit raising with one container per node (docker/compose.yaml + compose.local.yaml, podman).

- The compose flight's bag equals the bag of ``edt transfer`` of the same flight on the host
  (orbit raising, 5 segments, 10 s control period: the shipped parameter files), message for
  message (the CDR bytes of every message of every topic, in order).
- The controller's container killed mid-transfer (SIGKILL to its PID 1 from the host, what
  ``podman kill`` sends; podman 4.3's ``podman kill`` itself marks the container stopped by the
  user, and then no restart policy applies): the compose file's restart policy starts it again,
  and the transfer completes with the steps and the final elements of the fault-free flight (the
  plant flies nothing while no command comes).
- SIGINT of the flight (what Ctrl-C of ``make container-demo`` sends): no container of it is left
  and its bag is complete and readable.
"""

import os
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
from compose_flight import containers, fly, podman, write_measured
from edt_tools.bag_io.reader import read_bag
from edt_tools.bag_io.recovery import bag_is_complete
from graph_runner import run_transfer

SEGMENTS, PERIOD_S = 5, 10.0


def by_kind(contents) -> dict[str, list[bytes]]:
    """Every message's CDR bytes per edt message kind (the graphs' namespaces differ)."""
    return {kind: contents.raw[topic] for kind, topic in contents.topics.items()}


def steps_on_disk(bag: Path) -> int:
    """The elements steps the recorder has flushed to the bag so far (0 before its first flush)."""
    try:
        return len(read_bag(bag, raw=False).elements_step)
    except Exception:  # noqa: BLE001 - not written yet, or mid-chunk
        return 0


def wait_for_steps(bag: Path, steps: int, proc: subprocess.Popen, timeout_s: float = 300) -> None:
    deadline = time.monotonic() + timeout_s
    while steps_on_disk(bag) < steps:
        assert proc.poll() is None, "the flight ended before the fault"
        assert time.monotonic() < deadline, f"fewer than {steps} steps in the bag after {timeout_s} s"
        time.sleep(0.2)


@pytest.fixture(scope="module")
def host_flight(tmp_path_factory):
    run = run_transfer(tmp_path_factory.mktemp("host"), "orbit_raising", SEGMENTS, PERIOD_S)
    assert run.returncode == 0, run.stderr[-3000:]
    return read_bag(run.bag)


@pytest.fixture(scope="module")
def compose_flight(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("compose")
    flight = fly(tmp, tmp / "bags" / "bag")
    write_measured("compose_flight", {"wall_s": round(flight.wall_s, 1)})
    assert flight.returncode == 0, flight.log[-3000:]
    assert "result 0 (transfer complete)" in flight.log, flight.log[-3000:]
    assert containers(flight.project) == [], "the flight's containers were not removed"
    return read_bag(tmp / "bags" / "bag")


def test_the_compose_flight_is_the_host_flight_message_for_message(host_flight, compose_flight) -> None:
    host, compose = by_kind(host_flight), by_kind(compose_flight)
    assert set(compose) == set(host) == {"OrbitalElements", "TetherCurrent", "CurrentLaw"}
    for kind in host:
        assert len(compose[kind]) == len(host[kind]), kind
        pairs = enumerate(zip(compose[kind], host[kind], strict=True))
        first = next((i for i, (a, b) in pairs if a != b), None)
        assert first is None, f"{kind}: message {first} differs"
    steps = len(compose_flight.current_step)
    assert steps > 20000 and np.array_equal(compose_flight.elements_step, np.arange(steps + 1))


def test_killed_controller_container_is_restarted_and_the_transfer_completes_as_without_fault(
        tmp_path: Path, host_flight) -> None:
    bag = tmp_path / "bags" / "bag"
    seen: dict[str, object] = {}

    def kill_controller(project: str, proc: subprocess.Popen) -> None:
        wait_for_steps(bag, 5000, proc)
        [name] = containers(project, "current_controller")
        os.kill(int(podman("inspect", "--format", "{{.State.Pid}}", name)), signal.SIGKILL)
        seen["killed_at_step"] = steps_on_disk(bag)
        seen["name"] = name
        deadline = time.monotonic() + 120
        while int(podman("inspect", "--format", "{{.RestartCount}}", name).strip() or 0) < 1:
            assert time.monotonic() < deadline and proc.poll() is None, "the controller was not restarted"
            time.sleep(0.2)
        seen["restarts"] = int(podman("inspect", "--format", "{{.RestartCount}}", name).strip())

    flight = fly(tmp_path, bag, during=kill_controller)
    assert flight.returncode == 0, flight.log[-3000:]
    assert seen["restarts"] >= 1, seen
    faulted = read_bag(bag, raw=False)
    steps = np.unique(faulted.elements_step)
    assert np.array_equal(steps, np.arange(len(host_flight.elements_step))), "every step, once or held"
    assert seen["killed_at_step"] < len(steps) - 1000, ("the kill came too late to be mid-transfer", seen)
    # each step's elements (its first publication) are the fault-free flight's, exactly
    first = np.searchsorted(faulted.elements_step, steps)
    assert np.array_equal(faulted.elements_step[first], steps)
    assert np.array_equal(faulted.elements[first], host_flight.elements)
    assert np.array_equal(faulted.elements[-1], host_flight.elements[-1])
    held = len(faulted.elements_step) - len(steps)
    write_measured("controller_killed", {"killed_at_step": seen["killed_at_step"],
                                         "restarts": seen["restarts"], "republished": held,
                                         "wall_s": round(flight.wall_s, 1)})
    assert held >= 1, "the plant re-published no step while the controller was down"


def test_sigint_of_the_flight_removes_its_containers_and_leaves_a_complete_bag(tmp_path: Path) -> None:
    bag = tmp_path / "bags" / "bag"

    def interrupt(project: str, proc: subprocess.Popen) -> None:
        wait_for_steps(bag, 3000, proc)
        os.killpg(proc.pid, signal.SIGINT)

    flight = fly(tmp_path, bag, during=interrupt)
    assert flight.returncode == 130, flight.log[-3000:]
    assert containers(flight.project) == [], podman("ps", "-a")
    assert bag_is_complete(bag), "the recorder did not close the bag"
    contents = read_bag(bag, raw=False)
    steps = len(contents.elements_step)
    assert steps >= 3000 and np.array_equal(contents.elements_step, np.arange(steps))
