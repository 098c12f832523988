"""The fields the nodes read from raw CDR bytes equal rclpy's deserialisation of the same bytes."""

import numpy as np
import pytest
from edt_ros.cdr_fields import command_step_and_current, step_elements
from rclpy.serialization import serialize_message

from edt_msgs.msg import OrbitalElements, TetherCurrent

CASES = [("", 0, 0.0), ("", 7, -4.25), ("g", 2**40, 1e-300), ("geomagnetic", 3, 5.0),
         ("abcdefg", 1, float("inf"))]


@pytest.mark.parametrize("frame_id,step,current_a", CASES, ids=[f"frame{len(c[0])}" for c in CASES])
def test_command_step_and_current(frame_id: str, step: int, current_a: float) -> None:
    msg = TetherCurrent(step=step, current_a=current_a, unclipped_current_a=9.0, limit_bound="power")
    msg.header.frame_id = frame_id
    msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 345
    assert command_step_and_current(serialize_message(msg)) == (step, current_a)


ELEMENT_CASES = [("", 0, 10.0), ("g", 2**40, 1e-3), ("geomagnetic", 3, 60.0), ("abcdefg", 12, 283.8)]


@pytest.mark.parametrize("frame_id,step,period_s", ELEMENT_CASES,
                         ids=[f"frame{len(c[0])}" for c in ELEMENT_CASES])
def test_step_elements(frame_id: str, step: int, period_s: float) -> None:
    rng = np.random.default_rng(step)
    values = rng.normal(size=13) * 1e3
    msg = OrbitalElements(step=step, control_period_s=period_s, a_km=values[0], e=values[1],
                          inclination_rad=values[2], raan_rad=values[3], argp_rad=values[4],
                          true_anomaly_rad=values[5], position_km=values[6:9], velocity_km_s=values[9:12],
                          current_a=values[12], fix=True)
    msg.header.frame_id = frame_id
    msg.header.stamp.sec, msg.header.stamp.nanosec = 2**31 - 1, 999_999_999
    read = step_elements(serialize_message(msg))
    case = f"frame_id {frame_id!r}"
    assert (read.stamp_sec, read.stamp_nanosec, read.step) == (2**31 - 1, 999_999_999, step), case
    assert read.control_period_s == period_s, case
    np.testing.assert_array_equal(read.elements, values[:6], err_msg=case)
    np.testing.assert_array_equal(read.state, values[6:12], err_msg=case)
