"""The plant node: owns simulation time and advances the orbit one control period per command.

Lockstep: it publishes the elements of step k, then waits for the ``TetherCurrent`` that
answers step k, flies that current for one control period and publishes step k + 1. Nothing
advances without a command, so the same inputs give the same messages. ``/clock`` follows sim
time every ``clock_period_s`` (and at every re-published step): each /clock message wakes every
node on sim time, which cost more than the step itself. The per-step messages carry their own
stamps, which is what the nodes compute with.

Faults (docs/faults.md): while a transfer is active (the latest valid ``CurrentLaw`` is active)
and no command for step k arrives within ``command_timeout_s`` of wall time (a dead controller, a
lost message), the plant holds 0 A and does not advance: it never flies a step without the
command that answers it. It re-publishes step k (same state and stamp, ``current_a`` 0: the
current it now holds) every ``command_timeout_s`` until the answer comes, and at once when a new
elements subscriber or a new current publisher appears (a restarted node). Errors are logged at
most once per second. A law or command with a non-finite field is ignored.

Navigation (``nav_enabled``, a scenario's ``navigation:``): the plant measures its state once per
step with ``NavigationSensor`` (seeded: the same inputs give the same measurements) and publishes
the measured state and elements on ``elements`` (``fix`` true at a new fix) and the truth on
``elements_truth``, which only the recorder reads: the flight software never sees the truth.

The truth is the scenario's (``onboard_from_parameters``: with its ionosphere each elements message
carries the electron density that bounded the delivered current). With ``libration_enabled`` the
tether librates (``libration_parameters``) and the libration the flight software sees (the attitude
sensor's measurement with ``nav_enabled``, else the truth's attitude) goes on ``libration`` before
each step's elements.

Commands are accepted only from the graph's controller and laws only from its guidance (node
names ``command_publisher`` and ``law_publisher`` in the plant's namespace, pinned to their writer
GIDs: ``edt_ros.trusted_publishers``); others are counted, logged once and ignored.

A managed node (``edt_ros.managed_node``): the parameters are checked and the plant built in
``on_configure``; the lockstep runs only while active. Deactivated, it holds its step (no command
is flown); activated again, it publishes the pending step again and the flight goes on. Its health
is on ``/diagnostics`` (``status_values``; WARN while it holds 0 A for a missing command or drops
a foreign writer's messages).
"""

import math
import time

import numpy as np
from builtin_interfaces.msg import Time
from edt_core.physics import constants
from edt_core.physics.elements import elements_from_degrees
from edt_core.physics.lockstep import (
    FLOWN,
    JOINED,
    NON_FINITE,
    NONE,
    TIMEOUT,
    CommandWatchdog,
    LockstepPlant,
)
from edt_core.physics.navigation import NavigationSensor
from edt_core.physics.orbit_checks import OrbitFields, orbit_problem
from edt_core.physics.plant import TetherPlant
from edt_core.physics.sim_time import NS_PER_S
from edt_ros.cdr_fields import ElementsWriter, command_step_and_current
from edt_ros.diagnostics import DIAGNOSTICS_PERIOD, OK, WARN
from edt_ros.environment_parameters import ENVIRONMENT_PARAMETERS, onboard_from_parameters
from edt_ros.libration_parameters import (
    PLANT_LIBRATION_PARAMETERS,
    attitude_sensor_from_parameters,
    libration_from_parameters,
)
from edt_ros.managed_node import SUCCESS, LifecycleState, ManagedFrame, moved
from edt_ros.navigation_parameters import NAVIGATION_PARAMETERS, navigation_from_parameters
from edt_ros.ros_common import (
    CURRENT_TOPIC,
    ELEMENTS_TOPIC,
    ELEMENTS_TRUTH_TOPIC,
    LAW_QOS,
    LAW_TOPIC,
    LIBRATION_TOPIC,
    STEP_QOS,
    run_node,
)
from edt_ros.ros_parameters import ParameterError, ParameterSpec
from edt_ros.trusted_publishers import publisher_parameter, trusted_subscription
from rclpy.lifecycle import LifecycleNode
from rosgraph_msgs.msg import Clock as ClockMsg

from edt_msgs.msg import CurrentLaw, LibrationState, OrbitalElements, TetherCurrent

PARAMETERS = [
    ParameterSpec("initial_a_km", 6878.0, "Initial semimajor axis [km]", 6478.0, 50000.0, True),
    ParameterSpec("initial_e", 0.02, "Initial eccentricity [-]", 0.0, 0.5, True),
    ParameterSpec("initial_inclination_deg", 30.0, "Initial inclination to the magnetic equator [deg]",
                  0.0, 180.0, True),
    ParameterSpec("initial_raan_deg", 0.0, "Initial ascending node [deg]", -360.0, 360.0, True),
    ParameterSpec("initial_argp_deg", 30.0, "Initial argument of periapsis [deg]", -360.0, 360.0, True),
    ParameterSpec("initial_nu_deg", 0.0, "Initial true anomaly [deg]", -360.0, 360.0, True),
    ParameterSpec("mass_kg", constants.DEFAULT_MASS_KG, "Total system mass [kg]", 1.0, 1e6, True),
    ParameterSpec("tether_length_km", constants.DEFAULT_TETHER_LENGTH_KM, "Tether length [km]",
                  0.01, 1000.0, True),
    ParameterSpec("current_limit_a", constants.DEFAULT_CURRENT_LIMIT_A,
                  "Largest |I| the plant accepts; larger commands are clipped [A]", 0.001, 1000.0, True),
    ParameterSpec("control_period_s", 10.0, "Simulated time advanced per current command [s]",
                  0.001, 3600.0, True),
    ParameterSpec("rtol", constants.DEFAULT_RTOL, "Integrator relative tolerance [-]", 1e-14, 1e-3, True),
    ParameterSpec("atol", constants.DEFAULT_ATOL, "Integrator absolute tolerance [km, km/s]",
                  1e-14, 1e-3, True),
    ParameterSpec("command_timeout_s", 5.0,
                  "Wall time without a command before the plant holds 0 A and reports it [s]",
                  0.01, 3600.0),
    ParameterSpec("clock_period_s", 600.0,
                  "Sim time between /clock messages; 0: every step. The elements carry every step's "
                  "stamp; each /clock costs every sim-time node a wake-up [s]", 0.0, 86400.0, True),
    ParameterSpec("expected_subscribers", 0,
                  "Elements subscribers to wait for before publishing step 0 [-]", 0, 100, True),
    ParameterSpec("expected_truth_subscribers", 0,
                  "With nav_enabled: elements_truth subscribers (recorders) to wait for before step 0 [-]",
                  0, 100, True),
    ParameterSpec("expected_libration_subscribers", 0,
                  "With libration_enabled: libration subscribers (controller, recorders) to wait for "
                  "before step 0 [-]", 0, 100, True),
    publisher_parameter("command_publisher", "current_controller", CURRENT_TOPIC),
    publisher_parameter("law_publisher", "guidance", LAW_TOPIC),
    DIAGNOSTICS_PERIOD,
    *ENVIRONMENT_PARAMETERS,
    *NAVIGATION_PARAMETERS,
    *PLANT_LIBRATION_PARAMETERS,
]
ATTITUDE_FIELDS = ("pitch_rad", "roll_rad", "pitch_rate_rad_s", "roll_rate_rad_s")
"""The ``LibrationState`` fields of the core's attitude vector, in its order."""
ROGUE_WARN_S = 2.0
"""The status stays WARN this long (wall time) after a foreign writer's message was dropped [s]."""


class PlantNode(ManagedFrame, LifecycleNode):
    """Simulated plant: the tether vehicle's orbit under the commanded current."""

    PARAMETERS = PARAMETERS

    def __init__(self, **node_args) -> None:
        super().__init__("plant", **node_args)

    # -- lifecycle -------------------------------------------------------------------------------
    def on_activate(self, state: LifecycleState):
        self.active = True
        self.last_command_wall_ns = time.monotonic_ns()  # the command timeout counts from here
        if self.started:  # a pause ends: the pending step again, its answer was not flown
            self.republish("activated")
        return moved(self.status, "active", "stepping" if self.started else "waiting for readers")

    def on_deactivate(self, state: LifecycleState):
        self.active = False  # the step is held: no command is flown until activated again
        return moved(self.status, "inactive", f"paused at step {self.step}")

    def on_cleanup(self, state: LifecycleState):
        self.entities.destroy()
        return moved(self.status, "unconfigured", "cleaned up")

    def on_error(self, state: LifecycleState):
        self.active = False
        if hasattr(self, "lockstep"):
            self.lockstep.hold()  # 0 A
        self.entities.destroy()
        moved(self.status, "unconfigured", "error: holding 0 A", WARN)
        return SUCCESS

    # -- the flight ------------------------------------------------------------------------------
    def build(self, p: dict) -> None:
        """The plant of the checked parameters ``p`` (``on_configure``)."""
        initial = elements_from_degrees(p["initial_a_km"], p["initial_e"], p["initial_inclination_deg"],
                                        p["initial_raan_deg"], p["initial_argp_deg"], p["initial_nu_deg"])
        problem = orbit_problem(*initial[:3], OrbitFields(prefix="initial_", inclination="inclination_deg"))
        if problem is not None:
            raise ParameterError(problem)
        truth = onboard_from_parameters(p)  # the truth's vehicle and environment, plasma included
        self.vehicle = truth.vehicle
        self.plant = TetherPlant(initial, self.vehicle, rtol=p["rtol"], atol=p["atol"],
                                 environment=truth.environment, libration=libration_from_parameters(p))
        self.attitude_sensor = attitude_sensor_from_parameters(p)
        config = navigation_from_parameters(p)
        # with nav_enabled the flight software sees only this sensor's measurements
        sensor = None if config is None else NavigationSensor(config)
        self.lockstep = LockstepPlant(self.plant, int(round(p["control_period_s"] * NS_PER_S)), sensor)
        self.plant.warm_up()  # the compiled step loaded before the flight, not on its first step
        self.watchdog = CommandWatchdog()
        self.dt_s = self.lockstep.dt_s
        self.expected_subscribers = p["expected_subscribers"]
        self.expected_truth_subscribers = p["expected_truth_subscribers"]
        self.expected_libration_subscribers = p["expected_libration_subscribers"]
        self.clock_period_ns = int(round(p["clock_period_s"] * NS_PER_S))
        self.status.period_ns = int(round(p["diagnostics_period_s"] * NS_PER_S))
        self.command_timeouts = 0
        self.rogue_seen = (0, 0.0)
        self.next_clock_ns = 0
        self.started = False
        self.transfer_active = False
        self.last_command_wall_ns = 0
        self.republished = 0
        self.publish_failed = False
        self.writer = ElementsWriter(frame_id="geomagnetic")  # CDR bytes: no message object per step
        self.elements_pub = self.create_publisher(OrbitalElements, ELEMENTS_TOPIC, STEP_QOS)
        self.truth_pub = (None if sensor is None else
                          self.create_publisher(OrbitalElements, ELEMENTS_TRUTH_TOPIC, STEP_QOS))
        self.libration_pub = (None if self.plant.attitude is None else
                              self.create_publisher(LibrationState, LIBRATION_TOPIC, STEP_QOS))
        self.measured = self.lockstep.observe()
        self.attitude_seen = self.observe_attitude()
        self.clock_pub = self.create_publisher(ClockMsg, "/clock", 10)
        # raw: the plant reads only step and current_a (cdr_fields: no message object per step)
        self.current_sub, self.command_pin = trusted_subscription(
            self, TetherCurrent, CURRENT_TOPIC, STEP_QOS, p["command_publisher"], self.on_current_cdr,
            raw=True)
        _, self.law_pin = trusted_subscription(self, CurrentLaw, LAW_TOPIC, LAW_QOS, p["law_publisher"],
                                               self.on_law)
        self.create_timer(0.05, self.on_watchdog, clock=self.wall)

    @property
    def step(self) -> int:
        return self.lockstep.step

    @property
    def t_ns(self) -> int:
        return self.lockstep.t_ns

    def stamp(self) -> Time:
        return Time(sec=self.t_ns // NS_PER_S, nanosec=self.t_ns % NS_PER_S)

    def publish_step(self) -> None:
        if self.t_ns >= self.next_clock_ns:
            self.clock_pub.publish(ClockMsg(clock=self.stamp()))
            if self.clock_period_ns:
                self.next_clock_ns = self.t_ns - self.t_ns % self.clock_period_ns + self.clock_period_ns
        seen = self.measured
        msg = self.pack(seen.state, seen.elements, seen.fix is not None)
        # the steady clock of self.wall (CLOCK_MONOTONIC) without building a Time
        self.last_command_wall_ns = time.monotonic_ns()
        try:
            if self.truth_pub is not None:  # the truth first: it is recorded, nobody answers it
                self.truth_pub.publish(self.pack(self.plant.state, self.plant.elements, False))
            if self.libration_pub is not None:  # before the elements it belongs to
                attitude = LibrationState(step=self.step,
                                          **dict(zip(ATTITUDE_FIELDS, self.attitude_seen, strict=True)))
                attitude.header.stamp = self.stamp()
                self.libration_pub.publish(attitude)
            self.elements_pub.publish(msg)
        except RuntimeError as err:  # rclpy's RCLError: 'cannot publish data'
            # the writer's keep-all history is full of samples a dead reader never acknowledged
            # (until its lease expires): the watchdog publishes the step again
            self.publish_failed = True
            self.status.set(WARN, f"step {self.step}: elements not published; retrying")
            self.get_logger().error(f"step {self.step}: elements not published ({err}); retrying",
                                    throttle_duration_sec=1.0)
            return
        self.publish_failed = False
        self.status.tick(self.t_ns)

    def pack(self, state: np.ndarray, elements: np.ndarray, fix: bool) -> bytes:
        """The ``OrbitalElements`` of the pending step at ``state`` (its ``elements``), as CDR bytes."""
        period = self.lockstep  # what the supply delivered over the period that ended here
        return self.writer.pack(self.t_ns, self.step, self.dt_s, elements.tolist(), state,
                                period.flown_current_a, fix, period.flown_power_w, period.flown_density_m3)

    def observe_attitude(self) -> tuple[float, ...]:
        """The libration the flight software sees of the pending step: the attitude sensor's
        measurement, the truth's attitude without one; () for a rigid tether."""
        attitude = self.plant.attitude
        if attitude is None:
            return ()
        if self.attitude_sensor is not None:
            attitude = self.attitude_sensor.measure(self.t_ns / NS_PER_S, attitude)
        return tuple(float(v) for v in attitude)

    def on_current_cdr(self, data: bytes) -> None:
        self.on_current(*command_step_and_current(data))

    def on_current(self, step: int, current_a: float) -> None:
        """The command of a step (its step number and current)."""
        if not self.started or not self.active:
            return
        outcome = self.lockstep.command(step, current_a)
        if outcome == NON_FINITE:
            self.get_logger().error(f"step {self.step}: non-finite current command ignored",
                                    throttle_duration_sec=1.0)
        if outcome != FLOWN:
            return  # a duplicate or a late answer to an earlier step, or not a number
        if self.watchdog.resumed():
            self.get_logger().info(f"step {self.step}: commands resumed", throttle_duration_sec=1.0)
        self.measured = self.lockstep.observe()  # measured once per step (a re-publish repeats it)
        self.attitude_seen = self.observe_attitude()
        self.publish_step()

    def on_law(self, msg: CurrentLaw) -> None:
        values = (*msg.x_a, msg.segment_duration_s, msg.current_limit_a)
        if not all(math.isfinite(v) for v in values):
            self.get_logger().error("current law with a non-finite field ignored",
                                    throttle_duration_sec=1.0)
            return
        active = bool(msg.active)
        if active and not self.transfer_active:
            # the command timeout counts from the start of the transfer, not from the idle wait
            self.last_command_wall_ns = self.wall.now().nanoseconds
        self.transfer_active = active

    def republish(self, reason: str) -> None:
        """Publish the pending step again (the answer to it is missing)."""
        self.republished += 1
        self.next_clock_ns = self.t_ns  # a waiting plant tells the node clocks where it waits
        self.get_logger().warning(f"step {self.step}: re-published ({reason})", throttle_duration_sec=1.0)
        self.publish_step()

    def status_values(self) -> dict[str, object]:
        """The named values of the plant's status (counts since configure)."""
        return {"step": self.step, "sim_time_s": self.t_ns / NS_PER_S,
                "lockstep_waits": self.command_timeouts, "command_timeouts": self.command_timeouts,
                "republished_steps": self.republished,
                "rogue_writers_dropped": len(self.command_pin.foreign) + len(self.law_pin.foreign),
                "rogue_messages_dropped": self.command_pin.rejected + self.law_pin.rejected,
                "flown_current_a": self.lockstep.flown_current_a}

    def assess(self) -> None:
        """The level and the reason of the plant's status, from its state."""
        dropped = self.command_pin.rejected + self.law_pin.rejected
        now = time.monotonic()
        if dropped != self.rogue_seen[0]:
            self.rogue_seen = (dropped, now)
        if not self.started:
            self.status.set(OK, "waiting for readers")
        elif self.watchdog.timed_out:
            self.status.set(WARN, f"no command for step {self.step}: holding 0 A")
        elif dropped and now - self.rogue_seen[1] < ROGUE_WARN_S:
            self.status.set(WARN, f"dropping messages of foreign writers ({dropped} so far)")
        elif not self.publish_failed:
            self.status.set(OK, "stepping")

    def on_watchdog(self) -> None:
        if not self.active:
            return
        self.assess()
        subscribers = self.elements_pub.get_subscription_count()
        if not self.started:
            truth_ready = self.truth_pub is None or (
                self.truth_pub.get_subscription_count() >= self.expected_truth_subscribers)
            truth_ready = truth_ready and (self.libration_pub is None or (
                self.libration_pub.get_subscription_count() >= self.expected_libration_subscribers))
            if subscribers >= self.expected_subscribers and truth_ready:
                self.started = True
                self.watchdog.known_subscribers = subscribers
                self.watchdog.known_publishers = self.current_sub.get_publisher_count()
                self.publish_step()
            return
        if self.publish_failed:
            self.publish_step()
            return
        waited_s = (self.wall.now().nanoseconds - self.last_command_wall_ns) / NS_PER_S
        action = self.watchdog.tick(waited_s, self.get_parameter("command_timeout_s").value, subscribers,
                                    self.current_sub.get_publisher_count(), self.transfer_active)
        if action == NONE:
            return
        if action == JOINED:
            # a node (re)joined while the loop waits: it may be the one to answer this step
            self.republish("a node joined")
            return
        if action == TIMEOUT:
            self.command_timeouts += 1
            self.lockstep.hold()
            self.assess()
            self.get_logger().error(f"step {self.step}: no current command for {waited_s:.1f} s; "
                                    "holding 0 A, waiting and re-requesting", throttle_duration_sec=1.0)
        self.republish(f"no command for {waited_s:.2f} s")


def main() -> None:
    raise SystemExit(run_node(PlantNode))
