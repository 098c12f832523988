"""The current-controller node: I(nu, omega) of Eq. 11 each control step, within the current limit.

For each elements message (step k at sim time t_k) it answers one ``TetherCurrent``:
- with an active law and t_k before the law's segment end: Eq. 11 at the predicted middle of the
  control period, times the law's overdrive and clipped to its current limit (``sampled_current_a``);
  for a costate law (``law_kind`` costate) the costate law at the step's state on the onboard field
  model (``costate_law.costate_current_a``: clip(K s) or the band's end by the sign of s, K the
  law's overdrive), its ``limit_bound`` the band's end it sits on (``costate_law.band_bound``);
- at or after the segment end: it waits for the law of the next segment (the guidance plans it
  from the same elements); if none comes within ``law_timeout_s`` of wall time (guidance lost), it
  commands 0 A (``law_active`` false) until a new law arrives, one step per watchdog tick (about
  20 steps per second of wall time, so that sim time does not race ahead of a restarted guidance,
  whose first law starts at the elements it planned from);
- with no law or an inactive one (no transfer), it does not answer: the plant idles at 0 A;
- until ``expected_subscribers`` readers of its commands have matched once (a controller that
  just started, before the recorder's reader matched its writer), it holds the answer, so that
  the bag gets every command; that wait does not count against ``law_timeout_s``.
Every commanded current is then clipped into the interval feasible under both |I| <= I_limit and
the peak supply power P = I (I R - V_emf) <= P_max (``tether_circuit.clip_current``; parameters
``power_limit_w``, ``tether_resistance_ohm`` and the ``env_*`` field model), with V_emf from the
state of the step; V_emf, P and the limit that bound are published in the ``TetherCurrent``.
Messages with a non-finite field are ignored (logged at most once per second).

Laws are accepted only from the graph's guidance and elements only from its plant (node names
``law_publisher`` and ``elements_publisher`` in the controller's namespace, pinned to their writer
GIDs: ``edt_sim.trusted_publishers``). An active law is flown only if ``core.law_check`` passes
it: finite, its limit at most the vehicle's ``current_limit_a``, physical (each refusal is logged).
"""

import math
import time

import numpy as np
from edt_ros.ros_common import CURRENT_TOPIC, ELEMENTS_TOPIC, LAW_QOS, LAW_TOPIC, STEP_QOS, run_node
from edt_ros.ros_parameters import ParameterSpec, declare_parameters
from edt_ros.trusted_publishers import publisher_parameter, trusted_subscription
from edt_sim.core.constants import DEFAULT_MASS_KG
from edt_sim.core.environment import emf_and_field
from edt_sim.core.sim_time import NS_PER_S
from edt_sim.core.tether_circuit import BOUND_CURRENT, BOUND_NAMES, BOUND_NONE, clip_current, supply_power_w
from edt_sim.environment_parameters import (
    ENVIRONMENT_PARAMETERS,
    circuit_from_parameters,
    emf_model,
    environment_from_parameters,
)
from edt_sim.message_conversions import elements_vector, stamp_ns
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter

from edt_guidance.core.costate_law import band_bound, costate_current_a
from edt_guidance.core.current_law import sampled_current_a
from edt_guidance.core.j2_targeting import PlantModel, sampled_mean_perigee_law_a
from edt_guidance.core.law_check import law_problem
from edt_msgs.msg import CurrentLaw, OrbitalElements, TetherCurrent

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
    *ENVIRONMENT_PARAMETERS,
]


class ControllerNode(Node):
    """Evaluates the current law against the current limit and commands the plant."""

    def __init__(self) -> None:
        super().__init__("current_controller",
                         parameter_overrides=[Parameter("use_sim_time", value=True)])
        p = declare_parameters(self, PARAMETERS)
        self.resistance_ohm, self.power_limit_w = circuit_from_parameters(p, p["tether_length_km"])
        environment = environment_from_parameters(p)
        self.emf_params, self.emf_env = emf_model(environment, p["tether_length_km"])
        # the onboard model of the costate law (the guidance's PlantModel of the same parameters)
        self.model = PlantModel.build(environment, p["mass_kg"], p["tether_length_km"],
                                      p["current_limit_a"], self.resistance_ohm, self.power_limit_w)
        self.law: CurrentLaw | None = None
        self.costates = np.zeros(5)
        """The costates of the law in hand, as an array (costate laws)."""
        self.law_start_ns = 0
        self.law_end_ns = 0
        self.pending: OrbitalElements | None = None
        self.pending_since_ns = 0
        self.law_lost = False
        self.expected_subscribers = p["expected_subscribers"]
        self.vehicle_limit_a = p["current_limit_a"]
        self.refused_laws = 0
        self.readers_ready = False
        self.wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.command_msg = TetherCurrent()
        self.current_pub = self.create_publisher(TetherCurrent, CURRENT_TOPIC, STEP_QOS)
        _, self.elements_pin = trusted_subscription(self, OrbitalElements, ELEMENTS_TOPIC, STEP_QOS,
                                                    p["elements_publisher"], self.on_elements)
        _, self.law_pin = trusted_subscription(self, CurrentLaw, LAW_TOPIC, LAW_QOS, p["law_publisher"],
                                               self.on_law)
        self.create_timer(0.05, self.on_watchdog, clock=self.wall)

    def on_law(self, msg: CurrentLaw) -> None:
        if not all(math.isfinite(v) for v in (*msg.x_a, *msg.costates, msg.segment_duration_s,
                                                msg.current_limit_a)):
            self.get_logger().error("current law with a non-finite field ignored",
                                    throttle_duration_sec=1.0)
            return
        problem = law_problem(msg.x_a, msg.current_limit_a, msg.segment_duration_s, msg.overdrive,
                              self.vehicle_limit_a) if msg.active else None
        if problem is not None:
            self.refused_laws += 1
            self.get_logger().error(f"law of segment {msg.segment_index} refused: {problem}")
            return
        if msg.active and msg.law_kind == "costate" and len(msg.costates) != 5:
            self.refused_laws += 1
            self.get_logger().error(f"law of segment {msg.segment_index} refused: costates: must have "
                                    f"5 rows, got {len(msg.costates)}")
            return
        self.law = msg
        self.costates = np.asarray(msg.costates, dtype=float)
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
        self.pending_since_ns = time.monotonic_ns()  # self.wall's clock (CLOCK_MONOTONIC), no Time built
        self.answer(msg)

    def answer(self, msg: OrbitalElements, coast: bool = False) -> None:
        """Command the step of ``msg`` if the law in hand covers it, or 0 A if the law is lost and
        ``coast`` (the watchdog's paced call); otherwise keep it pending."""
        law = self.law
        if law is None or not law.active or not self.readers_matched():
            return
        t_ns = stamp_ns(msg.header.stamp)
        covered = self.law_start_ns <= t_ns < self.law_end_ns
        if not (covered or (self.law_lost and coast)):
            return  # wait for the next segment's law (guidance lost: for the watchdog's tick)
        # a covered step sets every field: its message is refilled; a coast is all zeros but these
        out = self.command_msg if covered else TetherCurrent()
        out.header.stamp = msg.header.stamp
        out.step = msg.step
        out.segment_index = law.segment_index
        out.limit_bound = BOUND_NAMES[BOUND_NONE]
        if covered and law.law_kind == "costate":
            self.answer_costate(msg, law, t_ns, out)
        elif covered:
            if law.mean_perigee:  # the environment-aware guidance's law (realistic plant)
                current, unclipped = sampled_mean_perigee_law_a(
                    np.asarray(law.x_a), elements_vector(msg), t_ns / NS_PER_S, msg.control_period_s,
                    law.current_limit_a, law.argp_ref_rad, law.argp_rate_rad_s,
                    self.law_start_ns / NS_PER_S)
            else:
                current, unclipped = sampled_current_a(np.asarray(law.x_a), elements_vector(msg),
                                                       msg.control_period_s, law.current_limit_a,
                                                       law.overdrive or 1.0)
            current, bound = self.clip_to_limits(msg, current, law.current_limit_a, out)
            if bound == BOUND_NONE and current != unclipped:
                bound = BOUND_CURRENT
                out.limit_bound = BOUND_NAMES[bound]
            out.current_a = current
            out.unclipped_current_a = unclipped
            out.saturated = bound != BOUND_NONE
            out.law_active = True
        self.pending = None
        try:
            self.current_pub.publish(out)
        except RuntimeError as err:  # rclpy's RCLError: a dead reader filled the keep-all history
            # the plant asks again (re-publishes the step) after its command timeout
            self.get_logger().error(f"step {msg.step}: command not published ({err})",
                                    throttle_duration_sec=1.0)

    def answer_costate(self, msg: OrbitalElements, law: CurrentLaw, t_ns: int, out: TetherCurrent) -> None:
        """Fill ``out`` with the costate law's command at the step of ``msg``, clipped into both
        limits as ``edt simulate`` does (``realistic_flight``)."""
        state = np.concatenate((msg.position_km, msg.velocity_km_s)).astype(float, copy=False)
        model = self.model
        command, _s, emf = costate_current_a(self.costates, law.overdrive, state, t_ns / NS_PER_S,
                                             model.params, model.env, self.resistance_ohm,
                                             law.current_limit_a, self.power_limit_w, law.costate_nodal)
        current, _ = self.clip_to_limits(msg, command, law.current_limit_a, out, emf)
        bound = band_bound(current, out.emf_v, self.resistance_ohm, law.current_limit_a, self.power_limit_w)
        out.limit_bound = BOUND_NAMES[bound]
        out.current_a = current
        out.unclipped_current_a = command
        out.saturated = bound != BOUND_NONE
        out.law_active = True

    def clip_to_limits(self, msg: OrbitalElements, command_a: float, limit_a: float,
                       out: TetherCurrent, emf_v: float | None = None) -> tuple[float, int]:
        """Clip the (already current-limited) command into the power limit too, with V_emf
        ``emf_v`` (None: of the step's state on the field model); fill the circuit fields
        (``limit_bound`` 'power' if the power limit set the value)."""
        emf = emf_v
        if emf is None:
            state = np.concatenate((msg.position_km, msg.velocity_km_s)).astype(float, copy=False)
            t_s = stamp_ns(msg.header.stamp) / NS_PER_S
            emf = float(emf_and_field(state, t_s, self.emf_params, self.emf_env)[0])
        current, bound = clip_current(command_a, emf, self.resistance_ohm, limit_a, self.power_limit_w)
        out.emf_v = emf
        out.supply_voltage_v = current * self.resistance_ohm - emf
        out.power_w = float(supply_power_w(current, emf, self.resistance_ohm))
        out.power_limit_w = 0.0 if math.isinf(self.power_limit_w) else self.power_limit_w
        out.limit_bound = BOUND_NAMES[bound]
        return float(current), int(bound)

    def readers_matched(self) -> bool:
        """Whether the expected readers matched once since the start (later a dead reader must not
        stop the flight: a killed guidance leaves the controller flying its last law)."""
        if not self.readers_ready:
            self.readers_ready = self.current_pub.get_subscription_count() >= self.expected_subscribers
        return self.readers_ready

    def on_watchdog(self) -> None:
        if self.pending is None or self.law is None or not self.law.active:
            return
        if not self.readers_matched():
            self.pending_since_ns = self.wall.now().nanoseconds  # not the guidance's delay
            return
        if not self.law_lost:
            self.answer(self.pending)  # a step held until the readers matched
            if self.pending is None:
                return
        if self.law_lost:
            self.answer(self.pending, coast=True)  # 0 A, one step per tick
            return
        waited_s = (self.wall.now().nanoseconds - self.pending_since_ns) / NS_PER_S
        if waited_s > self.get_parameter("law_timeout_s").value:
            self.law_lost = True
            self.get_logger().error(f"no law for step {self.pending.step} after {waited_s:.1f} s "
                                    f"(segment {self.law.segment_index} ended): commanding 0 A")
            self.answer(self.pending, coast=True)


def main() -> None:
    raise SystemExit(run_node(ControllerNode))
