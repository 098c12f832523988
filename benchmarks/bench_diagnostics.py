"""Benchmark of a node's status on /diagnostics: packing it as CDR bytes (``edt_ros.diagnostics_cdr``)
against building the ``DiagnosticArray`` message and serialising it with rclpy, and reading the
statuses back from the bytes against rclpy's deserialisation. The status is the plant's (its
named values as the node gives them).

Run, in a shell that sourced ros2_ws/env.sh: ``python benchmarks/bench_diagnostics.py [--count N]``.
"""

import argparse
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from edt_ros.diagnostics import status_message
from edt_ros.diagnostics_cdr import read_statuses
from rclpy.serialization import deserialize_message, serialize_message

VALUES = {"state": "active", "step": 12345, "sim_time_s": 123450.0, "lockstep_waits": 0,
          "command_timeouts": 0, "republished_steps": 0, "rogue_writers_dropped": 0,
          "rogue_messages_dropped": 0,
          "flown_current_a": 1.23456789, "wall_time_s": "1798187158.805"}


def as_message(stamp_ns: int) -> bytes:
    status = DiagnosticStatus(level=b"\x00", name="/edt/plant", message="stepping", hardware_id="edt",
                              values=[KeyValue(key=k, value=str(v)) for k, v in VALUES.items()])
    array = DiagnosticArray(status=[status])
    array.header.stamp.sec, array.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    return serialize_message(array)


def per_call_us(fn, count: int) -> float:
    t0 = time.perf_counter()
    for k in range(count):
        fn(k)
    return (time.perf_counter() - t0) / count * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=20000)
    args = parser.parse_args()
    data = status_message("/edt/plant", 0, "stepping", VALUES, 10**12)
    rows = [("write: CDR bytes (status_message)",
             per_call_us(lambda k: status_message("/edt/plant", 0, "stepping", VALUES, k), args.count)),
            ("write: message object + serialize_message", per_call_us(as_message, args.count)),
            ("read: read_statuses", per_call_us(lambda k: read_statuses(data), args.count)),
            ("read: deserialize_message", per_call_us(lambda k: deserialize_message(data, DiagnosticArray),
                                                       args.count))]
    for name, us in rows:
        print(f"{name:<45}{us:>8.1f} us")


if __name__ == "__main__":
    main()
