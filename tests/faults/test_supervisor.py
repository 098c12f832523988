"""``edt transfer``'s supervisor with real processes that die at once (no ROS node in them): the
restart budget, the error that names a node it does not restart, and the goal's remaining segments.

The supervisor's rclpy node runs on a private Context in a domain of its own.
"""

import sys
from pathlib import Path

import pytest
from edt_tools.graph.processes import Graph
from edt_tools.graph.supervisor import Supervision, Supervisor
from edt_tools.graph.transfer import graph_environment
from edt_tools.graph.transfer_client import remaining_segments
from edt_tools.graph.transfer_errors import TransferError
from support.ros_domains import unique_domain

from edt_msgs.msg import CurrentLaw

LIMIT_S = 60.0
"""The bound of each wait: a supervisor that does not act ends the wait with False."""


class Notices:
    def __init__(self) -> None:
        self.warnings: list[str] = []

    def warning(self, text: str) -> None:
        self.warnings.append(text)


@pytest.fixture
def ros_node():
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    domain = unique_domain()
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain)
    node = Node("supervisor_test", namespace=f"/edt_sup_{domain}", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    yield node, executor
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=context)


def failing_node(graph: Graph, name: str, tmp: Path) -> None:
    """Start ``name`` as a process that writes one error line and exits with code 3."""
    params = tmp / f"{name}.params.yaml"
    params.write_text("{}\n")
    script = f"print('ERROR {name} broke'); raise SystemExit(3)"
    graph.start(name, params, command=[sys.executable, "-c", script])


def supervisor_of(ros_node, tmp: Path, supervision: Supervision) -> tuple[Supervisor, Notices]:
    node, executor = ros_node
    graph = Graph(log_dir=tmp / "run", namespace=node.get_namespace(), env=graph_environment())
    notices = Notices()
    return Supervisor(node, executor, graph, ("guidance", "plant"), supervision, notices), notices


def test_a_dead_node_is_restarted_up_to_its_budget_then_ends_the_flight_naming_it(ros_node,
                                                                                   tmp_path: Path) -> None:
    supervisor, notices = supervisor_of(ros_node, tmp_path, Supervision(restart=("guidance",),
                                                                         restart_delay_s=0.0, max_restarts=2))
    restarting = []
    guidance = supervisor.graph.nodes
    supervisor.before_restart["guidance"] = lambda: restarting.append(guidance["guidance"].starts)
    try:
        failing_node(supervisor.graph, "guidance", tmp_path)
        with pytest.raises(TransferError) as err:
            supervisor.wait(lambda: False, LIMIT_S)
    finally:
        supervisor.graph.stop_all()
    assert str(err.value) == "node guidance exited with code 3: ERROR guidance broke"
    assert supervisor.restarts == {"guidance": 2}
    assert supervisor.graph.nodes["guidance"].starts == 3
    assert restarting == [1, 2]  # before each new start, with the old process in the graph
    assert notices.warnings == ["node guidance exited with code 3; restarting it in 0 s"] * 2
    assert supervisor.to_bring_up == ["guidance", "guidance"]  # no manager yet: brought up later
    assert f"{supervisor.node.get_namespace()}/guidance" in supervisor.monitor.stale


def test_a_dead_plant_is_not_restarted_and_names_itself(ros_node, tmp_path: Path) -> None:
    supervisor, notices = supervisor_of(ros_node, tmp_path, Supervision())
    try:
        failing_node(supervisor.graph, "plant", tmp_path)
        with pytest.raises(TransferError) as err:
            supervisor.wait(lambda: False, LIMIT_S)
    finally:
        codes = supervisor.shut_down()
    assert str(err.value) == "node plant exited with code 3: ERROR plant broke"
    assert supervisor.restarts == {} and notices.warnings == []
    assert codes == {"plant": 3}
    assert f"{supervisor.node.get_namespace()}/plant" in supervisor.monitor.stale


def law(active: bool, index: int, count: int) -> CurrentLaw:
    return CurrentLaw(active=active, segment_index=index, segment_count=count)


def test_the_goal_sent_again_asks_for_the_interrupted_segment_and_those_after_it() -> None:
    assert remaining_segments([], 5) == 5
    assert remaining_segments([law(True, 0, 5), law(True, 1, 5)], 5) == 4
    assert remaining_segments([law(True, 0, 5), law(True, 4, 5), law(False, 0, 0)], 5) == 1
    # a goal sent again already: its laws count the segments it asked for
    assert remaining_segments([law(True, 2, 5), law(True, 0, 3), law(True, 1, 3)], 5) == 2
