"""The guidance node: the ``Transfer`` action server around the core's guidance.

On a goal (``onboard.goal_request.request_from_goal``) it builds the flight software on its
onboard model (``onboard.flight_software``, as ``edt simulate`` does), publishes each segment's
``CurrentLaw`` (latched) at the first elements at or after the last one's end, and returns the
result after the last segment. One goal at a time (``BUSY`` otherwise); a bad goal is aborted with
``INVALID_GOAL`` or ``UNCONTROLLABLE`` naming the
field. Elements and commands are polled every ``poll_period_s`` and taken only from the graph's
plant and controller (``edt_ros.trusted_publishers``); every elements message is read with
navigation (its fixes) or a power limit (the supply fit's telemetry).
A managed node (``edt_ros.managed_node``): parameters checked in ``on_configure``; it plans and
publishes only while active (a goal meanwhile is answered ``PLANT_LOST``); its health is on
``/diagnostics``.
"""

import math

from edt_core.guidance.guidance import Guidance
from edt_core.guidance.law.law import Law
from edt_core.guidance.law.supply_estimate import SupplyEstimate
from edt_core.guidance.paper.averaged_matrix import MATRIX_VARIANTS
from edt_core.guidance.request import GuidanceRequestError
from edt_core.guidance.request_checks import free_problem, goal_problem
from edt_core.guidance.target import remaining_change
from edt_core.onboard.flight_software import flight_software
from edt_core.onboard.goal_request import GoalSettings, GoalStart, request_from_goal
from edt_core.physics.constants import DEFAULT_MASS_KG, DEFAULT_TETHER_LENGTH_KM
from edt_core.physics.navigation import Fix
from edt_core.physics.sim_time import NS_PER_S
from edt_ros.cdr_fields import command_step_and_current
from edt_ros.diagnostics import DIAGNOSTICS_PERIOD, ERROR, OK, WARN
from edt_ros.environment_parameters import (
    ENVIRONMENT_PARAMETERS,
    onboard_from_parameters,
)
from edt_ros.managed_node import SUCCESS, LifecycleState, ManagedFrame, ManagedPollingNode, moved
from edt_ros.message_conversions import elements_vector, stamp_ns, state_vector
from edt_ros.ros_common import (
    CURRENT_TOPIC,
    ELEMENTS_TOPIC,
    LATEST_QOS,
    LAW_QOS,
    LAW_TOPIC,
    STEP_QOS,
    TRANSFER_ACTION,
    PolledGroup,
    polled_callback,
    run_node,
    take_all_with_gid,
)
from edt_ros.ros_parameters import ParameterError, ParameterSpec
from edt_ros.trusted_publishers import PublisherPin, publisher_parameter
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.action.server import ServerGoalHandle

from edt_guidance.law_message import law_message
from edt_msgs.action import Transfer
from edt_msgs.msg import CurrentLaw, OrbitalElements, TetherCurrent

RESULT_TIMEOUT_SIM_S = 10**9
"""How long a finished goal's result is kept [s of sim time] (about 32 years)."""

PARAMETERS = [
    ParameterSpec("mass_kg", DEFAULT_MASS_KG, "Total system mass the guidance assumes [kg]", 1.0, 1e6),
    ParameterSpec("tether_length_km", DEFAULT_TETHER_LENGTH_KM, "Tether length the guidance assumes [km]",
                  0.01, 1000.0),
    ParameterSpec("matrix", "corrected", "Averaged matrix A: corrected, paper or exact",
                  choices=MATRIX_VARIANTS),
    ParameterSpec("grid_step_deg", 1.0, "Step of the I_max enumeration grid [deg]", 0.01, 30.0),
    ParameterSpec("feedback_period_steps", 500, "Control steps between feedback messages [-]", 1, 10**9),
    # 50 polls/s: each wake of the executor costs about 1.5 ms of CPU here (its wait set holds the
    # action server's entities), and a segment boundary waits at most one period for the new law
    ParameterSpec("poll_period_s", 0.02, "Wall time between takes of the elements and commands [s]",
                  0.001, 1.0, True),
    ParameterSpec("navigation", False, "The elements are measured by a navigation sensor: every one is "
                  "read, precise goals plan from the estimated mean elements and end with the "
                  "closed-loop terminal phase [-]", read_only=True),
    ParameterSpec("free_elements", "", "Realistic plant, precise goals: target elements left free, "
                  "comma-separated from argp, raan ('' none)", read_only=True),
    ParameterSpec("current_limit_a", 5.0, "The vehicle's current limit: a goal with a larger limit is "
                  "refused (the controller would refuse its laws) [A]", 0.001, 1000.0),
    publisher_parameter("elements_publisher", "plant", ELEMENTS_TOPIC),
    publisher_parameter("command_publisher", "current_controller", CURRENT_TOPIC),
    DIAGNOSTICS_PERIOD,
    *ENVIRONMENT_PARAMETERS,
]


def parse_free_elements(text: str) -> tuple[str, ...]:
    """'argp,raan' -> ('argp', 'raan'); ParameterError naming free_elements if invalid."""
    names = tuple(v.strip() for v in text.split(",") if v.strip())
    problem = free_problem(names)
    if problem is not None:
        raise ParameterError(problem)
    return names


class TransferRun:
    """The state of the goal being flown."""

    def __init__(self, goal_handle: ServerGoalHandle, guidance: Guidance, mode: str, start_ns: int,
                 start_step: int) -> None:
        self.goal_handle = goal_handle
        self.guidance = guidance
        self.mode = mode
        self.start_ns = start_ns
        self.start_step = start_step
        self.next_feedback_step = start_step
        self.supply: SupplyEstimate | None = None
        """The fit of the supply's resistance to its telemetry (under a power limit), the same the
        controller makes: the guidance plans its next segments with it."""
        self.result: Transfer.Result | None = None
        self.max_abs_current_a = 0.0
        self.last_command_step = start_step - 1
        self.finish_deferred_since_ns: int | None = None
        self.last_t_ns = start_ns
        self.scheme = ""


class GuidanceNode(ManagedFrame, ManagedPollingNode):
    """Plans the current law at segment boundaries and serves the ``Transfer`` action."""

    PARAMETERS = PARAMETERS

    def __init__(self, **node_args) -> None:
        super().__init__("guidance", sim_time=True, **node_args)
        self.action = None

    # -- lifecycle -------------------------------------------------------------------------------
    def on_activate(self, state: LifecycleState):
        self.active = True
        return moved(self.status, "active", self.describe())

    def on_deactivate(self, state: LifecycleState):
        self.active = False  # no law is planned or published until activated again
        return moved(self.status, "inactive", "paused: no re-plan")

    def on_cleanup(self, state: LifecycleState):
        self.drop_entities()
        return moved(self.status, "unconfigured", "cleaned up")

    def on_error(self, state: LifecycleState):
        self.active = False
        self.drop_entities()
        moved(self.status, "unconfigured", "error", WARN)
        return SUCCESS

    def drop_entities(self) -> None:
        if self.action is not None:
            self.action.destroy()
            self.action = None
        self.entities.destroy()

    def status_values(self) -> dict[str, object]:
        """The named values of the guidance's status."""
        run = self.run
        if run is None:
            return {"goal": "none"}
        law = run.guidance.law
        t_ns = run.last_t_ns
        values: dict[str, object] = {"goal": "flying" if run.result is None else "ended",
                                     "scheme": run.scheme, "mode": run.mode}
        if law is not None:
            values.update(segment=law.index, segment_count=law.count, trim=law.index >= law.count,
                          time_to_go_s=run.guidance.predicted_remaining_s(t_ns))
        errors = run.guidance.estimated_errors()
        if errors is not None:
            values.update(estimated_error_a_km=float(errors[0]), estimated_error_e=float(errors[1]),
                          **{f"estimated_error_{name}_deg": math.degrees(errors[k])
                             for k, name in ((2, "i"), (3, "raan"), (4, "argp"))})
        return values

    def describe(self) -> str:
        run = self.run
        if run is None or run.guidance.law is None:
            return "idle: no goal"
        law = run.guidance.law
        return f"flying segment {law.index + 1} of {law.count}"

    # -- the flight ------------------------------------------------------------------------------
    def build(self, p: dict) -> None:
        """The guidance of the checked parameters ``p`` (``on_configure``)."""
        self.params = p
        self.status.period_ns = int(round(p["diagnostics_period_s"] * NS_PER_S))
        power_limit_w = onboard_from_parameters(p).vehicle.power_limit_w  # checks the environment
        self.free_elements = parse_free_elements(self.params["free_elements"])
        self.latest: OrbitalElements | None = None
        self.run: TransferRun | None = None
        self.law_pub = self.create_publisher(CurrentLaw, LAW_TOPIC, LAW_QOS)
        polled = PolledGroup()
        self.navigation = bool(self.params["navigation"])
        # measured elements: every fix counts (the estimator's window) and every period's supply
        # telemetry (the supply fit, under a power limit), so every message is read
        self.every_step = self.navigation or math.isfinite(power_limit_w)
        self.elements_sub = self.create_subscription(OrbitalElements, ELEMENTS_TOPIC, polled_callback,
                                                     STEP_QOS if self.every_step else LATEST_QOS,
                                                     callback_group=polled)
        # raw: only step and current_a are read (cdr_fields), every command of every step
        self.current_sub = self.create_subscription(TetherCurrent, CURRENT_TOPIC, polled_callback,
                                                    STEP_QOS, callback_group=polled, raw=True)
        self.elements_pin = PublisherPin(self, ELEMENTS_TOPIC, self.params["elements_publisher"])
        self.command_pin = PublisherPin(self, CURRENT_TOPIC, self.params["command_publisher"])
        self.deferred: OrbitalElements | None = None
        self.results: dict[bytes, Transfer.Result] = {}
        self.create_timer(self.params["poll_period_s"], self.on_poll, clock=self.wall)
        # result_timeout runs on the node's (sim) clock: rclpy's default (10 s here) is one control
        # step, and a result could be forgotten before the client asks for it
        self.action = ActionServer(self, Transfer, TRANSFER_ACTION, execute_callback=self.execute,
                                   goal_callback=lambda _goal: GoalResponse.ACCEPT,
                                   handle_accepted_callback=self.on_accepted,
                                   cancel_callback=lambda _goal: CancelResponse.ACCEPT,
                                   result_timeout=RESULT_TIMEOUT_SIM_S)

    # -- laws ------------------------------------------------------------------------------------
    def publish_law(self, law: Law | None, run: TransferRun | None, stamp_ns_: int) -> None:
        """Publish ``law`` (None: the inactive law), stamped with the sim time of the elements it
        answers (``stamp_ns_``), not with the node clock: /clock may lag the elements by
        ``clock_period_s`` of the plant."""
        if law is None or run is None:
            self.law_pub.publish(law_message(None, stamp_ns=stamp_ns_))
            return
        self.law_pub.publish(law_message(law, run.guidance.target.elements, run.mode, stamp_ns_))

    # -- the flight ------------------------------------------------------------------------------
    def on_poll(self) -> None:
        if not self.active:
            return
        for data in self.command_pin.filter(take_all_with_gid(self.current_sub)):
            self.on_current(*command_step_and_current(data))
        latest = self.elements_pin.filter(take_all_with_gid(self.elements_sub))
        messages = (latest if self.every_step else latest[-1:]) or (
            [self.deferred] if self.deferred is not None else [])
        self.deferred = None
        for msg in messages:
            self.on_elements(msg)

    def on_current(self, step: int, current_a: float) -> None:
        """A command of the plant (its step and current), for the result's largest |I|."""
        run = self.run
        if run is None or step < run.start_step or not math.isfinite(current_a):
            return
        run.max_abs_current_a = max(run.max_abs_current_a, abs(current_a))
        run.last_command_step = max(run.last_command_step, step)

    def commands_missing(self, run: TransferRun, msg: OrbitalElements) -> bool:
        """True while the command of the step before ``msg`` has not reached the guidance (the
        loop waits for the final inactive law meanwhile), for at most 1 s of wall time."""
        if run.last_command_step >= msg.step - 1:
            return False
        now_ns = self.wall.now().nanoseconds
        if run.finish_deferred_since_ns is None:
            run.finish_deferred_since_ns = now_ns
        return now_ns - run.finish_deferred_since_ns < NS_PER_S

    def on_elements(self, msg: OrbitalElements) -> None:
        el = elements_vector(msg)
        if not all(math.isfinite(v) for v in el):
            self.get_logger().error(f"elements of step {msg.step} with a non-finite field ignored",
                                    throttle_duration_sec=1.0)
            return
        self.latest = msg
        run = self.run
        if run is None or run.result is not None:
            return
        t_ns = stamp_ns(msg.header.stamp)
        run.last_t_ns = t_ns
        self.status.tick(t_ns)
        if run.goal_handle.is_cancel_requested:
            self.finish(run, Transfer.Result.CANCELED, "canceled", msg)
            return
        state = state_vector(msg)
        fix = Fix(t_ns / NS_PER_S, state) if msg.fix else None
        if run.supply is not None:
            run.supply.take(msg.step, t_ns / NS_PER_S, state, msg.current_a, msg.supply_power_w)
            run.guidance.use_supply(*run.supply.fitted())
        try:
            law = run.guidance.update(t_ns, state, el, fix)
        except GuidanceRequestError as err:
            self.finish(run, Transfer.Result.UNCONTROLLABLE, f"re-plan failed: {err}", msg)
            return
        if run.guidance.finished:
            if self.commands_missing(run, msg):
                self.deferred = msg  # finish at the next poll (the schedule update is idempotent)
                return
            missed = run.guidance.miss()
            if missed:
                self.finish(run, Transfer.Result.MISSED, f"missed: {missed}", msg)
            else:
                self.finish(run, Transfer.Result.SUCCESS, "transfer complete", msg)
            return
        if law is not None:
            self.publish_law(law, run, t_ns)
            self.status.set(OK, self.describe())
        if law is not None or msg.step >= run.next_feedback_step:
            self.send_feedback(run, msg, t_ns)

    def send_feedback(self, run: TransferRun, msg: OrbitalElements, t_ns: int) -> None:
        run.next_feedback_step = msg.step + self.get_parameter("feedback_period_steps").value
        law = run.guidance.law
        fb = Transfer.Feedback()
        fb.segment_index = law.index
        fb.segment_count = law.count
        rem = remaining_change(elements_vector(msg), run.guidance.target)
        (fb.remaining_a_km, fb.remaining_e, fb.remaining_argp_rad, fb.remaining_inclination_rad,
         fb.remaining_raan_rad) = (float(v) for v in rem)
        fb.elapsed_s = (t_ns - run.start_ns) / NS_PER_S
        fb.predicted_total_s = fb.elapsed_s + run.guidance.predicted_remaining_s(t_ns)
        run.goal_handle.publish_feedback(fb)

    def finish(self, run: TransferRun, code: int, message: str, msg: OrbitalElements | None) -> None:
        self.publish_law(None, None, stamp_ns(msg.header.stamp) if msg is not None else 0)
        result = Transfer.Result(error_code=code, message=message)
        if msg is not None:
            result.final_elements = msg
            t_ns = stamp_ns(msg.header.stamp)
            belief = run.guidance.believed(t_ns, state_vector(msg), elements_vector(msg))
            result.error_kind = belief.error_kind
            (result.error_a_km, result.error_e, result.error_inclination_rad, result.error_raan_rad,
             result.error_argp_rad) = (float(v) for v in belief.errors)
            result.flight_time_s = (t_ns - run.start_ns) / NS_PER_S
        result.max_abs_current_a = run.max_abs_current_a
        run.result = result
        level = {Transfer.Result.SUCCESS: OK, Transfer.Result.UNCONTROLLABLE: ERROR}.get(code, WARN)
        self.status.set(level, f"goal ended: {message}")  # with the ended goal's values
        self.run = None
        self.conclude(run.goal_handle, result)

    # -- the action ------------------------------------------------------------------------------
    # The goal is flown between its acceptance (on_accepted) and its end (finish); only then is it
    # executed (conclude), and ``execute`` returns the result at once. A coroutine that waited for
    # the flight to end would be resumed on every spin of the executor: a busy loop under the
    # events executor, one extra callback per wake-up under the others.
    def on_accepted(self, goal_handle: ServerGoalHandle) -> None:
        result = self.start(goal_handle)
        if result is not None:
            self.conclude(goal_handle, result)

    def conclude(self, goal_handle: ServerGoalHandle, result: Transfer.Result) -> None:
        """Execute a goal whose flight has ended (or never began) with ``result``."""
        self.results[bytes(goal_handle.goal_id.uuid)] = result
        goal_handle.execute()

    def execute(self, goal_handle: ServerGoalHandle) -> Transfer.Result:
        result = self.results.pop(bytes(goal_handle.goal_id.uuid))
        if result.error_code == Transfer.Result.SUCCESS:
            goal_handle.succeed()
        elif result.error_code == Transfer.Result.CANCELED:
            goal_handle.canceled()
        else:
            goal_handle.abort()
        return result

    def start(self, goal_handle: ServerGoalHandle) -> Transfer.Result | None:
        """Plan the first segment of an accepted goal and start flying it; the result of a goal
        that cannot be flown, or None."""
        goal: Transfer.Goal = goal_handle.request
        code, message = self.check_goal(goal)
        if code != Transfer.Result.SUCCESS:
            self.get_logger().warning(f"goal aborted: {message}")
            return Transfer.Result(error_code=code, message=message)
        latest = self.latest
        el = elements_vector(latest)
        t_ns = stamp_ns(latest.header.stamp)
        start = GoalStart(t_ns, state_vector(latest), el, latest.control_period_s)
        onboard = onboard_from_parameters(self.live_parameters(), goal.current_limit_a)
        request = request_from_goal(goal, start, self.goal_settings(), onboard.environment, onboard.model)
        if isinstance(request, str):
            return Transfer.Result(error_code=Transfer.Result.INVALID_GOAL, message=request)
        guidance = flight_software(onboard, request, latest.control_period_s, float(el[0])).guidance
        try:  # the start's fix too: the estimator's window may reach back to it
            law = guidance.update(t_ns, start.state, el,
                                  Fix(t_ns / NS_PER_S, start.state) if latest.fix else None)
        except GuidanceRequestError as err:
            return Transfer.Result(error_code=Transfer.Result.UNCONTROLLABLE, message=str(err))
        run = TransferRun(goal_handle, guidance, request.options.mode, t_ns, latest.step)
        if math.isfinite(onboard.vehicle.power_limit_w):
            run.supply = SupplyEstimate(onboard.model)
            run.supply.take(latest.step, t_ns / NS_PER_S, state_vector(latest), latest.current_a,
                            latest.supply_power_w)
        run.last_t_ns = t_ns
        run.scheme = type(guidance).__name__
        self.run = run
        self.publish_law(law, run, t_ns)
        self.status.set(OK, self.describe())
        self.send_feedback(run, latest, t_ns)
        return None

    def live_parameters(self) -> dict:
        """The parameters a goal is flown with, as they are when it arrives."""
        return {**self.params, **{name: self.get_parameter(name).value
                                  for name in ("mass_kg", "tether_length_km", "current_limit_a")}}

    def goal_settings(self) -> GoalSettings:
        return GoalSettings(self.get_parameter("current_limit_a").value, self.get_parameter("matrix").value,
                            math.radians(self.get_parameter("grid_step_deg").value), self.navigation,
                            self.free_elements)

    def check_goal(self, goal: Transfer.Goal) -> tuple[int, str]:
        """The answer to a goal before its elements are read: every rule of ``goal_problem``, the
        node's state (active, one goal at a time, elements received)."""
        if not self.active:  # not up yet, or paused: takes no elements; clients ask again
            return Transfer.Result.PLANT_LOST, "inactive: the guidance takes no elements until activated"
        if self.run is not None:
            return Transfer.Result.BUSY, "busy: another transfer is being flown (one goal at a time)"
        problem = goal_problem(goal, self.get_parameter("current_limit_a").value)
        if problem is not None:
            return Transfer.Result.INVALID_GOAL, problem
        if self.latest is None:
            return Transfer.Result.PLANT_LOST, "no elements received from the plant yet"
        return Transfer.Result.SUCCESS, ""


def main() -> None:
    raise SystemExit(run_node(GuidanceNode))


