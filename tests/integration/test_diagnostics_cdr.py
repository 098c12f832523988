"""A status packed as CDR bytes (``edt_ros.diagnostics_cdr``) is what rclpy's deserialiser reads as
the ``DiagnosticArray``, and the statuses read from bytes equal those of rclpy's serialisation."""

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from edt_ros.diagnostics_cdr import read_statuses, status_cdr
from rclpy.serialization import deserialize_message, serialize_message

VALUES = [{}, {"a": "1", "bcd": "xyz"}, {"state": "active", "kkkkkkk": "\u00e9\u00e9\u00e9"},
          {"x" * n: "y" * m for n in range(1, 6) for m in range(1, 6)}]
MESSAGES = ["", "m", "m\u00e9", "abc", "abcd", "no command for step 340: holding 0 A"]


@pytest.mark.parametrize("values", VALUES, ids=[f"values{len(v)}" for v in VALUES])
@pytest.mark.parametrize("message", MESSAGES, ids=[f"message{len(m)}" for m in MESSAGES])
def test_a_packed_status_is_the_message(values: dict[str, str], message: str) -> None:
    name = "/edt/plant" + message[:3]
    data = status_cdr(name, 2, message, "edt", values, 123_456_789_012)
    msg = deserialize_message(data, DiagnosticArray)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id) == (123, 456_789_012, "")
    assert [(s.name, s.level, s.message, s.hardware_id, [(kv.key, kv.value) for kv in s.values])
            for s in msg.status] == [(name, b"\x02", message, "edt", list(values.items()))]


@pytest.mark.parametrize("values", VALUES, ids=[f"values{len(v)}" for v in VALUES])
def test_statuses_read_from_bytes(values: dict[str, str]) -> None:
    statuses = [DiagnosticStatus(level=bytes([level]), name=name, message=message, hardware_id="hw",
                                 values=[KeyValue(key=k, value=v) for k, v in values.items()])
                for level, name, message in ((0, "/edt/plant", "stepping"), (3, "/g", "ab"), (1, "c", ""))]
    msg = DiagnosticArray(status=statuses)
    msg.header.stamp.sec, msg.header.stamp.nanosec = 7, 5
    msg.header.frame_id = "frame"
    stamp_ns, read = read_statuses(serialize_message(msg))
    assert stamp_ns == 7_000_000_005
    assert [tuple(s) for s in read] == [("/edt/plant", 0, "stepping", values), ("/g", 3, "ab", values),
                                        ("c", 1, "", values)]
