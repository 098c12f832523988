"""The current-controller node: one ``TetherCurrent`` per elements message, from the law in hand.

Each step it asks the core's ``law.current_controller.CurrentController`` for the command of the
law in hand within both limits (its V_emf, power and bound published with it); past a segment's end
it waits for the next law, and after ``law_timeout_s`` of wall time without one it commands 0 A
(``law.law_watchdog.LawWatchdog``). Laws come only from the graph's guidance and elements only from
its plant (``edt_ros.trusted_publishers``); a law the controller refuses is logged and not flown.
With a libration envelope (``envelope_pitch_limit_rad`` > 0) it answers a step once it holds both
its elements and its measured libration (``libration``, in either order) and shapes the law's
command with the core's ``law.libration_shaping.LibrationShaper`` (docs/libration.md).
A managed node (``edt_ros.managed_node``): it answers steps only while active; ``on_error`` leaves
the tether at 0 A; its health is on ``/diagnostics``.
"""

import math
import time

import numpy as np
from edt_core.guidance.law.current_controller import Command
from edt_core.guidance.law.law_watchdog import COAST, LOSE, LawWatchdog
from edt_core.onboard.flight_software import flight_software
from edt_core.physics.constants import DEFAULT_MASS_KG
from edt_core.physics.sim_time import NS_PER_S
from edt_core.physics.tether_circuit import BOUND_NAMES
from edt_ros.cdr_fields import CurrentWriter, StepElements, step_elements
from edt_ros.diagnostics import DIAGNOSTICS_PERIOD, ERROR, OK, WARN
from edt_ros.environment_parameters import ENVIRONMENT_PARAMETERS, onboard_from_parameters
from edt_ros.libration_parameters import CONTROLLER_LIBRATION_PARAMETERS, shaper_from_parameters
from edt_ros.managed_node import SUCCESS, LifecycleState, ManagedFrame, moved
from edt_ros.ros_common import (
    CURRENT_TOPIC,
    ELEMENTS_TOPIC,
    LAW_QOS,
    LAW_TOPIC,
    LIBRATION_TOPIC,
    STEP_QOS,
    run_node,
)
from edt_ros.ros_parameters import ParameterSpec
from edt_ros.trusted_publishers import publisher_parameter, trusted_subscription
from rclpy.lifecycle import LifecycleNode

from edt_guidance.law_message import law_of_message
from edt_msgs.msg import CurrentLaw, LibrationState, OrbitalElements, TetherCurrent

PARAMETERS = [
    ParameterSpec("law_timeout_s", 30.0,
                  "Wall time to wait for the next segment's law before commanding 0 A [s]", 0.01, 3600.0),
    ParameterSpec("tether_length_km", 15.0, "Tether length, for the motional EMF [km]", 0.01, 1000.0,
                  True),
    ParameterSpec("mass_kg", DEFAULT_MASS_KG, "System mass, for the costate law's element rates [kg]",
                  1.0, 1e6, True),
    ParameterSpec("expected_subscribers", 1,
                  "Readers of the commands to wait for before answering (plant; + guidance, recorder) [-]",
                  0, 100, True),
    ParameterSpec("current_limit_a", 5.0, "The vehicle's current limit: a law with a larger limit is "
                  "refused [A]", 0.001, 1000.0, True),
    publisher_parameter("law_publisher", "guidance", LAW_TOPIC),
    publisher_parameter("elements_publisher", "plant", ELEMENTS_TOPIC),
    DIAGNOSTICS_PERIOD,
    *ENVIRONMENT_PARAMETERS,
    *CONTROLLER_LIBRATION_PARAMETERS,
]
RECENT_S = 2.0
"""The status stays WARN this long (wall time) after a refused law or an ignored input [s]."""


class ControllerNode(ManagedFrame, LifecycleNode):
    """Evaluates the current law against the current limit and commands the plant."""

    PARAMETERS = PARAMETERS

    def __init__(self, **node_args) -> None:
        super().__init__("current_controller", sim_time=True, **node_args)

    # -- lifecycle -------------------------------------------------------------------------------
    def on_activate(self, state: LifecycleState):
        self.active = True
        self.law_watchdog.restart(time.monotonic())
        if self.pending is not None:
            self.answer(self.pending)
        return moved(self.status, "active", "active")

    def on_deactivate(self, state: LifecycleState):
        self.active = False  # no step is answered: the plant holds its step at 0 A
        return moved(self.status, "inactive", "paused: no command (the plant holds 0 A)")

    def on_cleanup(self, state: LifecycleState):
        self.entities.destroy()
        return moved(self.status, "unconfigured", "cleaned up")

    def on_error(self, state: LifecycleState):
        self.active = False  # nothing more is commanded: the plant holds 0 A
        self.entities.destroy()
        moved(self.status, "unconfigured", "error: no command (0 A)", WARN)
        return SUCCESS

    # -- the flight ------------------------------------------------------------------------------
    def build(self, p: dict) -> None:
        """The controller of the checked parameters ``p`` (``on_configure``)."""
        self.status.period_ns = int(round(p["diagnostics_period_s"] * 1e9))
        self.stale_inputs = 0
        self.recent: tuple[str, float] | None = None
        self.last_command: Command | None = None
        self.last_command_step = -1
        self.delivered: tuple[int, float, float] | None = None
        """(step, commanded, delivered current [A]) of the last step the plant reported flown: the
        first elements of the next step (a re-publish carries the 0 A the plant holds)."""
        self.law_watchdog = LawWatchdog()
        self.controller = flight_software(onboard_from_parameters(p)).controller
        self.controller.warm_up()  # the compiled laws loaded before the flight, not on its first step
        self.pending: StepElements | None = None
        """The step waiting for its command, read once from the elements' CDR bytes."""
        self.expected_subscribers = p["expected_subscribers"]
        self.readers_ready = False
        self.writer = CurrentWriter()  # CDR bytes: no message object per step
        self.current_pub = self.create_publisher(TetherCurrent, CURRENT_TOPIC, STEP_QOS)
        _, self.elements_pin = trusted_subscription(self, OrbitalElements, ELEMENTS_TOPIC, STEP_QOS,
                                                    p["elements_publisher"], self.on_elements_cdr, raw=True)
        _, self.law_pin = trusted_subscription(self, CurrentLaw, LAW_TOPIC, LAW_QOS, p["law_publisher"],
                                               self.on_law)
        self.shaper = shaper_from_parameters(p, self.controller.model)
        """With an envelope: each command shaped to the measured libration of its step."""
        self.attitudes: dict[int, np.ndarray] = {}
        self.last_attitude: np.ndarray | None = None
        """The measured libration of the last shaped step (pitch, roll [rad], their rates)."""
        if self.shaper is not None:  # the plant publishes the libration beside the elements
            self.libration_sub, self.libration_pin = trusted_subscription(
                self, LibrationState, LIBRATION_TOPIC, STEP_QOS, p["elements_publisher"], self.on_libration)
        self.create_timer(0.05, self.on_watchdog, clock=self.wall)

    def on_libration(self, msg: LibrationState) -> None:
        """A step's measured libration: kept until its step is answered (it may come after the
        step's elements)."""
        self.attitudes[int(msg.step)] = np.array([msg.pitch_rad, msg.roll_rad, msg.pitch_rate_rad_s,
                                                  msg.roll_rate_rad_s])
        if self.pending is not None and self.pending.step == msg.step:
            self.answer(self.pending)

    @property
    def refused_laws(self) -> int:
        return self.controller.refused_laws

    def on_law(self, msg: CurrentLaw) -> None:
        problem = self.controller.take(law_of_message(msg))
        if problem is not None:
            # throttled: a rogue or broken publisher must not flood the log (each refusal is counted)
            self.get_logger().error(f"law of segment {msg.segment_index} refused: {problem}",
                                    throttle_duration_sec=1.0)
            self.recent = (f"law of segment {msg.segment_index} refused: {problem}", time.monotonic())
            self.assess()
            return
        if self.pending is not None:
            self.answer(self.pending)

    def on_elements_cdr(self, data: bytes) -> None:
        """A step's elements as CDR bytes: the fields read without building the message (about
        20 us a step less than rclpy's deserialisation, ``edt_ros.cdr_fields``)."""
        self.on_elements(step_elements(data))

    def on_elements(self, msg: StepElements) -> None:
        if not msg.finite:
            self.get_logger().error(f"elements of step {msg.step} with a non-finite field ignored",
                                    throttle_duration_sec=1.0)
            self.stale_inputs += 1
            self.recent = (f"elements of step {msg.step} with a non-finite field ignored", time.monotonic())
            self.assess()
            return
        if (self.last_command is not None and msg.step == self.last_command_step + 1
                and (self.delivered is None or self.delivered[0] != self.last_command_step)):
            self.delivered = (self.last_command_step, self.last_command.current_a, msg.current_a)
        self.status.tick(msg.t_ns)
        self.controller.telemetry(msg.step, msg.t_ns, msg.state, msg.current_a, msg.supply_power_w)
        self.pending = msg
        self.law_watchdog.restart(time.monotonic())
        self.answer(msg)

    def answer(self, msg: StepElements, coast: bool = False) -> None:
        """Command the step of ``msg`` if the law in hand covers it, or 0 A if the law is lost and
        ``coast`` (the watchdog's paced call); otherwise keep it pending."""
        if not self.active or self.controller.law is None or not self.readers_matched():
            return
        attitude = None if self.shaper is None else self.attitudes.get(msg.step)
        if self.shaper is not None and attitude is None:
            return  # the step's libration has not come yet: on_libration answers
        command = self.controller.answer(msg.t_ns, msg.state, msg.elements, msg.control_period_s, coast)
        if command is None:
            return  # wait for the next segment's law (guidance lost: for the watchdog's tick)
        if attitude is not None:  # the envelope's shaping of the law's command
            command = command._replace(current_a=self.shaper.shape(
                command.current_a, msg.state, attitude, msg.t_ns / NS_PER_S, msg.control_period_s))
            self.last_attitude = attitude
            for step in [s for s in self.attitudes if s <= msg.step]:
                del self.attitudes[step]
        out = self.pack(msg, command)
        self.pending = None
        self.last_command, self.last_command_step = command, msg.step
        try:
            self.current_pub.publish(out)
        except RuntimeError as err:  # rclpy's RCLError: a dead reader filled the keep-all history
            # the plant asks again (re-publishes the step) after its command timeout
            self.get_logger().error(f"step {msg.step}: command not published ({err})",
                                    throttle_duration_sec=1.0)

    def pack(self, msg: StepElements, command: Command) -> bytes:
        """The ``TetherCurrent`` of ``command`` for the step of ``msg``, as CDR bytes: a coast (law
        lost) is all zero but its stamp, step, segment and bound."""
        law_index = self.controller.law.index
        bound = BOUND_NAMES[command.bound]
        if not command.law_active:
            return self.writer.pack(msg.t_ns, msg.step, 0.0, 0.0, False, False, law_index, 0.0, 0.0, 0.0,
                                    0.0, bound)
        power_limit_w = self.controller.power_limit_w
        return self.writer.pack(
            msg.t_ns, msg.step, command.current_a, command.unclipped_current_a,
            command.saturated, True, law_index, command.emf_v,
            command.current_a * self.controller.resistance_ohm - command.emf_v, command.power_w,
            0.0 if power_limit_w == float("inf") else power_limit_w, bound)

    def readers_matched(self) -> bool:
        """Whether the expected readers matched once since the start (later a dead reader must not
        stop the flight: a killed guidance leaves the controller flying its last law)."""
        if not self.readers_ready:
            self.readers_ready = self.current_pub.get_subscription_count() >= self.expected_subscribers
        return self.readers_ready

    def status_values(self) -> dict[str, object]:
        """The named values of the controller's status: the last command, and of the last step the
        plant reported flown the current commanded, the current delivered (the truth's supply) and
        the shortfall |commanded| - |delivered|."""
        law, command = self.controller.law, self.last_command
        step, commanded_a, delivered_a = (-1, 0.0, 0.0) if self.delivered is None else self.delivered
        return {"law_segment": "none" if law is None else law.index, "law_lost": self.controller.law_lost,
                "stale_inputs": self.stale_inputs, "refused_laws": self.controller.refused_laws,
                "current_a": 0.0 if command is None else command.current_a,
                "power_w": 0.0 if command is None else command.power_w,
                "bound": "none" if command is None else BOUND_NAMES[command.bound],
                "delivered_step": step, "commanded_current_a": commanded_a,
                "delivered_current_a": delivered_a,
                "current_shortfall_a": abs(commanded_a) - abs(delivered_a)} | self.envelope_values()

    def envelope_values(self) -> dict[str, object]:
        """With a libration envelope: the last shaped step's measured pitch and roll, the limits and
        the share of the law's current withheld so far."""
        shaper = self.shaper
        if shaper is None:
            return {}
        pitch, roll = (0.0, 0.0) if self.last_attitude is None else self.last_attitude[:2]
        return {"pitch_deg": math.degrees(pitch), "roll_deg": math.degrees(roll),
                "pitch_limit_deg": math.degrees(shaper.pitch_limit_rad),
                "roll_limit_deg": math.degrees(shaper.roll_limit_rad),
                "withheld_share": shaper.withheld_share}

    def assess(self) -> None:
        """The level and the reason of the controller's status, from its state."""
        controller = self.controller
        if controller.law_lost:
            self.status.set(ERROR, "law lost: no law for the pending step; commanding 0 A")
        elif self.recent is not None and time.monotonic() - self.recent[1] < RECENT_S:
            self.status.set(WARN, self.recent[0])
        elif self.outside_envelope():
            self.status.set(WARN, "libration outside the envelope: the current is withheld")
        elif controller.law is None:
            self.status.set(OK, "no law: idle")
        else:
            self.status.set(OK, f"flying the law of segment {controller.law.index}")

    def outside_envelope(self) -> bool:
        """The last shaped step's measured libration beyond a limit of the envelope."""
        shaper, attitude = self.shaper, self.last_attitude
        return (shaper is not None and attitude is not None
                and (abs(attitude[0]) > shaper.pitch_limit_rad or abs(attitude[1]) > shaper.roll_limit_rad))

    def on_watchdog(self) -> None:
        if not self.active:
            return
        self.assess()
        controller = self.controller
        if self.pending is None or controller.law is None:
            return
        now_s = time.monotonic()
        if not self.readers_matched():
            self.law_watchdog.restart(now_s)  # not the guidance's delay
            return
        if not controller.law_lost:
            self.answer(self.pending)  # a step held until the readers matched
            if self.pending is None:
                return
        action = self.law_watchdog.tick(now_s, self.get_parameter("law_timeout_s").value,
                                        controller.law_lost)
        if action == LOSE:
            controller.lose_law()
            self.get_logger().error(f"no law for step {self.pending.step} after "
                                    f"{self.law_watchdog.waited_s(now_s):.1f} s "
                                    f"(segment {controller.law.index} ended): commanding 0 A")
            self.assess()
        if action in (LOSE, COAST):
            self.answer(self.pending, coast=True)  # 0 A, one step per tick


def main() -> None:
    raise SystemExit(run_node(ControllerNode))
