"""``ros2_ws/isolated.sh`` inside a container of the local image, as root (podman's defaults).

With no capability beyond podman's defaults, with ``--cap-add SYS_ADMIN`` (a network namespace
allowed, bringing its ``lo`` up not: the probe must catch it) and with ``--network none`` (only
loopback already), the command runs in a namespace whose only interface is ``lo``, up, under the
discovery range SUBNET, and isolated.sh says nothing.
"""

import json
import subprocess

import pytest
from compose_flight import PODMAN_ENV
from graph_runner import ROOT

PROBE = ("import json, os, socket, fcntl, struct; "
         "s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM); "
         "flags = struct.unpack('16sH14x', fcntl.ioctl(s, 0x8913, struct.pack('16sH14x', b'lo', 0)))[1]; "
         "print(json.dumps({'interfaces': [n for _, n in socket.if_nameindex()], 'lo_up': bool(flags & 1), "
         "'range': os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE')}))")


@pytest.mark.parametrize("options", [[], ["--cap-add", "SYS_ADMIN"], ["--network", "none"]],
                         ids=["defaults", "SYS_ADMIN", "network-none"])
def test_isolated_sh_gives_the_command_only_loopback_up(options: list[str]) -> None:
    proc = subprocess.run(
        ["podman", "run", "--rm", *options, "-v", f"{ROOT / 'ros2_ws'}:/edt_ws:ro",
         "-e", "ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST", "localhost/edt:local",
         "bash", "/edt_ws/isolated.sh", "python3", "-c", PROBE],
        capture_output=True, text=True, env=PODMAN_ENV, timeout=120)
    assert proc.returncode == 0, proc.stderr
    seen = json.loads(proc.stdout.splitlines()[-1])
    assert seen == {"interfaces": ["lo"], "lo_up": True, "range": "SUBNET"}, (seen, proc.stderr)
    assert "[isolated.sh]" not in proc.stderr, proc.stderr
