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

import rclpy
from edt_ros.ros_common import TRANSFER_ACTION
from edt_ros.ros_parameters import ParameterError, ParameterSpec, declare_parameters
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from edt_msgs.action import Transfer
from edt_tools.graph.spinning import spin_until
from edt_tools.graph.transfer_client import GoalRejectedError, NoResultError, NoServerError, TransferClient
from edt_tools.graph.transfer_goal import goal_of
from edt_tools.inputs.scenario import ScenarioError, load_scenario

EXIT_NO_SERVER = 10
"""The guidance's action server did not appear, or answered no goal request, within
``server_timeout_s``."""
EXIT_REJECTED = 11
"""The guidance rejected the goal."""
EXIT_TIMEOUT = 12
"""No result within ``timeout_s`` (or none at all for the goal)."""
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
        self.executor_ = SingleThreadedExecutor(context=self.context)
        self.executor_.add_node(self)
        self.client = TransferClient(self, self.spin_until, self.get_logger(), on_feedback=self.on_feedback)

    def spin_until(self, predicate, limit_s: float) -> bool:
        """Spin until ``predicate()`` (True) or for ``limit_s`` (False)."""
        return spin_until(self.executor_, predicate, limit_s)

    def on_feedback(self, fb: Transfer.Feedback) -> None:
        total = fb.predicted_total_s
        pct = 100.0 * fb.elapsed_s / total if total > 0 else 0.0
        self.get_logger().info(
            f"segment {fb.segment_index + 1}/{fb.segment_count}  sim {fb.elapsed_s / 3600.0:.2f} h of "
            f"{total / 3600.0:.2f} h ({pct:.1f} %)  remaining a {fb.remaining_a_km:+.3f} km",
            throttle_duration_sec=5.0)

    def run(self) -> int:
        log = self.get_logger()
        p = self.params
        server = self.resolve_service_name(TRANSFER_ACTION)
        log.info(f"waiting for the action server {server} (scenario {self.scenario.name})")
        try:
            self.client.wait_for_server(p["server_timeout_s"])
            log.info(f"sending the goal: {self.scenario.name}, {self.goal.segments} segment(s), "
                     f"limit {self.goal.current_limit_a:g} A")
            result = self.client.fly(self.goal, p["timeout_s"] or math.inf,
                                     answer_limit_s=p["server_timeout_s"], retry_s=p["plant_wait_s"])
        except NoServerError as err:
            log.error(f"{err} ({server})")
            return EXIT_NO_SERVER
        except GoalRejectedError as err:
            log.error(str(err))
            return EXIT_REJECTED
        except NoResultError as err:
            log.error(f"{err}: canceling the goal")
            self.cancel()
            return EXIT_TIMEOUT
        level = log.info if result.error_code == Transfer.Result.SUCCESS else log.error
        for line in result_lines(result):
            level(line)
        return int(result.error_code)

    def cancel(self) -> None:
        self.client.cancel()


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
