"""A node process ends at most ``STOP_DEADLINE_S`` after SIGTERM, even stuck (edt_ros.ros_common), and
one that the orchestrator stops is aborted at its timeout with its stacks in its log.

``stop_on_signals`` is what every node process (run_node, the recorder, the composed graph)
installs. A process that asked to stop but never gets there (here: a busy loop after the stop
event, as a node blocked in the middleware would be) must be ended by the kernel's SIGALRM at the
deadline; one that stops in time exits as it chose. The deadline is set to 1 s for the test.
"""

import os
import signal
import subprocess
import sys

import pytest
from edt_tools.graph.processes import Graph
from support.polling import wait_for

CHILD = r'''
import sys, time
from edt_ros import ros_common
ros_common.STOP_DEADLINE_S = 1
stop = ros_common.stop_on_signals()
print("ready", flush=True)
while not stop.is_set():
    time.sleep(0.01)
if sys.argv[1] == "stuck":
    while True:
        pass
time.sleep(0.2)
sys.exit(7)
'''


@pytest.mark.parametrize(("behaviour", "signum", "code"), [
    ("stuck", signal.SIGTERM, -signal.SIGALRM),
    ("stuck", signal.SIGINT, -signal.SIGALRM),
    ("prompt", signal.SIGTERM, 7),
])
def test_a_stop_ends_the_process_by_the_deadline(behaviour: str, signum: int, code: int) -> None:
    proc = subprocess.Popen([sys.executable, "-c", CHILD, behaviour], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "ready"
        proc.send_signal(signum)
        assert proc.wait(timeout=30) == code, behaviour
    finally:
        proc.kill()
        proc.wait()


STUCK_NODE = r'''
import time
from edt_ros import ros_common
stop = ros_common.stop_on_signals()
print("ready", flush=True)


def stuck_after_the_stop_signal():
    while True:
        time.sleep(0.01)


while not stop.is_set():
    time.sleep(0.01)
stuck_after_the_stop_signal()
'''


def test_a_node_that_does_not_stop_in_time_is_aborted_with_its_stacks_in_its_log(tmp_path) -> None:
    """``Graph.stop``: SIGINT, then SIGABRT at the timeout (faulthandler writes every thread's
    stack to the node's log: where it was stuck), then SIGKILL only if that does not end it."""
    graph = Graph(log_dir=tmp_path, namespace="/edt_stuck", env=dict(os.environ))
    node = graph.start("stuck", tmp_path / "none.yaml", command=[sys.executable, "-c", STUCK_NODE])
    wait_for(lambda: "ready" in node.log_path.read_text() or not node.alive(), 60.0, "the node to start")
    assert node.alive(), node.log_path.read_text()
    codes = graph.stop(["stuck"], timeout_s=1.0)
    assert codes == {"stuck": -signal.SIGABRT}
    log = node.log_path.read_text()
    assert "Fatal Python error: Aborted" in log and "in stuck_after_the_stop_signal" in log, log
