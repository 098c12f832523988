"""``ros2 run edt_tools send_goal``: send the ``Transfer`` goal of a scenario and wait for the result.

The one-shot client of ``transfer.launch.py`` and of the compose file's ``goal`` service: it waits
for the guidance's action server, sends the scenario's target, segments and current limit, logs
the feedback (sim time against the planned flight time), logs the result and exits with its code::

    ros2 run edt_tools send_goal --ros-args -r __ns:=/edt -p scenario:=orbit_raising

Exit status: the result's ``error_code`` (0 success, 1 invalid goal, 2 uncontrollable, 3 busy,
4 canceled, 5 plant lost, 6 missed: flown to the end without landing within the goals; see
``edt_msgs/action/Transfer``), or one of the codes below for the sender's own failures.
"""

import math
import signal
import sys
import time

import rclpy
from edt_core.guidance.request import LawKind
from edt_ros.ros_common import TRANSFER_ACTION
from edt_ros.ros_parameters import ParameterError, ParameterSpec, declare_parameters
from rclpy.action import ActionClient
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from edt_msgs.action import Transfer
from edt_tools.graph import goals
from edt_tools.inputs.scenario import Scenario, ScenarioError, load_scenario

EXIT_NO_SERVER = 10
"""The guidance's action server did not appear, or answered no goal request, within
``server_timeout_s``."""
EXIT_REJECTED = 11
"""The guidance rejected the goal."""
EXIT_TIMEOUT = 12
"""No result within ``timeout_s``."""
EXIT_BAD_PARAMETER = 13
"""An invalid parameter or scenario; nothing was sent."""
EXIT_INTERRUPTED = 130
"""Ctrl-C: the goal was canceled (the guidance publishes a zero law)."""

PARAMETERS = [
    ParameterSpec("scenario", "orbit_raising", "Shipped scenario whose goal is sent", read_only=True),
    ParameterSpec("scenario_file", "", "Scenario YAML file; overrides 'scenario' when set",
                  read_only=True),
    ParameterSpec("segments", 0, "Guidance segments N; 0: the scenario's [-]", 0, 10000, True),
    ParameterSpec("control_period_s", 0.0, "Control period the goal asks for; 0: the plant's [s]",
                  0.0, 3600.0, True),
    ParameterSpec("server_timeout_s", 120.0, "Wall time to wait for the action server [s]",
                  0.1, 86400.0, True),
    ParameterSpec("plant_wait_s", 60.0,
                  "Wall time to keep re-sending while the guidance has no elements yet [s]",
                  0.0, 86400.0, True),
    ParameterSpec("timeout_s", 0.0, "Wall-time limit of the flight; 0: none [s]", 0.0, 1e7, True),
]


def goal_of(scenario: Scenario, segments: int = 0, control_period_s: float = 0.0) -> Transfer.Goal:
    """The ``Transfer`` goal that flies ``scenario`` (segments 0: the scenario's): the same goal
    ``edt transfer`` sends."""
    goal = Transfer.Goal(is_change=False, segments=int(segments or scenario.segments),
                         current_limit_a=float(scenario.onboard.vehicle.current_limit_a),
                         control_period_s=float(control_period_s))
    (goal.a_km, goal.e, goal.inclination_rad, goal.raan_rad, goal.argp_rad) = (
        float(v) for v in scenario.target.elements)
    # the scenario's guidance options, as `edt transfer` sends them
    goal.guidance_mode = str(scenario.options.mode)
    goal.overdrive = float(scenario.options.overdrive)
    goal.law = str(getattr(scenario.options, "law", LawKind.EQ11))
    goal.free_elements = list(getattr(scenario, "free", ()))
    return goal


def result_lines(result: Transfer.Result) -> list[str]:
    fe = result.final_elements
    return [
        f"result {result.error_code} ({result.message}) after {result.flight_time_s / 3600.0:.3f} h "
        f"sim time, max |I| {result.max_abs_current_a:.4f} A",
        f"final a {fe.a_km:.4f} km  e {fe.e:.6f}  i {math.degrees(fe.inclination_rad):.5f} deg  "
        f"raan {math.degrees(fe.raan_rad):.5f} deg  argp {math.degrees(fe.argp_rad):.4f} deg",
        f"error a {result.error_a_km:+.4f} km  e {result.error_e:+.6f}  "
        f"i {math.degrees(result.error_inclination_rad):+.5f} deg  "
        f"raan {math.degrees(result.error_raan_rad):+.5f} deg  "
        f"argp {math.degrees(result.error_argp_rad):+.4f} deg",
    ]


class GoalSender(Node):
    """Sends one ``Transfer`` goal and follows it to the end."""

    def __init__(self) -> None:
        super().__init__("send_goal")
        self.params = declare_parameters(self, PARAMETERS)
        p = self.params
        try:
            if p["scenario_file"]:
                self.scenario = load_scenario(path=p["scenario_file"])
            else:
                self.scenario = load_scenario(name=p["scenario"])
        except ScenarioError as err:
            raise ParameterError(f"scenario: {err}") from None
        self.goal = goal_of(self.scenario, p["segments"], p["control_period_s"])
        self.client = ActionClient(self, Transfer, TRANSFER_ACTION)
        self.executor_ = SingleThreadedExecutor(context=self.context)
        self.executor_.add_node(self)
        self.goal_handle = None

    def spin_until(self, predicate, limit_s: float | None) -> bool:
        """Spin until ``predicate()`` (True) or for ``limit_s`` (False; None: no limit)."""
        deadline = None if limit_s is None else time.monotonic() + limit_s
        while not predicate():
            if deadline is not None and time.monotonic() > deadline:
                return False
            self.executor_.spin_once(timeout_sec=0.05)
        return True

    def on_feedback(self, msg) -> None:
        fb = msg.feedback
        total = fb.predicted_total_s
        pct = 100.0 * fb.elapsed_s / total if total > 0 else 0.0
        self.get_logger().info(
            f"segment {fb.segment_index + 1}/{fb.segment_count}  sim {fb.elapsed_s / 3600.0:.2f} h of "
            f"{total / 3600.0:.2f} h ({pct:.1f} %)  remaining a {fb.remaining_a_km:+.3f} km",
            throttle_duration_sec=5.0)

    def run(self) -> int:
        log = self.get_logger()
        name = self.scenario.name
        server = self.resolve_service_name(TRANSFER_ACTION)
        log.info(f"waiting for the action server {server} (scenario {name})")
        if not self.spin_until(self.client.server_is_ready, self.params["server_timeout_s"]):
            log.error(f"no Transfer action server after {self.params['server_timeout_s']:g} s")
            return EXIT_NO_SERVER
        deadline = time.monotonic() + self.params["plant_wait_s"]
        limit = self.params["timeout_s"] or math.inf
        while True:
            try:  # a goal whose reply is lost is sent again (edt_tools.graph.goals)
                self.goal_handle = goals.send_goal(
                    self.client, self.goal, self.spin_until, self.params["server_timeout_s"],
                    feedback=self.on_feedback,
                    on_resend=lambda n: log.warning(f"no answer to the goal: sending it again (request {n})"))
            except goals.NoAnswerError as err:
                log.error(f"the action server {server} does not answer: {err}")
                return EXIT_NO_SERVER
            if not self.goal_handle.accepted:
                log.error("the guidance rejected the goal")
                return EXIT_REJECTED
            log.info(f"goal accepted: {name}, {self.goal.segments} segment(s), "
                     f"limit {self.goal.current_limit_a:g} A")
            try:
                response = goals.get_result(self.goal_handle, self.spin_until, limit)
            except goals.NoAnswerError:
                log.error(f"no result within {self.params['timeout_s']:g} s: canceling the goal")
                self.cancel()
                return EXIT_TIMEOUT
            result: Transfer.Result = response.result
            if result.error_code != Transfer.Result.PLANT_LOST or time.monotonic() > deadline:
                break
            log.info("the guidance has no elements from the plant yet: re-sending in 0.5 s")
            time.sleep(0.5)
        self.goal_handle = None
        level = log.info if result.error_code == Transfer.Result.SUCCESS else log.error
        for line in result_lines(result):
            level(line)
        return int(result.error_code)

    def cancel(self) -> None:
        if self.goal_handle is None:
            return
        future = self.goal_handle.cancel_goal_async()
        self.spin_until(future.done, 5.0)
        self.goal_handle = None


def _interrupt(_signum: int, _frame) -> None:
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> None:
    # Python's own SIGINT handling (not rclpy's context shutdown), so that Ctrl-C, a launch
    # shutdown or `docker stop` (SIGTERM) can still cancel the goal before the process exits.
    rclpy.init(args=sys.argv if argv is None else argv,
               signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    signal.signal(signal.SIGTERM, _interrupt)
    node = None
    code = EXIT_BAD_PARAMETER
    try:
        try:
            node = GoalSender()
        except ParameterError as err:
            print(f"[FATAL] refusing to start: parameter {err}", file=sys.stderr)
        else:
            try:
                code = node.run()
            except KeyboardInterrupt:
                node.cancel()
                code = EXIT_INTERRUPTED
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    raise SystemExit(code)
