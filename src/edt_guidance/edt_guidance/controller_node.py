"""The current-controller node: I(nu, omega) of Eq. 11 each control step, within the current limit.

For each elements message (step k at sim time t_k) it answers one ``TetherCurrent``:
- with an active law and t_k before the law's segment end: Eq. 11 at the predicted middle of the
  control period, clipped to the law's current limit (``sampled_current_a``);
- at or after the segment end: it waits for the law of the next segment (the guidance plans it
  from the same elements); if none comes within ``law_timeout_s`` of wall time (guidance lost), it
  commands 0 A (``law_active`` false) until a new law arrives;
- with no law or an inactive one (no transfer), it does not answer: the plant idles at 0 A.
Messages with a non-finite field are ignored (logged at most once per second).
"""

import math

import numpy as np
from edt_sim.ros_common import CURRENT_TOPIC, ELEMENTS_TOPIC, LAW_QOS, LAW_TOPIC, STEP_QOS, run_node
from edt_sim.ros_parameters import ParameterSpec, declare_parameters
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter

from edt_guidance.core.current_law import sampled_current_a
from edt_msgs.msg import CurrentLaw, OrbitalElements, TetherCurrent

NS_PER_S = 1_000_000_000

PARAMETERS = [
    ParameterSpec("law_timeout_s", 2.0,
                  "Wall time to wait for the next segment's law before commanding 0 A [s]", 0.01, 3600.0),
]


def stamp_ns(stamp) -> int:
    return stamp.sec * NS_PER_S + stamp.nanosec


def elements_vector(msg: OrbitalElements) -> np.ndarray:
    return np.array([msg.a_km, msg.e, msg.inclination_rad, msg.raan_rad, msg.argp_rad,
                     msg.true_anomaly_rad])


class ControllerNode(Node):
    """Evaluates the current law against the current limit and commands the plant."""

    def __init__(self) -> None:
        super().__init__("current_controller",
                         parameter_overrides=[Parameter("use_sim_time", value=True)])
        declare_parameters(self, PARAMETERS)
        self.law: CurrentLaw | None = None
        self.law_start_ns = 0
        self.law_end_ns = 0
        self.pending: OrbitalElements | None = None
        self.pending_since_ns = 0
        self.law_lost = False
        self.wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.current_pub = self.create_publisher(TetherCurrent, CURRENT_TOPIC, STEP_QOS)
        self.create_subscription(OrbitalElements, ELEMENTS_TOPIC, self.on_elements, STEP_QOS)
        self.create_subscription(CurrentLaw, LAW_TOPIC, self.on_law, LAW_QOS)
        self.create_timer(0.05, self.on_watchdog, clock=self.wall)

    def on_law(self, msg: CurrentLaw) -> None:
        if not all(math.isfinite(v) for v in (*msg.x_a, msg.segment_duration_s, msg.current_limit_a)):
            self.get_logger().error("current law with a non-finite field ignored",
                                    throttle_duration_sec=1.0)
            return
        self.law = msg
        self.law_start_ns = stamp_ns(msg.segment_start)
        self.law_end_ns = self.law_start_ns + int(round(msg.segment_duration_s * NS_PER_S))
        self.law_lost = False
        if self.pending is not None:
            self.answer(self.pending)

    def on_elements(self, msg: OrbitalElements) -> None:
        values = (*elements_vector(msg), msg.control_period_s)
        if not all(math.isfinite(v) for v in values):
            self.get_logger().error(f"elements of step {msg.step} with a non-finite field ignored",
                                    throttle_duration_sec=1.0)
            return
        self.pending = msg
        self.pending_since_ns = self.wall.now().nanoseconds
        self.answer(msg)

    def answer(self, msg: OrbitalElements) -> None:
        """Command the step of ``msg`` if the law in hand covers it; otherwise keep it pending."""
        law = self.law
        if law is None or not law.active:
            return
        t_ns = stamp_ns(msg.header.stamp)
        out = TetherCurrent()
        out.header.stamp = msg.header.stamp
        out.step = msg.step
        out.segment_index = law.segment_index
        if self.law_start_ns <= t_ns < self.law_end_ns:
            current, unclipped = sampled_current_a(np.asarray(law.x_a), elements_vector(msg),
                                                   msg.control_period_s, law.current_limit_a)
            out.current_a = current
            out.unclipped_current_a = unclipped
            out.saturated = current != unclipped
            out.law_active = True
        elif not self.law_lost:
            return  # wait for the next segment's law
        self.pending = None
        self.current_pub.publish(out)

    def on_watchdog(self) -> None:
        if self.pending is None or self.law is None or not self.law.active or self.law_lost:
            return
        waited_s = (self.wall.now().nanoseconds - self.pending_since_ns) / NS_PER_S
        if waited_s > self.get_parameter("law_timeout_s").value:
            self.law_lost = True
            self.get_logger().error(f"no law for step {self.pending.step} after {waited_s:.1f} s "
                                    f"(segment {self.law.segment_index} ended): commanding 0 A")
            self.answer(self.pending)


def main() -> None:
    raise SystemExit(run_node(ControllerNode))
