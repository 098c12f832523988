"""A second process on a running graph: every ``OrbitalElements`` of ``<namespace>/elements``.

It subscribes raw with the graph's QoS, creates READY_FILE once its subscription exists, and on
SIGTERM writes what it took to OUT_FILE (each message's CDR bytes after a 4-byte little-endian
length) and exits 0. The domain comes from ROS_DOMAIN_ID.

Run: ``python elements_listener.py NAMESPACE OUT_FILE READY_FILE``.
"""

import signal
import struct
import sys
import threading
from pathlib import Path

import rclpy
from edt_ros.ros_common import ELEMENTS_TOPIC, STEP_QOS, PolledGroup, polled_callback, take_all
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from edt_msgs.msg import OrbitalElements

POLL_PERIOD_S = 0.01


def main() -> int:
    namespace, out_path, ready_path = sys.argv[1:4]
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda _signum, _frame: stop.set())
    # a tool outside the graph's namespace (edt transfer refuses a namespace that has nodes in it)
    node = Node("elements_listener")
    topic = f"{namespace.rstrip('/')}/{ELEMENTS_TOPIC}"
    sub = node.create_subscription(OrbitalElements, topic, polled_callback, STEP_QOS, raw=True,
                                   callback_group=PolledGroup())
    Path(ready_path).touch()
    taken: list[bytes] = []
    while not stop.wait(POLL_PERIOD_S):
        taken.extend(take_all(sub))
    taken.extend(take_all(sub))
    Path(out_path).write_bytes(b"".join(struct.pack("<I", len(m)) + m for m in taken))
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


def read_messages(path: Path) -> list[bytes]:
    """The CDR messages of a file written by this listener, in the order taken."""
    data = path.read_bytes()
    out, pos = [], 0
    while pos < len(data):
        (size,) = struct.unpack_from("<I", data, pos)
        out.append(data[pos + 4:pos + 4 + size])
        pos += 4 + size
    return out


if __name__ == "__main__":
    raise SystemExit(main())
