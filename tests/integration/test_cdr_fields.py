"""The fields the nodes read from raw CDR bytes equal rclpy's deserialisation of the same bytes."""

import pytest
from edt_ros.cdr_fields import command_step_and_current
from rclpy.serialization import serialize_message

from edt_msgs.msg import TetherCurrent

CASES = [("", 0, 0.0), ("", 7, -4.25), ("g", 2**40, 1e-300), ("geomagnetic", 3, 5.0),
         ("abcdefg", 1, float("inf"))]


@pytest.mark.parametrize("frame_id,step,current_a", CASES, ids=[f"frame{len(c[0])}" for c in CASES])
def test_command_step_and_current(frame_id: str, step: int, current_a: float) -> None:
    msg = TetherCurrent(step=step, current_a=current_a, unclipped_current_a=9.0, limit_bound="power")
    msg.header.frame_id = frame_id
    msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 345
    assert command_step_and_current(serialize_message(msg)) == (step, current_a)
