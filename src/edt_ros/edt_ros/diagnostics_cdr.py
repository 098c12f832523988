"""A ``diagnostic_msgs/DiagnosticArray`` as CDR bytes: one status written, every status read, without a
Python message.

A managed node publishes its status once per lockstep step; rclpy's conversion and serialisation of
a ``DiagnosticArray`` with its ``KeyValue`` list costs several times the bytes' packing, and a
reader that needs only the names, levels and values pays the same again to deserialise it.
Layout (little-endian plain CDR, as in ``edt_ros.cdr_fields``): the 4-byte encapsulation header, the
``std_msgs/Header`` (stamp sec, nanosec, frame_id), then the sequence of statuses: a uint32 count and
per status its ``level`` (one octet), ``name``, ``message``, ``hardware_id`` (each a uint32 length
with the NUL, then the characters and the NUL, the length aligned to 4 from the end of the
encapsulation header) and its ``values`` (a uint32 count, then each key and value as strings).
"""

import struct
from typing import NamedTuple

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.serialization import deserialize_message

from edt_ros.cdr_fields import CDR_LE

_U32 = struct.Struct("<I")
_STAMP = struct.Struct("<iI")
_ENCAPSULATION = CDR_LE + b"\x00\x00"
_NS_PER_S = 1_000_000_000


class Status(NamedTuple):
    """One ``DiagnosticStatus`` as a reader sees it."""

    name: str
    level: int  # OK 0, WARN 1, ERROR 2, STALE 3 [-]
    message: str
    values: dict[str, str]


_TAILS = (b"\0", b"\0\0\0\0", b"\0\0\0", b"\0\0")
"""The NUL of a string of ``n`` bytes with it and the padding to 4 after it: ``_TAILS[n % 4]``.
Every part of the message is padded to 4 bytes, so each uint32 length falls aligned."""
_KEYS: dict[str, bytes] = {}
"""The bytes of each key seen (a node's keys are the same at every status)."""


def _string(text: str) -> bytes:
    raw = text.encode()
    size = len(raw) + 1
    return b"".join((_U32.pack(size), raw, _TAILS[size % 4]))


def _key(text: str) -> bytes:
    raw = _KEYS.get(text)
    if raw is None:
        raw = _KEYS[text] = _string(text)
    return raw


def status_cdr(name: str, level: int, message: str, hardware_id: str, values: dict[str, str],
               stamp_ns: int) -> bytes:
    """The CDR bytes of a ``DiagnosticArray`` stamped ``stamp_ns`` [ns] holding one status."""
    # the level octet follows the aligned count; the padding after it aligns the name's length
    parts = [_ENCAPSULATION, _STAMP.pack(*divmod(stamp_ns, _NS_PER_S)), _string(""), _U32.pack(1),
             bytes((level, 0, 0, 0)), _key(name), _string(message), _key(hardware_id), _U32.pack(len(values))]
    parts += [_key(key) + _string(value) for key, value in values.items()]
    return b"".join(parts)


class _Reader:
    def __init__(self, data: bytes) -> None:
        self.data, self.pos = data, 4

    def u32(self) -> int:
        self.pos += -(self.pos - 4) % 4
        (value,) = _U32.unpack_from(self.data, self.pos)
        self.pos += 4
        return value

    def string(self) -> str:
        size = self.u32()
        text = self.data[self.pos:self.pos + size - 1].decode()
        self.pos += size
        return text


def read_statuses(data: bytes) -> tuple[int, list[Status]]:
    """(the header stamp [ns], the statuses) of a ``DiagnosticArray`` in CDR bytes."""
    if data[:2] != CDR_LE:
        msg = deserialize_message(data, DiagnosticArray)
        stamp = msg.header.stamp
        return stamp.sec * _NS_PER_S + stamp.nanosec, [
            Status(s.name, s.level[0] if isinstance(s.level, bytes) else int(s.level), s.message,
                   {kv.key: kv.value for kv in s.values}) for s in msg.status]
    sec, nanosec = _STAMP.unpack_from(data, 4)
    reader = _Reader(data)
    reader.pos = 12
    reader.string()  # frame_id
    statuses = []
    for _ in range(reader.u32()):
        level = data[reader.pos]
        reader.pos += 1
        name, message = reader.string(), reader.string()
        reader.string()  # hardware_id
        values = {}
        for _ in range(reader.u32()):
            key = reader.string()
            values[key] = reader.string()
        statuses.append(Status(name, level, message, values))
    return sec * _NS_PER_S + nanosec, statuses
