"""The plant's side of the lockstep: step k is flown only with the command that answers step k.

The plant node publishes the elements of step k and waits; :meth:`LockstepPlant.command` flies the
command that answers step k for one control period, as the vehicle's own supply delivers it (within
the truth's current and power limits at the truth's V_emf and resistance: ``TetherPlant.supply``), and
moves to step k + 1; any other command (a duplicate, a late answer to an earlier step, a
non-finite value) is refused, so nothing advances without its command and the same inputs give
the same steps. :class:`CommandWatchdog` decides, on each wall-time tick, whether the pending step
must be published again (a node joined, or no command within the timeout: then the plant holds
0 A). Both are plain Python on the core's types, so that the node only converts messages and
reads clocks. Units: ns and s of sim time, A; wall time in s.
"""

import math
from dataclasses import dataclass

import numpy as np

from edt_core.physics.navigation import Fix, NavigationSensor
from edt_core.physics.plant import TetherPlant
from edt_core.physics.sim_time import NS_PER_S
from edt_core.physics.tether_circuit import BOUND_NONE


@dataclass(frozen=True)
class Observation:
    """What the flight software is given of the plant at one step."""

    state: np.ndarray
    """Inertial state [km, km/s]: the truth's, or the sensor's measurement."""
    elements: np.ndarray
    """The osculating elements of ``state`` [km, -, rad]."""
    fix: Fix | None
    """The sensor's new fix at this step, or None (no sensor, or no new fix)."""


def observe(plant: TetherPlant, sensor: NavigationSensor | None) -> Observation:
    """What the flight software sees of ``plant`` now: the truth without a sensor, else the
    sensor's measurement (taken once per step: call it once per step)."""
    if sensor is None:
        return Observation(plant.state, plant.elements, None)
    state = sensor.measure(plant.t_s, plant.state)
    return Observation(state, plant.elements_of(state), sensor.fresh)


FLOWN, STALE, NON_FINITE = "flown", "stale", "non-finite"
"""What :meth:`LockstepPlant.command` did with a command."""


class LockstepPlant:
    """The truth's plant advanced one control period per answering command."""

    def __init__(self, plant: TetherPlant, control_period_ns: int,
                 sensor: NavigationSensor | None = None) -> None:
        self.plant = plant
        self.sensor = sensor
        """With one, the flight software sees only its measurements (:meth:`observe`)."""
        self.dt_ns = control_period_ns
        self.dt_s = control_period_ns / NS_PER_S
        self.step = 0
        """The pending step: the one whose elements were published last [-]."""
        self.t_ns = 0
        """Sim time of the pending step [ns]."""
        self.flown_current_a = 0.0
        """The current the supply delivered at the start of the period that ended at the pending
        step (0 A while holding) [A]."""
        self.flown_emf_v = 0.0
        """The truth's V_emf at that period's start [V] (0 on the paper's plant)."""
        self.flown_bound = BOUND_NONE
        """The truth's limit that set the delivered current (``tether_circuit.BOUND_*``)."""
        self.flown_power_w = 0.0
        """The supply's power at that period's start on the truth (``TetherPlant.supply_power_w``) [W]."""
        self.flown_density_m3 = 0.0
        """The truth's electron density at that period's start, that bounded the delivered current
        (0 without an ionosphere) [m^-3]."""

    def observe(self) -> Observation:
        """What the flight software sees of the pending step (:func:`observe`)."""
        return observe(self.plant, self.sensor)

    def command(self, step: int, current_a: float) -> str:
        """Fly ``current_a`` for one period if it answers the pending step (``FLOWN``); otherwise
        ``STALE`` (another step) or ``NON_FINITE``, and nothing moves."""
        if step != self.step:
            return STALE
        if not math.isfinite(current_a):
            return NON_FINITE
        current, self.flown_emf_v, self.flown_bound = self.plant.supply(current_a)
        self.flown_density_m3 = self.plant.electron_density_m3()
        power = self.plant.supply_power_w(current, self.flown_emf_v)
        limit = self.plant.vehicle.current_limit_a
        # the supply tracks the command within the power limit over the whole period (the
        # right-hand side clips at every stage); ``current`` is what it delivers at the start
        self.plant.step_sampled(self.dt_s, min(max(current_a, -limit), limit))
        self.flown_current_a = current
        self.flown_power_w = power
        self.step += 1
        self.t_ns += self.dt_ns
        return FLOWN

    def hold(self) -> None:
        """No command came: the plant holds 0 A (and reports it with the re-published step)."""
        self.flown_current_a = 0.0
        self.flown_bound = BOUND_NONE
        self.flown_power_w = 0.0


NONE, JOINED, TIMEOUT, STILL_WAITING = "none", "joined", "timeout", "still waiting"
"""What :meth:`CommandWatchdog.tick` asks of the node: nothing; re-publish the pending step (a node
joined); hold 0 A and re-publish (the timeout); re-publish again (still no command)."""
JOIN_SETTLE_S = 0.1
"""A node that joined is sent the pending step once the loop has waited this long for it [s]."""


@dataclass
class CommandWatchdog:
    """Whether the pending step must be published again (wall time)."""

    known_subscribers: int = 0
    known_publishers: int = 0
    timed_out: bool = False

    def tick(self, waited_s: float, timeout_s: float, subscribers: int, publishers: int,
             transfer_active: bool) -> str:
        """``JOINED`` when a node (re)joined while a command is awaited; ``TIMEOUT`` the first tick
        after ``timeout_s`` without a command during a transfer, then ``STILL_WAITING`` on every
        later one; else ``NONE``. ``waited_s``: wall time since the step was published."""
        # a new command publisher matters only while a command is awaited
        joined = subscribers > self.known_subscribers or (
            transfer_active and publishers > self.known_publishers)
        self.known_subscribers, self.known_publishers = subscribers, publishers
        if joined and waited_s > JOIN_SETTLE_S:
            return JOINED
        if not transfer_active or waited_s <= timeout_s:
            return NONE
        if self.timed_out:
            return STILL_WAITING
        self.timed_out = True
        return TIMEOUT

    def resumed(self) -> bool:
        """A command was flown: True if it ended a timeout."""
        was, self.timed_out = self.timed_out, False
        return was
