"""Bad input: scenario files, requests the physics cannot serve, goals, parameters, rogue messages.

Each is refused with one clear line naming the field and the reason, exits non-zero (the CLI) or
answers with an error code (the guidance), and changes nothing: no bag, JSON or run directory is
created; no law is published; a refused parameter keeps its value; a rogue message is ignored.
The nodes run in this process on a private rclpy Context with an explicit executor.
"""

import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from edt_core.physics.constants import MU_EARTH_KM3_S2
from edt_core.physics.elements import elements_to_cartesian
from edt_ros.diagnostics import DIAGNOSTICS_TOPIC
from edt_ros.ros_common import CURRENT_TOPIC, ELEMENTS_TOPIC, LAW_QOS, LAW_TOPIC, STEP_QOS, TRANSFER_ACTION
from edt_tools.cli.main import main as edt_main
from in_process import InProcess, trusting
from rclpy.action import ActionClient
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from support.ros_domains import unique_domain

from edt_msgs.action import Transfer
from edt_msgs.msg import CurrentLaw, OrbitalElements, TetherCurrent

ROOT = Path(__file__).resolve().parents[2]
BASE = {"initial": {"a_km": 6878, "e": 0.02, "i_deg": 30, "raan_deg": 0, "argp_deg": 30},
        "change": {"a_km": 200}, "guidance": {"segments": 1}}
MEASURED: dict[str, list] = {"scenario_files": [], "goals": [], "parameters": [], "rogue": []}


@pytest.fixture(scope="module", autouse=True)
def write_measured():
    yield
    out = ROOT / "out" / "faults"
    out.mkdir(parents=True, exist_ok=True)
    (out / "measured_bad_input.json").write_text(json.dumps(MEASURED, indent=2) + "\n")


def with_(path: str, value) -> dict:
    """BASE with ``path`` (dotted; value None deletes the key) set."""
    data = json.loads(json.dumps(BASE))
    *parents, key = path.split(".")
    node = data
    for p in parents:
        node = node.setdefault(p, {})
    if value is None:
        node.pop(key, None)
    else:
        node[key] = value
    return data


NAN, INF = float("nan"), float("inf")
# (case, scenario data or raw YAML text, what the error line must start with after "error: ")
BAD_FILES = [
    ("unknown key", with_("colour", "red"), "colour: unknown key"),
    ("unknown nested key", with_("vehicle.mass_lb", 2000), "vehicle.mass_lb: unknown key"),
    ("missing initial", with_("initial", None), "initial: missing"),
    ("missing initial.a_km", with_("initial.a_km", None), "initial.a_km: missing"),
    ("wrong type (string)", with_("initial.e", "small"), "initial.e: must be a number"),
    ("wrong type (float segments)", with_("guidance.segments", 2.5), "guidance.segments: must be an integer"),
    ("NaN", with_("initial.a_km", NAN), "initial.a_km: must be finite"),
    ("inf", with_("vehicle.current_limit_A", INF), "vehicle.current_limit_A: must be finite"),
    ("e < 0", with_("initial.e", -0.1), "initial.e: must be in [0, 1)"),
    ("e >= 1 (target)", with_("change.e", 0.98), "change.e: target eccentricity must be in [0, 1)"),
    ("perigee below 100 km", with_("initial.a_km", 6450), "initial.a_km: perigee altitude"),
    ("mass 0", with_("vehicle.mass_kg", 0), "vehicle.mass_kg: must be > 0"),
    ("tether length < 0", with_("vehicle.tether_length_km", -15), "vehicle.tether_length_km: must be > 0"),
    ("current limit 0", with_("vehicle.current_limit_A", 0), "vehicle.current_limit_A: must be > 0"),
    ("segments 0", with_("guidance.segments", 0), "guidance.segments: must be >= 1"),
    ("not YAML", "initial: {a_km: 6878, e: [", "config: not valid YAML"),
    ("not a mapping", "- 1\n- 2\n", "scenario: must be a mapping"),
]
PHYSICS = [
    ("Delta i at i = 0", {"initial": {"a_km": 6878, "e": 0.02, "i_deg": 0, "raan_deg": 0, "argp_deg": 30},
                          "change": {"i_deg": 1}},
     "i_deg: cannot be changed: orbit lies in the magnetic equator"),
    ("Delta Omega at i = 0", {"initial": {"a_km": 6878, "e": 0.02, "i_deg": 0, "raan_deg": 0, "argp_deg": 30},
                              "change": {"raan_deg": 1}}, "raan_deg: cannot be changed"),
    ("Delta a at i = 90", {"initial": {"a_km": 6878, "e": 0.02, "i_deg": 90, "raan_deg": 0, "argp_deg": 30},
                           "change": {"a_km": 50}}, "a_km: cannot be changed: orbit is magnetically polar"),
    ("Delta e at i = 90", {"initial": {"a_km": 6878, "e": 0.02, "i_deg": 90, "raan_deg": 0, "argp_deg": 30},
                           "change": {"e": 0.001}}, "e: cannot be changed"),
    ("Delta omega at e < 1e-4",
     {"initial": {"a_km": 6878, "e": 0.00005, "i_deg": 30, "raan_deg": 0, "argp_deg": 30},
      "change": {"argp_deg": 5}}, "argp_deg: cannot be changed: eccentricity"),
]


def write_config(folder: Path, data) -> Path:
    path = folder / "scenario.yaml"
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data))
    return path


def run_cli(capsys, argv: list[str]) -> tuple[int, str]:
    code = edt_main(argv)
    captured = capsys.readouterr()
    return code, captured.err


def file_cases():
    for case, data, start in BAD_FILES + PHYSICS:
        for command in ("simulate", "transfer"):
            yield pytest.param(case, data, start, command, id=f"{command}-{case}")


@pytest.mark.parametrize("case,data,start,command", list(file_cases()))
def test_bad_scenario_file_is_refused(case, data, start, command, tmp_path, capsys) -> None:
    config = write_config(tmp_path, data)
    outputs = [tmp_path / name for name in ("bag", "result.json", "run")]
    extra = (["--json", str(outputs[1])] if command == "simulate" else
             ["--bag", str(outputs[0]), "--json", str(outputs[1]), "--run-dir", str(outputs[2]), "--quiet"])
    code, err = run_cli(capsys, [command, "--config", str(config), *extra])
    err_lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2, f"{command} {case}: exit {code}, {err}"
    assert len(err_lines) == 1, f"{command} {case}: one line, got {err_lines}"
    assert "Traceback" not in err
    assert not any(p.exists() for p in outputs), "nothing created"
    MEASURED["scenario_files"].append({"case": case, "command": command, "exit": code,
                                       "message": err_lines[0]})
    assert err_lines[0].startswith(f"edt {command}: error: {start}"), err_lines[0]


@pytest.mark.parametrize("command", ["simulate", "transfer"])
def test_bad_file_through_a_real_process(command, tmp_path) -> None:
    """The same through ``python -m edt_tools`` (interpreter start, argument parsing, exit status)."""
    config = write_config(tmp_path, with_("initial.e", NAN))
    cmd = [sys.executable, "-m", "edt_tools", command, "--config", str(config)]
    if command == "transfer":
        cmd += ["--bag", str(tmp_path / "bag"), "--run-dir", str(tmp_path / "run")]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [f"edt {command}: error: initial.e: must be finite, got nan"]
    assert not (tmp_path / "bag").exists() and not (tmp_path / "run").exists()


# -- nodes in this process -------------------------------------------------------------------------

@pytest.fixture
def here():
    env = InProcess()
    yield env
    env.close()


def elements_msg(a_km=6878.0, e=0.02, i_deg=30.0, raan_deg=0.0, argp_deg=30.0, nu_deg=0.0,
                 step=0, t_s=0.0, period_s=60.0) -> OrbitalElements:
    el = np.array([a_km, e, math.radians(i_deg), math.radians(raan_deg), math.radians(argp_deg),
                   math.radians(nu_deg)])
    msg = OrbitalElements()
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(t_s), int(round((t_s % 1) * 1e9))
    msg.header.frame_id = "geomagnetic"
    msg.step = step
    msg.control_period_s = period_s
    (msg.a_km, msg.e, msg.inclination_rad, msg.raan_rad, msg.argp_rad, msg.true_anomaly_rad) = el
    if math.isfinite(a_km):
        r, v = elements_to_cartesian(el, MU_EARTH_KM3_S2)
        msg.position_km, msg.velocity_km_s = [float(x) for x in r], [float(x) for x in v]
    return msg


def goal_msg(change: bool = True, **fields) -> Transfer.Goal:
    goal = Transfer.Goal(is_change=change, segments=1, current_limit_a=5.0, control_period_s=0.0)
    for key, value in fields.items():
        setattr(goal, key, value)
    return goal


def rosout_errors(here: InProcess, node_name: str) -> list:
    """ERROR records of ``node_name`` published on /rosout, collected while spinning."""
    from rcl_interfaces.msg import Log

    records: list = []
    qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.VOLATILE)
    full = f"{here.namespace.strip('/')}.{node_name}".replace("/", ".")
    here.node(f"rosout_listener_{node_name}").create_subscription(
        Log, "/rosout", lambda m: records.append(m) if m.name == full and m.level >= Log.ERROR else None, qos)
    return records


GOAL_CASES = [
    # (case, elements of the fake plant (i_deg, e) or None for no plant, goal, code, message start)
    ("no elements yet", None, goal_msg(a_km=10.0), "PLANT_LOST", "no elements received"),
    ("NaN field", (30.0, 0.02), goal_msg(a_km=float("nan")), "INVALID_GOAL", "a_km: must be finite"),
    ("segments 0", (30.0, 0.02), goal_msg(a_km=10.0, segments=0), "INVALID_GOAL", "segments: must be >= 1"),
    ("current limit 0", (30.0, 0.02), goal_msg(a_km=10.0, current_limit_a=0.0), "INVALID_GOAL",
     "current_limit_a: must be > 0"),
    ("current limit above the vehicle's", (30.0, 0.02), goal_msg(a_km=10.0, current_limit_a=1e6),
     "INVALID_GOAL", "current_limit_a: 1e+06 A exceeds the vehicle's limit 5 A"),
    ("control period mismatch", (30.0, 0.02), goal_msg(a_km=10.0, control_period_s=10.0), "INVALID_GOAL",
     "control_period_s: the plant runs at 60 s"),
    ("target e >= 1", (30.0, 0.02), goal_msg(e=1.0), "INVALID_GOAL", "e: target eccentricity"),
    ("target perigee < 100 km", (30.0, 0.02), goal_msg(a_km=-450.0), "INVALID_GOAL",
     "a_km: target perigee altitude"),
    ("Delta i at i = 0", (0.0, 0.02), goal_msg(inclination_rad=0.01), "UNCONTROLLABLE",
     "i_deg: cannot be changed"),
    ("Delta Omega at i = 0", (0.0, 0.02), goal_msg(raan_rad=0.01), "UNCONTROLLABLE",
     "raan_deg: cannot be changed"),
    ("Delta a at i = 90", (90.0, 0.02), goal_msg(a_km=10.0), "UNCONTROLLABLE", "a_km: cannot be changed"),
    ("Delta e at i = 90", (90.0, 0.02), goal_msg(e=0.001), "UNCONTROLLABLE", "e: cannot be changed"),
    ("Delta omega at e < 1e-4", (30.0, 5e-5), goal_msg(argp_rad=0.05), "UNCONTROLLABLE",
     "argp_deg: cannot be changed"),
    ("free element unknown", (30.0, 0.02), goal_msg(a_km=10.0, free_elements=["nu"]), "INVALID_GOAL",
     "free_elements: unknown element 'nu' (allowed: argp, raan)"),
    ("free element twice", (30.0, 0.02), goal_msg(a_km=10.0, free_elements=["argp", "argp"]),
     "INVALID_GOAL", "free_elements: repeated element"),
    ("free elements in a paper goal", (30.0, 0.02),
     goal_msg(a_km=10.0, guidance_mode="paper", free_elements=["argp", "raan"]), "INVALID_GOAL",
     "free_elements: only a precise goal"),
    ("unknown law", (30.0, 0.02), goal_msg(a_km=10.0, law="lqr"), "INVALID_GOAL",
     "law: must be one of eq11, costate"),
    ("costate law in a paper goal", (30.0, 0.02), goal_msg(a_km=10.0, guidance_mode="paper", law="costate"),
     "INVALID_GOAL", "law: costate needs the precise guidance"),
]


def test_goals_the_guidance_cannot_serve_are_answered_with_the_error_code(here) -> None:
    from edt_guidance.guidance_node import GuidanceNode

    guidance = here.bind(GuidanceNode, trusting("fake_plant", "elements_publisher"))
    client_node = here.node("goal_client")
    laws: list[CurrentLaw] = []
    client_node.create_subscription(CurrentLaw, LAW_TOPIC, laws.append, LAW_QOS)
    client = ActionClient(client_node, Transfer, TRANSFER_ACTION)
    plant = here.node("fake_plant").create_publisher(OrbitalElements, ELEMENTS_TOPIC, STEP_QOS)
    here.spin_until(client.server_is_ready, 10.0, "the action server")
    here.spin_until(lambda: plant.get_subscription_count() >= 1, 10.0, "the guidance's subscription")
    for step, (case, plant_state, goal, code, start) in enumerate(GOAL_CASES):
        if plant_state is not None:
            i_deg, e = plant_state
            plant.publish(elements_msg(i_deg=i_deg, e=e, step=step))
            here.spin_until(lambda step=step: guidance.latest is not None and guidance.latest.step == step,
                            5.0, "the elements")
        send = client.send_goal_async(goal)
        here.spin_until(send.done, 10.0, f"the goal response ({case})")
        get = send.result().get_result_async()
        here.spin_until(get.done, 10.0, f"the result ({case})")
        result = get.result().result
        assert result.error_code == getattr(Transfer.Result, code), \
            f"{case}: {result.error_code} {result.message}"
        assert result.message.startswith(start), f"{case}: {result.message}"
        MEASURED["goals"].append({"case": case, "code": code, "message": result.message})
    here.spin_for(0.2)
    assert not any(law.active for law in laws), "no law was published for a refused goal"
    # one goal at a time: a second goal while one is flown is refused with BUSY
    plant.publish(elements_msg(step=100))
    here.spin_until(lambda: guidance.latest.step == 100, 5.0, "the elements")
    first = client.send_goal_async(goal_msg(a_km=10.0))
    here.spin_until(first.done, 10.0, "the first goal")
    here.spin_until(lambda: any(law.active for law in laws), 10.0, "the first goal's law")
    second = client.send_goal_async(goal_msg(a_km=20.0))
    here.spin_until(second.done, 10.0, "the second goal")
    get = second.result().get_result_async()
    here.spin_until(get.done, 10.0, "the second result")
    busy = get.result().result
    assert busy.error_code == Transfer.Result.BUSY and busy.message.startswith("busy"), busy.message
    MEASURED["goals"].append({"case": "second goal while one is flown", "code": "BUSY",
                              "message": busy.message})
    assert guidance.run is not None and guidance.run.result is None, "the first goal flies on"


PARAMETER_CASES = [
    # (node, parameter, bad value, what the reason must contain)
    ("plant", "command_timeout_s", -1.0, "out of range"),
    ("plant", "command_timeout_s", float("nan"), "out of range"),
    ("plant", "command_timeout_s", float("inf"), "out of range"),
    # a value of the wrong type: the reason names the parameter, the type it must have and the
    # type (and value) given; rclpy's own check would say only "Wrong parameter type, expected
    # 'Type.DOUBLE' got 'Type.STRING'" (edt_ros.ros_parameters)
    ("plant", "command_timeout_s", "soon",
     "command_timeout_s: wrong type: must be a double, got a string ('soon')"),
    ("plant", "command_timeout_s", 2, "command_timeout_s: wrong type: must be a double, got an integer (2); "
     "write 2.0"),
    ("plant", "command_timeout_s", True,
     "command_timeout_s: wrong type: must be a double, got a bool (True)"),
    ("guidance", "feedback_period_steps", 2.5,
     "feedback_period_steps: wrong type: must be an integer, got a double (2.5)"),
    ("guidance", "matrix", 3, "matrix: wrong type: must be a string, got an integer (3)"),
    ("current_controller", "law_timeout_s", [1.0, 2.0],
     "law_timeout_s: wrong type: must be a double, got a double array ([1.0, 2.0])"),
    ("plant", "control_period_s", 5.0, "read-only"),
    ("plant", "initial_a_km", 7000.0, "read-only"),
    ("current_controller", "law_timeout_s", 0.0, "out of range"),
    ("current_controller", "law_timeout_s", float("nan"), "out of range"),
    ("guidance", "grid_step_deg", 0.0, "out of range"),
    ("guidance", "matrix", "bogus", "matrix: must be one of"),
    ("guidance", "feedback_period_steps", 0, "out of range"),
    ("guidance", "mass_kg", -1.0, "out of range"),
]


def test_invalid_parameter_set_at_runtime_is_refused_with_the_reason(here) -> None:
    from edt_guidance.controller_node import ControllerNode
    from edt_guidance.guidance_node import GuidanceNode
    from edt_sim.plant_node import PlantNode

    nodes = {"plant": here.bind(PlantNode), "current_controller": here.bind(ControllerNode),
             "guidance": here.bind(GuidanceNode)}
    for name, param, value, reason in PARAMETER_CASES:
        node = nodes[name]
        before = node.get_parameter(param).value
        result = node.set_parameters([Parameter(param, value=value)])[0]
        assert not result.successful, f"{name}.{param} = {value!r} accepted"
        assert reason in result.reason, f"{name}.{param} = {value!r}: {result.reason}"
        assert node.get_parameter(param).value == before, "a refused value changes nothing"
        assert node.describe_parameter(param).type == Parameter.Type.from_parameter_value(before).value, \
            f"{name}.{param}: the declared type stays"
        MEASURED["parameters"].append({"node": name, "parameter": param, "value": repr(value),
                                       "reason": result.reason})
    ok = nodes["plant"].set_parameters([Parameter("command_timeout_s", value=2.0)])[0]
    assert ok.successful and nodes["plant"].get_parameter("command_timeout_s").value == 2.0


def test_wrong_type_through_the_parameter_service_gets_the_same_reason(here) -> None:
    """What ``ros2 param set <ns>/plant command_timeout_s soon`` gets back: the running node's
    SetParameters service answers with the reason that names the parameter and both types."""
    from edt_sim.plant_node import PlantNode
    from rcl_interfaces.msg import Parameter as ParameterMsg
    from rcl_interfaces.msg import ParameterType, ParameterValue
    from rcl_interfaces.srv import DescribeParameters, SetParameters

    here.bind(PlantNode)
    client_node = here.node("param_client")
    set_client = client_node.create_client(SetParameters, f"{here.namespace}/plant/set_parameters")
    describe = client_node.create_client(DescribeParameters, f"{here.namespace}/plant/describe_parameters")
    here.spin_until(lambda: set_client.service_is_ready() and describe.service_is_ready(), 10.0,
                    "the plant's parameter services")
    value = ParameterValue(type=ParameterType.PARAMETER_STRING, string_value="soon")
    future = set_client.call_async(SetParameters.Request(
        parameters=[ParameterMsg(name="command_timeout_s", value=value)]))
    here.spin_until(future.done, 10.0, "the answer of set_parameters")
    (result,) = future.result().results
    assert not result.successful
    assert result.reason == "command_timeout_s: wrong type: must be a double, got a string ('soon')"
    future = describe.call_async(DescribeParameters.Request(names=["command_timeout_s"]))
    here.spin_until(future.done, 10.0, "the answer of describe_parameters")
    (descriptor,) = future.result().descriptors
    assert descriptor.type == ParameterType.PARAMETER_DOUBLE, "the declared type stays"
    MEASURED["parameters"].append({"node": "plant", "parameter": "command_timeout_s (SetParameters service)",
                                   "value": "'soon'", "reason": result.reason})


@pytest.mark.parametrize("param, value, reason", [
    ("initial_e", 1.5, "refusing to start: plant: parameter initial_e (double): "),
    ("command_timeout_s", 5, "refusing to start: plant: parameter command_timeout_s (double): wrong type: "
     "must be a double, got an integer (5); write 5.0"),
], ids=["out-of-range", "wrong-type"])
def test_node_refuses_to_start_with_an_invalid_parameter_file(tmp_path, param: str, value,
                                                              reason: str) -> None:
    """Brought up in process (``composed --autostart``): the configuration is refused, exit 2
    with one line (through the lifecycle services: tests/faults/test_lifecycle.py)."""
    from edt_tools.graph.processes import executable_path

    params = tmp_path / "plant.yaml"
    params.write_text(yaml.safe_dump({"/**": {"ros__parameters": {param: value}}}))
    env = dict(os.environ, ROS_DOMAIN_ID=str(unique_domain()))
    cmd = [str(executable_path("edt_tools", "composed")), "--nodes", "plant", "--autostart", "--ros-args",
           "--params-file", str(params)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=60, env=env)
    assert proc.returncode == 2
    assert reason in proc.stderr and "Traceback" not in proc.stderr, proc.stderr
    MEASURED["parameters"].append({"node": "plant", "parameter": f"{param} (file, at start)",
                                   "value": repr(value), "reason": proc.stderr.strip().splitlines()[-1]})


def law_msg(x_a, active=True, start_s=0.0, duration_s=1e6, limit_a=5.0) -> CurrentLaw:
    law = CurrentLaw(active=active, segment_index=0, segment_count=1, segment_duration_s=duration_s,
                     tof_s=duration_s, current_limit_a=limit_a)
    law.x_a = [float(v) for v in x_a]
    law.segment_start.sec = int(start_s)
    return law


def test_rogue_nan_messages_are_ignored_and_logged_at_most_once_per_second(here) -> None:
    from edt_guidance.controller_node import ControllerNode

    # the test's node stands for the graph's own (faulty) writers; foreign ones: test_rogue_publishers.py
    controller = here.bind(ControllerNode, trusting("rogue", "law_publisher", "elements_publisher"))
    errors = rosout_errors(here, "current_controller")
    rogue = here.node("rogue")
    law_pub = rogue.create_publisher(CurrentLaw, LAW_TOPIC, LAW_QOS)
    el_pub = rogue.create_publisher(OrbitalElements, ELEMENTS_TOPIC, STEP_QOS)
    currents: list[TetherCurrent] = []
    rogue.create_subscription(TetherCurrent, CURRENT_TOPIC, currents.append, STEP_QOS)
    statuses: list[DiagnosticArray] = []
    rogue.create_subscription(DiagnosticArray, DIAGNOSTICS_TOPIC, statuses.append, 50)
    here.spin_until(lambda: el_pub.get_subscription_count() >= 1 and law_pub.get_subscription_count() >= 1,
                    10.0, "the controller's subscriptions")
    good_law = [2.0, 0.5, -0.5, 1.0, 0.0]
    law_pub.publish(law_msg(good_law))
    here.spin_until(lambda: controller.controller.law is not None, 5.0, "the law")
    el_pub.publish(elements_msg(step=0))
    here.spin_until(lambda: len(currents) == 1, 5.0, "the answer to a valid step")
    reference_current = currents[0].current_a
    here.spin_for(0.3)
    # a burst of NaN elements and NaN laws over 2.5 s: nothing answered, the law kept
    n_burst, t0, first_unix = 50, time.monotonic(), time.time()
    for k in range(n_burst):
        el_pub.publish(elements_msg(a_km=float("nan"), step=1 + k))
        law_pub.publish(law_msg([float("nan")] * 5))
        here.spin_for(0.05)
    burst_s = time.monotonic() - t0
    here.spin_for(0.3)
    assert len(currents) == 1, "no command for a non-finite elements message"
    assert list(controller.controller.law.x_a) == good_law, "a non-finite law is ignored; the valid one stays"
    # a stale input on /diagnostics: WARN naming the step, counted in stale_inputs, sent at once
    stale = [(st, {kv.key: kv.value for kv in st.values}) for m in statuses for st in m.status
             if st.name.endswith("/current_controller") and st.level == DiagnosticStatus.WARN
             and st.message == "elements of step 1 with a non-finite field ignored"]
    assert stale, [st.message for m in statuses for st in m.status]
    shows_s = float(stale[0][1]["wall_time_s"]) - first_unix
    assert int(stale[0][1]["stale_inputs"]) >= 1 and shows_s <= 1.0, (stale[0][1], shows_s)
    el_pub.publish(elements_msg(step=0))  # the same valid step again: the same answer (old law)
    here.spin_until(lambda: len(currents) == 2, 5.0, "the answer after the burst")
    assert currents[1].current_a == reference_current
    per_message = len(errors) / 2  # two call sites (elements, law), each throttled to 1/s
    limit = 2 * (math.floor(burst_s) + 1)
    assert len(errors) <= limit, \
        f"{len(errors)} error records for {2 * n_burst} rogue messages in {burst_s:.1f} s"
    assert len(errors) >= 2, "each kind logged"
    MEASURED["rogue"].append({"node": "current_controller", "rogue_messages": 2 * n_burst, "burst_s": burst_s,
                              "error_records": len(errors), "commands_for_rogue": len(currents) - 2,
                              "per_call_site": per_message, "stale_input_warn_s": shows_s})


def test_rogue_nan_command_and_law_do_not_move_the_plant(here) -> None:
    from edt_sim.plant_node import PlantNode

    plant = here.bind(PlantNode, [Parameter("expected_subscribers", value=1),
                                  Parameter("control_period_s", value=60.0),
                                  Parameter("command_timeout_s", value=0.3),
                                  *trusting("rogue", "command_publisher", "law_publisher")])
    errors = rosout_errors(here, "plant")
    rogue = here.node("rogue")
    elements: list[OrbitalElements] = []
    rogue.create_subscription(OrbitalElements, ELEMENTS_TOPIC, elements.append, STEP_QOS)
    cmd_pub = rogue.create_publisher(TetherCurrent, CURRENT_TOPIC, STEP_QOS)
    law_pub = rogue.create_publisher(CurrentLaw, LAW_TOPIC, LAW_QOS)
    here.spin_until(lambda: len(elements) >= 1, 10.0, "step 0")
    here.spin_until(lambda: cmd_pub.get_subscription_count() >= 1, 10.0, "the plant's subscription")
    law_pub.publish(law_msg([1.0, 0, 0, 0, 0]))
    here.spin_until(lambda: plant.transfer_active, 5.0, "the active law")
    n_burst, t0 = 40, time.monotonic()
    for _ in range(n_burst):
        cmd_pub.publish(TetherCurrent(step=0, current_a=float("nan"), law_active=True))
        law_pub.publish(law_msg([float("nan")] * 5))
        here.spin_for(0.05)
    burst_s = time.monotonic() - t0
    assert plant.step == 0 and plant.t_ns == 0, "a non-finite command does not advance the plant"
    assert plant.transfer_active, "a non-finite law does not end the transfer"
    assert {m.step for m in elements} == {0} and all(m.current_a == 0.0 for m in elements[1:]), \
        "step 0 re-requested while the plant holds 0 A"
    cmd_pub.publish(TetherCurrent(step=0, current_a=2.0, law_active=True))
    here.spin_until(lambda: any(m.step == 1 for m in elements), 5.0, "step 1")
    assert [m.current_a for m in elements if m.step == 1] == [2.0]
    # three throttled call sites: non-finite command, non-finite law, command timeout
    assert 2 <= len(errors) <= 3 * (math.floor(burst_s) + 1), len(errors)
    MEASURED["rogue"].append({"node": "plant", "rogue_messages": 2 * n_burst, "burst_s": burst_s,
                              "error_records": len(errors), "steps_advanced_by_rogue": 0,
                              "republished_while_holding": len(elements) - 2})
