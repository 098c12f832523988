"""Fields read straight from a message's CDR bytes, without building the Python message.

Taking a message raw and reading the two numbers a node needs costs about a microsecond; rclpy's
deserialisation into a message object costs some 10-30 us (a Header, a Time and every field).
Layout (little-endian CDR, as Fast DDS writes it here): a 4-byte encapsulation header, then the
``std_msgs/Header`` (stamp sec, nanosec, frame_id as a length-prefixed string with its NUL), then
each field aligned to its size relative to the end of the encapsulation header.
"""

import struct

from rclpy.serialization import deserialize_message

from edt_msgs.msg import TetherCurrent

CDR_LE = b"\x00\x01"
"""Encapsulation of little-endian plain CDR (what the fast path reads)."""
_STEP_CURRENT = struct.Struct("<Qd")
_FRAME_LEN = struct.Struct("<I")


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
