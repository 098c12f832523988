"""Running the node graph with faults injected, and reading back what it recorded.

Two ways to drive the graph, both with the real node executables in separate processes, each run
in its own ROS domain and namespace:

- :func:`fly_faulted` runs ``edt transfer``'s own orchestrator (``transfer.fly_graph``) in this
  process, with an ``on_progress`` hook that kills nodes mid-flight (what ``edt transfer`` does
  about it is the behaviour under test);
- :class:`LiveGraph` starts the nodes itself (``edt_tools.graph.processes.Graph``) and talks to the
  guidance with its own action client on a private rclpy Context: for faults where no
  orchestrator must intervene (a dead plant), for relays between nodes, and for goal after goal
  through one graph.

Every wait is for something observable (the bag on disk, the process table, a topic's
endpoints, an answer), bounded by a generous timeout: the machine may be loaded, so no test
relies on how long a step takes. :meth:`LiveGraph.close` and ``fly_graph`` stop every process
they started.
"""

import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from edt_core.guidance.law.current_law import sampled_current_a
from edt_tools.bag_io.reader import BagContents, read_bag
from edt_tools.flight.engine import FlightResult, fly
from edt_tools.graph import goals
from edt_tools.graph.processes import Graph
from edt_tools.graph.transfer import (
    Supervision,
    TransferError,
    fly_graph,
    graph_environment,
    node_parameters,
    write_parameter_files,
)
from edt_tools.inputs.scenario import Scenario, scenario_from_dict
from support.paper_bands import TO_PRINTED, half_amplitude
from support.ros_domains import unique_domain

HERE = Path(__file__).resolve().parent

PERIOD_S = 60.0
"""Control period of the fault runs [s] (short flights: a few hundred steps)."""



def short_scenario_dict(delta_a_km: float = 40.0, segments: int = 3, name: str = "fault_raise") -> dict:
    """Orbit raising from the paper's initial orbit by ``delta_a_km`` (a scenario file's content):
    726 steps at 60 s for 40 km."""
    return {
        "name": name,
        "vehicle": {"mass_kg": 1000, "tether_length_km": 15, "current_limit_A": 5},
        "initial": {"a_km": 6878, "e": 0.02, "i_deg": 30, "raan_deg": 0, "argp_deg": 30, "nu_deg": 0},
        "change": {"a_km": delta_a_km},
        "guidance": {"segments": segments},
    }


def short_scenario(delta_a_km: float = 40.0, segments: int = 3, name: str = "fault_raise") -> Scenario:
    """:func:`short_scenario_dict` as a Scenario."""
    return scenario_from_dict(short_scenario_dict(delta_a_km, segments, name))


def reference(scenario: Scenario, segments: int, period_s: float = PERIOD_S) -> FlightResult:
    """The fault-free flight: ``edt simulate``'s sampled mode in-process (the graph flies the same
    algorithm, equal to 1e-6 km; tests/integration)."""
    return fly(scenario, segments=segments, control_period_s=period_s)


def errors_printed(data: dict) -> np.ndarray:
    err = data["error"]
    return np.array([err["a_km"], err["e"], err["i_deg"], err["raan_deg"], err["argp_deg"]])


def band_violations(scenario: Scenario, ref: FlightResult, errors: np.ndarray) -> list[str]:
    """Elements whose final error is worse than the fault-free flight's beyond its band.

    The errors are osculating: each carries the short-period oscillation of half-amplitude h
    (measured as in tests/support/paper_bands.py), so two flights of equal mean error differ by up to 2 h
    between samples. A faulted flight also re-plans from other states than the fault-free one
    (its mean error differs: flying the same 3-segment case with a coast of 0-200 steps before a
    2-segment re-plan gives omega errors of -1.0 to +0.9 deg, fault-free +0.62 deg, h 0.57 deg),
    so the band is on the size of the error: |err| <= |err_fault_free| + 2 h.
    """
    h = half_amplitude(scenario, ref)
    ref_err = ref.errors * TO_PRINTED
    bad = []
    for k, name in enumerate(("a_km", "e", "i_deg", "raan_deg", "argp_deg")):
        if abs(errors[k]) > abs(ref_err[k]) + 2.0 * h[k]:
            bad.append(f"{name}: {errors[k]:.5g} vs fault-free {ref_err[k]:.5g} (h {h[k]:.3g})")
    return bad


@dataclass
class FaultedRun:
    data: dict | None
    error: TransferError | None
    bag: BagContents | None
    bag_path: Path
    run_dir: Path
    events: dict = field(default_factory=dict)
    wall_s: float = 0.0


def fly_faulted(tmp: Path, scenario: Scenario, segments: int, hook, supervision: Supervision | None = None,
                overrides: dict | None = None, timeout_s: float = 120.0) -> FaultedRun:
    """``edt transfer``'s orchestrator with ``hook(view, events)`` called about every 50 ms;
    ``events["probe"]`` is a :class:`Probe` in the graph's domain and namespace."""
    domain = unique_domain()
    namespace = f"/edt_fault_{os.getpid()}_{domain}"
    probe = Probe(domain, namespace)
    events: dict = {"probe": probe}
    t0 = time.monotonic()
    data, error = None, None
    try:
        data = fly_graph(scenario, segments, PERIOD_S, tmp / "bag", tmp / "run",
                         namespace=namespace, quiet=True, timeout_s=timeout_s,
                         supervision=supervision, on_progress=lambda view: hook(view, events),
                         overrides=overrides, domain_id=domain)
    except TransferError as err:
        error = err
    finally:
        probe.close()
        events.pop("probe")
    wall = time.monotonic() - t0
    bag = read_bag(tmp / "bag") if (tmp / "bag").exists() else None
    return FaultedRun(data, error, bag, tmp / "bag", tmp / "run", events, wall)


def spin_executor_until(executor, predicate, timeout_s: float, period_s: float = 0.05) -> bool:
    """Spin ``executor`` until ``predicate()`` holds (True) or ``timeout_s`` has passed (False)."""
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            return False
        executor.spin_once(timeout_sec=period_s)
    return True


class Probe:
    """A node of the test on a private rclpy Context in a graph's domain and namespace (created
    at the first use): sets node parameters at runtime, as ``ros2 param set`` does."""

    def __init__(self, domain: int, namespace: str) -> None:
        self.domain, self.namespace = domain, namespace
        self.node = None
        self.clients: dict = {}

    def _start(self) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node

        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=self.domain)
        self.node = Node("fault_probe", namespace=self.namespace, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_until(self, predicate, timeout_s: float) -> bool:
        return spin_executor_until(self.executor, predicate, timeout_s, period_s=0.02)

    def set_parameter(self, node_name: str, name: str, value, timeout_s: float = 60.0) -> None:
        """Set ``name`` of the running node ``node_name``; the request is sent again while no
        answer comes (a reply can be dropped right after the client appears: edt_tools.graph.goals)."""
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter

        if self.node is None:
            self._start()
        client = self.clients.get(node_name)
        if client is None:
            client = self.clients[node_name] = self.node.create_client(
                SetParameters, f"{self.namespace}/{node_name}/set_parameters")
        deadline = time.monotonic() + timeout_s
        assert self.spin_until(client.service_is_ready, timeout_s), f"{node_name}/set_parameters"
        request = SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()])
        while True:
            future = client.call_async(request)
            if self.spin_until(future.done, min(goals.ANSWER_S, max(0.0, deadline - time.monotonic()))):
                (result,) = future.result().results
                assert result.successful, f"{node_name}.{name} = {value!r}: {result.reason}"
                return
            assert time.monotonic() < deadline, f"no answer from {node_name}/set_parameters"

    def manager(self, names: tuple[str, ...]):
        """A ``LifecycleManager`` of the graph's nodes ``names`` on this probe's node."""
        from edt_tools.graph.lifecycle_manager import LifecycleManager

        if self.node is None:
            self._start()
        return LifecycleManager(self.node, self.namespace, names, self.spin_until)

    def close(self) -> None:
        if self.node is None:
            return
        import rclpy

        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        self.node = None


def bag_so_far(path: Path) -> BagContents | None:
    """What a running recorder has flushed to its bag so far (None while it has no complete
    message record yet): ``read_bag`` reads a bag without footer up to its last flush."""
    try:
        bag = read_bag(path)
    except Exception:  # noqa: BLE001 - a bag just created has no channel or message record yet
        return None
    return bag if len(bag.elements_step) else None


def law_window_s(law) -> tuple[float, float]:
    """(start, end) of a CurrentLaw's segment [sim s]."""
    start = law.segment_start.sec + law.segment_start.nanosec * 1e-9
    return start, start + law.segment_duration_s


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process [s] (/proc/<pid>/stat)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def rss_kib(pid: int) -> int:
    """Resident memory of a process [KiB] (VmRSS of /proc/<pid>/status)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    raise RuntimeError(f"no VmRSS for pid {pid}")


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # a zombie is not alive
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


class LiveGraph:
    """Node processes started by the test, and an action client on a private Context."""

    def __init__(self, tmp: Path, scenario: Scenario, period_s: float = PERIOD_S,
                 names: tuple[str, ...] = ("recorder", "guidance", "current_controller", "plant"),
                 overrides: dict | None = None, remaps: dict[str, list[str]] | None = None,
                 expected_subscribers: int | None = None) -> None:
        import rclpy
        from edt_ros.ros_common import TRANSFER_ACTION
        from rclpy.action import ActionClient
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node

        from edt_msgs.action import Transfer

        self.scenario = scenario
        self.period_s = period_s
        self.domain = unique_domain()
        self.namespace = f"/edt_live_{os.getpid()}_{self.domain}"
        self.run_dir = tmp / "run"
        self.bag_path = tmp / "bag"
        self.run_dir.mkdir(parents=True, exist_ok=True)
        bag = self.bag_path if "recorder" in names else None
        subscribers = expected_subscribers if expected_subscribers is not None else (
            sum(n in names for n in ("recorder", "guidance", "current_controller")))
        params = node_parameters(scenario, period_s, bag, expected_subscribers=subscribers)
        for node, values in (overrides or {}).items():
            params.setdefault(node, {}).update(values)
        self.files = write_parameter_files(params, self.run_dir)
        self.remaps = remaps or {}
        env = graph_environment()
        env["ROS_DOMAIN_ID"] = str(self.domain)
        self.graph = Graph(log_dir=self.run_dir, namespace=self.namespace, env=env)
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=self.domain)
        self.node = Node("fault_test", namespace=self.namespace, context=self.context)
        self.Transfer = Transfer
        self.client = ActionClient(self.node, Transfer, TRANSFER_ACTION)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.managers: dict = {}
        self.closed = False
        try:
            for name in names:
                self.start(name)
        except BaseException:
            self.close()
            raise

    def start(self, name: str):
        """Start (or start again) one of the graph's nodes; a managed one is configured and
        activated through its lifecycle services."""
        from edt_tools.graph.lifecycle_manager import BRING_UP_ORDER, LifecycleManager

        process = self.graph.start(name, self.files[name], extra_args=self.remaps.get(name))
        if name in BRING_UP_ORDER:
            if name not in self.managers:
                self.managers[name] = LifecycleManager(self.node, self.namespace, (name,), self.wait)
            self.managers[name].bring_up()
        return process

    def start_script(self, name: str, script: Path, parameters: dict, extra_args: list[str] | None = None):
        """Start a helper node (a Python script of the tests) in the graph's namespace."""
        import yaml

        path = self.run_dir / f"{name}.params.yaml"
        path.write_text(yaml.safe_dump({"/**": {"ros__parameters": parameters}}))
        return self.graph.start(name, path, command=[sys.executable, str(script)], extra_args=extra_args)

    def spin_until(self, predicate, timeout_s: float, what: str) -> None:
        if not spin_executor_until(self.executor, predicate, timeout_s):
            raise TimeoutError(f"timed out after {timeout_s:g} s waiting for {what}")

    def spin_for(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.05)

    def goal(self, scenario: Scenario | None = None, segments: int | None = None, change=None):
        """The scenario's goal (absolute target), or a change ``[a_km, e, i, raan, argp]`` (rad)."""
        sc = scenario or self.scenario
        goal = self.Transfer.Goal(segments=segments or sc.segments,
                                  current_limit_a=sc.vehicle.current_limit_a, control_period_s=self.period_s)
        values = sc.target.elements if change is None else change
        goal.is_change = change is not None
        (goal.a_km, goal.e, goal.inclination_rad, goal.raan_rad, goal.argp_rad) = (float(v) for v in values)
        return goal

    def wait(self, predicate, limit_s: float) -> bool:
        """Spin until ``predicate()`` (True) or for ``limit_s`` (False)."""
        return spin_executor_until(self.executor, predicate, limit_s)

    def send(self, goal, timeout_s: float = 60.0, feedback=None):
        """Send a goal (again while no answer comes: ``edt_tools.graph.goals``); return its goal handle."""
        self.spin_until(self.client.server_is_ready, timeout_s, "the Transfer action server")
        return goals.send_goal(self.client, goal, self.wait, timeout_s, feedback=feedback)

    def start_flight(self, goal, feedback=None, timeout_s: float = 60.0):
        """Send a goal until the guidance flies it (a PLANT_LOST before the plant's first elements:
        again); return (goal handle, result future) once its first feedback has arrived."""
        deadline = time.monotonic() + timeout_s
        while True:
            got = {"fb": False}

            def on_feedback(msg, got=got):
                got["fb"] = True
                if feedback is not None:
                    feedback(msg)

            handle = self.send(goal, feedback=on_feedback)
            assert handle.accepted
            future = handle.get_result_async()
            self.spin_until(lambda got=got, future=future, handle=handle: (
                got["fb"] or future.done() or handle.status in goals.TERMINAL),
                max(0.1, deadline - time.monotonic()), "the flight to start")
            if got["fb"]:
                return handle, future
            result = self.result(handle, timeout_s=max(0.1, deadline - time.monotonic()))
            if result.error_code != self.Transfer.Result.PLANT_LOST:
                raise AssertionError(f"goal refused: {result.message}")
            time.sleep(0.1)

    def result(self, handle, timeout_s: float = 120.0):
        """The result of an accepted goal (asked again if its reply is lost: ``edt_tools.graph.goals``)."""
        return goals.get_result(handle, self.wait, timeout_s).result

    def fly(self, goal, timeout_s: float = 120.0, feedback=None):
        """Send a goal and wait for its result (a PLANT_LOST before the first elements: again)."""
        deadline = time.monotonic() + 60.0
        while True:
            result = self.result(self.send(goal, feedback=feedback), timeout_s)
            if result.error_code != self.Transfer.Result.PLANT_LOST or time.monotonic() > deadline:
                return result
            time.sleep(0.1)

    def fly_behind_helper(self, name: str, script: Path, parameters: dict, goal,
                          timeout_s: float = 120.0) -> tuple:
        """Start a helper node (:meth:`start_script`), then the plant; fly ``goal`` to success and
        stop every node (each must exit 0). Returns (result, wall time of the flight [s])."""
        self.start_script(name, script, parameters)
        self.start("plant")
        t0 = time.monotonic()
        result = self.fly(goal, timeout_s=timeout_s)
        wall_s = time.monotonic() - t0
        codes = self.close()
        assert result.error_code == 0, result.message
        assert all(c == 0 for c in codes.values()), codes
        return result, wall_s

    def pid(self, name: str) -> int:
        return self.graph.nodes[name].process.pid

    def close(self) -> dict[str, int]:
        """Stop every node (SIGINT, then SIGKILL) and the client; return the exit codes."""
        if self.closed:
            return {}
        self.closed = True
        import rclpy

        try:
            codes = self.graph.stop_all()
        finally:
            self.executor.shutdown()
            self.node.destroy_node()
            rclpy.try_shutdown(context=self.context)
        return codes

    def __enter__(self) -> "LiveGraph":
        return self

    def __exit__(self, *_exc) -> None:
        self.close()


def duplicates(steps: np.ndarray) -> dict[int, int]:
    """Steps that occur more than once, with their counts."""
    values, counts = np.unique(steps, return_counts=True)
    return {int(v): int(c) for v, c in zip(values, counts, strict=True) if c > 1}


def stamps_ns(t_s: np.ndarray) -> np.ndarray:
    return np.round(np.asarray(t_s) * 1e9).astype(np.int64)


def commands_by_step(bag: BagContents) -> dict[int, set[float]]:
    """Every distinct current commanded for each step (duplicates of a step must agree)."""
    out: dict[int, set[float]] = {}
    for step, current in zip(bag.current_step, bag.current_a, strict=True):
        out.setdefault(int(step), set()).add(float(current))
    return out


def law_current(bag: BagContents, row: int) -> float | None:
    """The current the controller computes for the elements message ``bag.elements[row]`` from the
    law in force at its stamp (the last law in the bag whose segment holds it; Eq. 11 at mid-period
    clipped to the law's limit, ``sampled_current_a``: the ideal plant has no power limit), or None
    if no active law holds it (a coasting or waiting controller)."""
    t = bag.elements_t_s[row]
    for law in reversed(bag.laws):
        start, end = law_window_s(law)
        if law.active and start <= t < end:
            current, _ = sampled_current_a(np.asarray(law.x_a), bag.elements[row], bag.control_period_s[row],
                                           law.current_limit_a, law.overdrive or 1.0)
            return current
    return None


def unrecorded_commands(bag: BagContents) -> list[int]:
    """Steps k that were flown (elements k + 1 are in the bag) whose command is not in the bag."""
    flown = {int(k) - 1 for k in bag.elements_step if k > 0}
    return sorted(flown - {int(k) for k in bag.current_step})


def runs(steps: list[int]) -> list[tuple[int, int]]:
    """(first, last) of each run of consecutive steps."""
    out: list[tuple[int, int]] = []
    for k in steps:
        if out and k == out[-1][1] + 1:
            out[-1] = (out[-1][0], k)
        else:
            out.append((k, k))
    return out


def assert_unrecorded_only(bag: BagContents, starts: tuple[int, ...] = (0,),
                           ends: tuple[int, ...] = ()) -> None:
    """Commands missing from the bag form runs that begin where a controller started answering
    (``starts``: step 0, the held step after a restart) or end where one was killed (``ends``).

    A controller that starts publishing before its writer has matched the recorder's reader
    loses those first commands for the recorder (volatile durability; the plant got them, and the
    flown current is checked by :func:`assert_flown_as_commanded`); one killed with SIGKILL takes
    its unacknowledged last commands with it. Nothing else may be missing.
    """
    for first, last in runs(unrecorded_commands(bag)):
        assert first in starts or last in ends, (
            f"commands of steps {first}-{last} not recorded (allowed: runs from {starts} or to {ends})")


def assert_flown_as_commanded(bag: BagContents, agree: bool = True) -> None:
    """Each elements message of step k >= 1 carries a command the controller gave for step k - 1,
    or 0 for a step re-published while the plant held 0 A; with ``agree``, every command of a step
    is the same value (a step asked again is answered the same). A step whose command is not in
    the bag (:func:`assert_unrecorded_only` says which may be missing) carries the current the law
    in force gives for it (in one copy at least; others 0 A)."""
    commands = commands_by_step(bag)
    for step in np.unique(bag.elements_step):
        step = int(step)
        if step == 0:
            continue
        rows = np.nonzero(bag.elements_step == step)[0]
        currents = {float(c) for c in bag.elements_current_a[rows]}
        given = commands.get(step - 1)
        if given is None:  # not recorded: the law's current (the same computation, same inputs)
            row = int(np.nonzero(bag.elements_step == step - 1)[0][0])
            law = law_current(bag, row)
            assert law is not None, f"step {step} flown without a law in force at step {step - 1}"
            flown = {c for c in currents if math.isclose(c, law, rel_tol=1e-12, abs_tol=1e-12)}
            assert flown and currents <= flown | {0.0}, (
                f"step {step} flew {sorted(currents)} A, the law in force gives {law} A")
            continue
        assert not agree or len(given) == 1, f"step {step - 1} has disagreeing commands {given}"
        assert currents <= given | {0.0}, f"step {step} flew {sorted(currents)} A, the command was {given}"


def assert_exact_copies(bag: BagContents) -> None:
    """Every elements step published more than once (re-published) carries the same state."""
    for step in duplicates(bag.elements_step):
        rows = bag.elements_step == step
        assert np.all(bag.elements[rows] == bag.elements[rows][0]), f"step {step} re-published changed"


def deg(x: float) -> float:
    return math.degrees(x)



def first_status(bag_path: Path, node: str, level: str, reason: str, after_unix: float = 0.0):
    """The first recorded status of ``node`` (its name's last part) at ``level`` whose reason
    starts with ``reason``, sent after ``after_unix`` (its ``wall_time_s``), and how long after
    that it was sent [s]; (None, None) if there is none."""
    from edt_tools.bag_io.health import read_health

    for status in read_health(bag_path).statuses:
        sent = float(status.values.get("wall_time_s", "nan"))
        if (status.node.rsplit("/", 1)[-1] == node and status.level == level
                and status.message.startswith(reason) and sent >= after_unix):
            return status, sent - after_unix
    return None, None


def last_status(bag_path: Path, node: str):
    """The last recorded status of ``node`` (its name's last part), or None."""
    from edt_tools.bag_io.health import read_health

    mine = [s for s in read_health(bag_path).statuses if s.node.rsplit("/", 1)[-1] == node]
    return mine[-1] if mine else None
