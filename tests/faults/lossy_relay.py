"""A lossy link for the fault tests: relays edt topics and drops a share of the messages.

Each pipe subscribes raw to ``inputs[k]`` and re-publishes the CDR bytes on ``outputs[k]`` with
the node's QoS for per-step topics, dropping each message with probability ``drop_fraction``
(seeded: the same run drops the same messages). Run in the graph's namespace, with the
consumer's input remapped to the output topic (``-r tether_current:=tether_current_lossy``).
On SIGINT it writes the counts of relayed and dropped messages per pipe to ``stats_path`` (JSON).
"""

import json
import random
from pathlib import Path

from edt_ros.ros_common import STEP_QOS
from helper_node import run_helper
from rclpy.node import Node

from edt_msgs.msg import CurrentLaw, OrbitalElements, TetherCurrent

TYPES = {"OrbitalElements": OrbitalElements, "TetherCurrent": TetherCurrent, "CurrentLaw": CurrentLaw}


class LossyRelay(Node):
    def __init__(self) -> None:
        super().__init__("lossy_relay")
        inputs = self.declare_parameter("inputs", ["tether_current"]).value
        outputs = self.declare_parameter("outputs", ["tether_current_lossy"]).value
        types = self.declare_parameter("types", ["TetherCurrent"]).value
        self.drop = self.declare_parameter("drop_fraction", 0.1).value
        self.stats_path = self.declare_parameter("stats_path", "").value
        self.rng = random.Random(self.declare_parameter("seed", 1).value)
        self.stats = {name: {"relayed": 0, "dropped": 0} for name in inputs}
        for name, out_name, type_name in zip(inputs, outputs, types, strict=True):
            msg_type = TYPES[type_name]
            pub = self.create_publisher(msg_type, out_name, STEP_QOS)
            self.create_subscription(msg_type, name, self._relay(pub, self.stats[name]), STEP_QOS, raw=True)

    def _relay(self, pub, stats: dict):
        def relay(data: bytes) -> None:
            if self.rng.random() < self.drop:
                stats["dropped"] += 1
                return
            pub.publish(data)
            stats["relayed"] += 1
        return relay

    def write_stats(self) -> None:
        if self.stats_path:
            Path(self.stats_path).write_text(json.dumps(self.stats))


def main() -> None:
    run_helper(LossyRelay)


if __name__ == "__main__":
    main()
