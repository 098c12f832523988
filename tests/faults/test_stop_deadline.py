"""A node process ends at most ``STOP_DEADLINE_S`` after SIGTERM, even stuck (edt_ros.ros_common).

``stop_on_signals`` is what every node process (run_node, the recorder, the composed graph)
installs. A process that asked to stop but never gets there (here: a busy loop after the stop
event, as a node blocked in the middleware would be) must be ended by the kernel's SIGALRM at the
deadline; one that stops in time exits as it chose. The deadline is set to 1 s for the test.
"""

import signal
import subprocess
import sys

import pytest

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
