"""The composed process's last drain: what a node published just before the stop is in the bag.

A node's last status and transition event (its shutdown) are published in the service callback
of the transition, moments before the stop signal; the recorder writes them from callbacks of its
own, which the executor has not run yet. The drain must run them, as well as take the polled
topics.
"""

from pathlib import Path

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from edt_ros.diagnostics import DIAGNOSTICS_TOPIC, OK, status_message
from edt_ros.diagnostics_cdr import read_statuses
from edt_ros.ros_common import fast_executor
from edt_tools.bag_io.recovery import open_reader
from edt_tools.graph.composed import drain
from lifecycle_msgs.msg import State, Transition, TransitionEvent
from rclpy.node import Node
from support.polling import wait_for
from support.ros_domains import unique_domain


def test_the_drain_writes_the_statuses_and_events_the_executor_had_not_run(tmp_path: Path) -> None:
    from edt_tools.graph.recorder_node import RecorderNode

    bag = tmp_path / "bag"
    namespace = f"/edt_drain_{unique_domain()}"
    rclpy.init(args=["--ros-args", "-p", f"bag_path:={bag}", "-r", f"__ns:={namespace}"],
               domain_id=unique_domain())
    try:
        recorder = RecorderNode()
        guidance = Node("guidance", namespace=namespace)
        status = guidance.create_publisher(DiagnosticArray, DIAGNOSTICS_TOPIC, 10)
        events = guidance.create_publisher(TransitionEvent, "guidance/transition_event", 10)
        executor = fast_executor()
        nodes = {"guidance": guidance, "recorder": recorder}
        for node in nodes.values():
            executor.add_node(node)
        wait_for(lambda: status.get_subscription_count() >= 1 and events.get_subscription_count() >= 1,
                 30.0, "the recorder's health subscriptions")
        name = guidance.get_fully_qualified_name()
        status.publish(status_message(name, OK, "shut down", {"state": "finalized"}, 7))
        events.publish(TransitionEvent(
            transition=Transition(id=Transition.TRANSITION_ACTIVE_SHUTDOWN),
            start_state=State(id=State.PRIMARY_STATE_ACTIVE),
            goal_state=State(id=State.PRIMARY_STATE_FINALIZED)))
        drain(executor, nodes)  # no spin in between: the stop came right after the transition
        recorder.close()
    finally:
        rclpy.try_shutdown()
    written: dict[str, list[bytes]] = {}
    with open_reader(bag) as reader:
        for connection, _, data in reader.messages(connections=reader.connections):
            written.setdefault(connection.topic, []).append(bytes(data))
    statuses = [s for data in written.get(DIAGNOSTICS_TOPIC, []) for s in read_statuses(data)[1]]
    assert [(s.name, s.message) for s in statuses] == [(name, "shut down")], statuses
    assert len(written.get(f"{namespace}/guidance/transition_event", [])) == 1, sorted(written)
