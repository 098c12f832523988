"""The per-step messages' fields read from and written to CDR bytes, without a Python message.

Taking a message raw and reading the two numbers a node needs costs about a microsecond; rclpy's
deserialisation into a message object costs some 10-30 us (a Header, a Time and every field).
Publishing a message object costs 16 us here (its conversion and serialisation), its bytes 4 us:
the plant's ``OrbitalElements`` and the controller's ``TetherCurrent`` are packed here instead
(:class:`ElementsWriter`, :class:`CurrentWriter`: what rclpy deserialises as the message, with
zeros where its serialiser leaves its buffer's old bytes in the padding; tested).
Layout (little-endian CDR, as Fast DDS writes it here): a 4-byte encapsulation header, then the
``std_msgs/Header`` (stamp sec, nanosec, frame_id as a length-prefixed string with its NUL), then
each field aligned to its size relative to the end of the encapsulation header.
"""

import math
import struct
from typing import NamedTuple

import numpy as np
from edt_core.physics.sim_time import NS_PER_S
from rclpy.serialization import deserialize_message

from edt_msgs.msg import OrbitalElements, TetherCurrent
from edt_ros.message_conversions import elements_vector, stamp_ns, state_vector

CDR_LE = b"\x00\x01"
"""Encapsulation of little-endian plain CDR (what the fast path reads)."""
_STEP_CURRENT = struct.Struct("<Qd")
_FRAME_LEN = struct.Struct("<I")
_STAMP = struct.Struct("<iI")
_ELEMENTS_BODY = struct.Struct("<Qd6d3d3dd?7xdd")
"""step, control_period_s, the six elements, position_km, velocity_km_s, current_a, fix,
supply_power_w, electron_density_m3."""
_CURRENT_BODY = struct.Struct("<Qdd??xxIddddI")
"""step, current_a, unclipped_current_a, saturated, law_active, segment_index, emf_v,
supply_voltage_v, power_w, power_limit_w, then the length of limit_bound (with its NUL)."""
_ENCAPSULATION = CDR_LE + b"\x00\x00"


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


class StepElements(NamedTuple):
    """What the current controller reads of an ``OrbitalElements``: the step it answers (a named
    tuple: built every control step at a tuple's cost)."""

    t_ns: int  # the header stamp [ns of sim time]
    step: int
    control_period_s: float  # [s]
    elements: tuple[float, ...]  # [a_km, e, i, Omega, omega, nu] (rad)
    state: np.ndarray  # inertial [km, km/s]
    finite: bool  # every float above is finite [-]
    current_a: float = 0.0  # delivered over the period that ended here [A]
    supply_power_w: float = 0.0  # the supply's power at that period's start [W]


def step_elements(data: bytes) -> StepElements:
    """The :class:`StepElements` of an ``OrbitalElements`` in CDR bytes."""
    if data[:2] != CDR_LE:
        msg = deserialize_message(data, OrbitalElements)
        elements, state = tuple(elements_vector(msg).tolist()), state_vector(msg)
        return StepElements(stamp_ns(msg.header.stamp), msg.step, msg.control_period_s, elements, state,
                            _all_finite((msg.control_period_s, *elements, *state)), msg.current_a,
                            msg.supply_power_w)
    sec, nanosec = _STAMP.unpack_from(data, 4)
    values = _ELEMENTS_BODY.unpack_from(data, after_header(data))
    # the floats' check on the unpacked values: a tenth of numpy's reductions on the arrays
    return StepElements(sec * NS_PER_S + nanosec, values[0], values[1], values[2:8],
                        np.array(values[8:14]), _all_finite(values[1:14]), values[14], values[16])


def _all_finite(values) -> bool:
    """Every one of the floats ``values`` is finite."""
    return all(map(math.isfinite, values))


def _header_tail(frame_id: str) -> bytes:
    """The Header's bytes after its stamp (frame_id) and the padding that aligns the first 8-byte
    field that follows."""
    text = frame_id.encode() + b"\0"
    used = 8 + _FRAME_LEN.size + len(text)  # stamp, length, characters: counted from the encapsulation's end
    return _FRAME_LEN.pack(len(text)) + text + b"\0" * (-used % 8)


class ElementsWriter:
    """``OrbitalElements`` as CDR bytes to publish, for one ``frame_id``."""

    def __init__(self, frame_id: str = "") -> None:
        self._tail = _header_tail(frame_id)

    def pack(self, t_ns: int, step: int, control_period_s: float, elements: list[float],
             state: np.ndarray, current_a: float, fix: bool, supply_power_w: float,
             electron_density_m3: float = 0.0) -> bytes:
        """``elements`` [a_km, e, i, Omega, omega, nu] (rad), ``state`` inertial [km, km/s]."""
        sec, nanosec = divmod(t_ns, NS_PER_S)
        return b"".join((_ENCAPSULATION, _STAMP.pack(sec, nanosec), self._tail, _ELEMENTS_BODY.pack(
            step, control_period_s, *elements, *state.tolist(), current_a, fix, supply_power_w,
            electron_density_m3)))


class CurrentWriter:
    """``TetherCurrent`` as CDR bytes to publish, for one ``frame_id``."""

    def __init__(self, frame_id: str = "") -> None:
        self._tail = _header_tail(frame_id)

    def pack(self, t_ns: int, step: int, current_a: float, unclipped_current_a: float,
             saturated: bool, law_active: bool, segment_index: int, emf_v: float, supply_voltage_v: float,
             power_w: float, power_limit_w: float, limit_bound: str) -> bytes:
        bound = limit_bound.encode() + b"\0"
        return b"".join((_ENCAPSULATION, _STAMP.pack(*divmod(t_ns, NS_PER_S)), self._tail, _CURRENT_BODY.pack(
            step, current_a, unclipped_current_a, saturated, law_active, segment_index, emf_v,
            supply_voltage_v, power_w, power_limit_w, len(bound)), bound))
