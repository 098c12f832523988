"""The writer pinning of edt_ros.trusted_publishers, in-process: foreign writers, an impostor with
the expected node's name, and re-pinning when the pinned writer leaves (a restarted node)."""

from edt_ros.ros_common import CURRENT_TOPIC, STEP_QOS
from edt_ros.trusted_publishers import trusted_subscription
from in_process import InProcess

from edt_msgs.msg import TetherCurrent


def test_pinned_writer_only_then_the_next_writer_of_the_node_once_the_pinned_one_left() -> None:
    here = InProcess()
    try:
        reader = here.node("plant")
        got: list[int] = []
        _, pin = trusted_subscription(reader, TetherCurrent, CURRENT_TOPIC, STEP_QOS, "current_controller",
                                      lambda msg: got.append(msg.step))
        first = here.node("current_controller").create_publisher(TetherCurrent, CURRENT_TOPIC, STEP_QOS)
        rogue = here.node("rogue").create_publisher(TetherCurrent, CURRENT_TOPIC, STEP_QOS)
        here.spin_until(lambda: first.get_subscription_count() and rogue.get_subscription_count(), 10.0,
                        "the writers to match")
        first.publish(TetherCurrent(step=1))
        here.spin_until(lambda: got == [1], 10.0, "the controller's command")
        rogue.publish(TetherCurrent(step=2))
        here.spin_until(lambda: pin.rejected == 1, 10.0, "the rogue's command to be counted")
        first.publish(TetherCurrent(step=3))
        here.spin_until(lambda: got == [1, 3], 10.0, "the controller's next command")

        # a second writer of the expected node while the pinned one lives: held, not delivered
        impostor_node = here.node("current_controller")
        second = impostor_node.create_publisher(TetherCurrent, CURRENT_TOPIC, STEP_QOS)
        here.spin_until(lambda: second.get_subscription_count(), 10.0, "the second writer to match")
        second.publish(TetherCurrent(step=4))
        here.spin_until(lambda: len(pin.held) == 1, 10.0, "the second writer's command to be held")
        here.spin_for(0.3)
        assert got == [1, 3] and pin.rejected == 1, (got, pin.rejected)

        # the pinned writer leaves (its node restarted): the held command is delivered
        for node in here.nodes:
            if node.get_name() == "current_controller" and node is not impostor_node:
                node.destroy_publisher(first)
        here.spin_until(lambda: got == [1, 3, 4], 10.0, "the new writer to be pinned")
        rogue.publish(TetherCurrent(step=5))
        second.publish(TetherCurrent(step=6))
        here.spin_until(lambda: got == [1, 3, 4, 6] and pin.rejected == 2, 10.0, "the new writer only")
        assert not pin.held
    finally:
        here.close()
