"""What the throughput changes must not lose: polled readers take every message, in order; a
keep-last-1 polled reader holds the latest step only; the plant's /clock follows sim time every
``clock_period_s`` while the elements still come every step."""

import math

import pytest
from edt_ros.ros_common import (
    CURRENT_TOPIC,
    ELEMENTS_TOPIC,
    LATEST_QOS,
    STEP_QOS,
    PolledGroup,
    polled_callback,
    take_all,
)
from edt_sim.plant_node import PlantNode
from in_process import InProcess, trusting
from rclpy.duration import Duration
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock

from edt_msgs.msg import OrbitalElements, TetherCurrent


@pytest.fixture
def here():
    env = InProcess()
    yield env
    env.close()


def publish_steps(here: InProcess, qos, count: int):
    """A polled subscription with ``qos`` and ``count`` elements messages sent to it, acknowledged."""
    listener = here.node("listener")
    sub = listener.create_subscription(OrbitalElements, ELEMENTS_TOPIC, polled_callback, qos,
                                       callback_group=PolledGroup())
    talker = here.node("talker")
    pub = talker.create_publisher(OrbitalElements, ELEMENTS_TOPIC, STEP_QOS)
    here.spin_until(lambda: pub.get_subscription_count() == 1, 10.0, "the polled reader to match")
    for step in range(count):
        pub.publish(OrbitalElements(step=step))
        here.executor.spin_once(timeout_sec=0.0)  # an executor that ran the callback would raise
    assert pub.wait_for_all_acked(Duration(seconds=10)), "the reader did not acknowledge every message"
    here.spin_for(0.1)
    return sub


@pytest.mark.parametrize("count", [1, 200, 2500])
def test_a_polled_keep_all_reader_takes_every_message_in_order(here: InProcess, count: int) -> None:
    sub = publish_steps(here, STEP_QOS, count)
    assert [msg.step for msg in take_all(sub)] == list(range(count)), f"{count} messages"
    assert take_all(sub) == []


def test_a_polled_keep_last_reader_holds_the_latest_step_only(here: InProcess) -> None:
    sub = publish_steps(here, LATEST_QOS, 50)
    assert [msg.step for msg in take_all(sub)] == [49]


@pytest.mark.parametrize("clock_period_s, control_period_s", [(60.0, 10.0), (0.0, 10.0), (25.0, 10.0),
                                                              (10.0, 10.0), (7.5, 2.5)])
def test_the_plant_publishes_clock_every_clock_period_and_elements_every_step(
        here: InProcess, clock_period_s: float, control_period_s: float) -> None:
    case = f"clock every {clock_period_s} s, steps of {control_period_s} s"
    plant = here.bind(PlantNode, [Parameter("clock_period_s", value=clock_period_s),
                                  Parameter("control_period_s", value=control_period_s),
                                  Parameter("expected_subscribers", value=1),
                                  *trusting("probe", "command_publisher")])
    probe = here.node("probe")
    clocks: list[float] = []
    elements: list[OrbitalElements] = []
    # /clock is absolute (plant's name); every node of this InProcess is in its own domain
    probe.create_subscription(Clock, "/clock", lambda m: clocks.append(m.clock.sec + 1e-9 * m.clock.nanosec),
                              100)
    probe.create_subscription(OrbitalElements, ELEMENTS_TOPIC, elements.append, STEP_QOS)
    command = probe.create_publisher(TetherCurrent, CURRENT_TOPIC, STEP_QOS)
    steps = 24
    for step in range(steps):
        here.spin_until(lambda s=step: len(elements) > s, 10.0, f"{case}: elements of step {step}")
        command.publish(TetherCurrent(step=step, current_a=0.0))
    here.spin_until(lambda: len(elements) > steps, 10.0, f"{case}: the last elements")
    here.spin_for(0.2)
    times = [step * control_period_s for step in range(steps + 1)]
    assert [m.step for m in elements] == list(range(steps + 1)), case
    # truth: the first step at or after each multiple of the clock period (every step if 0)
    if clock_period_s == 0.0:
        expected = times
    else:
        marks = [k * clock_period_s for k in range(math.floor(times[-1] / clock_period_s) + 1)]
        expected = sorted({min(t for t in times if t >= mark - 1e-9) for mark in marks})
    assert clocks == pytest.approx(expected, abs=1e-9), case
    assert plant.republished == 0, case
