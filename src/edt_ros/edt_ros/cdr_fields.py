"""Fields read straight from a message's CDR bytes, without building the Python message.

Taking a message raw and reading the two numbers a node needs costs about a microsecond; rclpy's
deserialisation into a message object costs some 10-30 us (a Header, a Time and every field).
Layout (little-endian CDR, as Fast DDS writes it here): a 4-byte encapsulation header, then the
``std_msgs/Header`` (stamp sec, nanosec, frame_id as a length-prefixed string with its NUL), then
each field aligned to its size relative to the end of the encapsulation header.
"""

import struct
from dataclasses import dataclass

import numpy as np
from rclpy.serialization import deserialize_message

from edt_msgs.msg import OrbitalElements, TetherCurrent
from edt_ros.message_conversions import elements_vector, state_vector

CDR_LE = b"\x00\x01"
"""Encapsulation of little-endian plain CDR (what the fast path reads)."""
_STEP_CURRENT = struct.Struct("<Qd")
_FRAME_LEN = struct.Struct("<I")
_STAMP = struct.Struct("<iI")
_ELEMENTS_BODY = struct.Struct("<Qd6d3d3dd?")
"""step, control_period_s, the six elements, position_km, velocity_km_s, current_a, fix."""


def after_header(data: bytes) -> int:
    """Byte offset in ``data`` of the first 8-byte field after the Header (the uint64 ``step``)."""
    (frame_len,) = _FRAME_LEN.unpack_from(data, 12)
    payload = 12 + frame_len  # the end of frame_id, counted from the end of the encapsulation
    return 4 + (payload + 7) // 8 * 8


def command_step_and_current(data: bytes) -> tuple[int, float]:
    """``(step, current_a)`` of a ``TetherCurrent`` in CDR bytes."""
    if data[:2] != CDR_LE:
        msg = deserialize_message(data, TetherCurrent)
        return msg.step, msg.current_a
    step, current_a = _STEP_CURRENT.unpack_from(data, after_header(data))
    return step, current_a


@dataclass(frozen=True, slots=True)
class StepElements:
    """What the current controller reads of an ``OrbitalElements``: the step it answers."""

    stamp_sec: int
    stamp_nanosec: int
    step: int
    control_period_s: float  # [s]
    elements: np.ndarray  # [a_km, e, i, Omega, omega, nu] (rad)
    state: np.ndarray  # inertial [km, km/s]


def step_elements(data: bytes) -> StepElements:
    """The :class:`StepElements` of an ``OrbitalElements`` in CDR bytes."""
    if data[:2] != CDR_LE:
        msg = deserialize_message(data, OrbitalElements)
        return StepElements(msg.header.stamp.sec, msg.header.stamp.nanosec, msg.step,
                            msg.control_period_s, elements_vector(msg), state_vector(msg))
    sec, nanosec = _STAMP.unpack_from(data, 4)
    values = _ELEMENTS_BODY.unpack_from(data, after_header(data))
    return StepElements(sec, nanosec, values[0], values[1], np.array(values[2:8]), np.array(values[8:14]))
