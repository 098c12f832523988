"""A rogue node for the fault tests: commands the tether and publishes a law from outside the graph.

Run in the graph's namespace and domain (its own process). It answers every elements message at
once with a ``TetherCurrent`` of ``current_a`` for that very step (the command the plant waits
for), and publishes an active ``CurrentLaw`` of ``law_x1_a`` (X2..X5 zero) with a limit of
``law_limit_a`` starting at the elements' stamp, latched, again every ``law_every_steps`` steps.
On SIGINT it writes how many of each it sent, and the Unix time of its first command, to
``stats_path`` (JSON).
"""

import json
import time
from pathlib import Path

from edt_ros.ros_common import CURRENT_TOPIC, ELEMENTS_TOPIC, LAW_QOS, LAW_TOPIC, STEP_QOS
from helper_node import run_helper
from rclpy.node import Node

from edt_msgs.msg import CurrentLaw, OrbitalElements, TetherCurrent


class RoguePublisher(Node):
    def __init__(self) -> None:
        super().__init__("rogue")
        self.current_a = self.declare_parameter("current_a", -1000.0).value
        self.law_x1_a = self.declare_parameter("law_x1_a", -1e6).value
        self.law_limit_a = self.declare_parameter("law_limit_a", 1e6).value
        self.law_every = self.declare_parameter("law_every_steps", 50).value
        self.stats_path = self.declare_parameter("stats_path", "").value
        self.stats = {"commands": 0, "laws": 0}
        self.current_pub = self.create_publisher(TetherCurrent, CURRENT_TOPIC, STEP_QOS)
        self.law_pub = self.create_publisher(CurrentLaw, LAW_TOPIC, LAW_QOS)
        self.create_subscription(OrbitalElements, ELEMENTS_TOPIC, self.on_elements, STEP_QOS)

    def on_elements(self, msg: OrbitalElements) -> None:
        command = TetherCurrent(step=msg.step, current_a=self.current_a, unclipped_current_a=self.current_a,
                                law_active=True)
        command.header.stamp = msg.header.stamp
        self.current_pub.publish(command)
        self.stats.setdefault("first_unix", time.time())
        self.stats["commands"] += 1
        if msg.step % self.law_every == 0:
            law = CurrentLaw(active=True, segment_index=0, segment_count=1, segment_duration_s=1e9,
                             tof_s=1e9, current_limit_a=self.law_limit_a)
            law.x_a = [self.law_x1_a, 0.0, 0.0, 0.0, 0.0]
            law.header.stamp = law.segment_start = msg.header.stamp
            self.law_pub.publish(law)
            self.stats["laws"] += 1

    def write_stats(self) -> None:
        if self.stats_path:
            Path(self.stats_path).write_text(json.dumps(self.stats))


def main() -> None:
    run_helper(RoguePublisher)


if __name__ == "__main__":
    main()
