"""``ros2_ws/isolated.sh`` and ``edt transfer --network``: the graph in a private network namespace.

From a namespace that has an interface besides ``lo`` (a veth pair, made in a scratch namespace
so that the machine's own network is never touched), isolated.sh must run its command in a new
namespace whose only interface is ``lo``, up, with the discovery range SUBNET, in the same process
(unshare execs it, so signals reach the command). In such a namespace already, it must run the
command there (no nested namespace). Where ``unshare`` is refused, it must run the command where
it is under LOCALHOST and say so in one line. :func:`isolation_command` decides when
``edt transfer`` re-runs itself under isolated.sh.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from edt_tools.graph import dds_network

ROOT = Path(__file__).resolve().parents[2]
ISOLATED = ROOT / "ros2_ws" / "isolated.sh"
PROBE = ("import json, os, socket, fcntl, struct; "
         "s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM); "
         "flags = struct.unpack('16sH14x', fcntl.ioctl(s, 0x8913, struct.pack('16sH14x', b'lo', 0)))[1]; "
         "print(json.dumps({'interfaces': [n for _, n in socket.if_nameindex()], 'lo_up': bool(flags & 1), "
         "'range': os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE'), 'pid': os.getpid(), "
         "'netns': os.readlink('/proc/self/ns/net')}))")
SCRATCH = ["unshare", "--net"] if os.geteuid() == 0 else ["unshare", "--user", "--map-root-user", "--net"]


def probe(shell: str) -> tuple[dict, int]:
    proc = subprocess.Popen([*SCRATCH, "--", "bash", "-c", shell], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True,
                            env=dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST"))
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, err
    return json.loads(out.splitlines()[-1]), proc.pid


def test_from_a_namespace_with_another_interface_it_makes_one_with_only_loopback_up() -> None:
    seen, pid = probe("ip link add edt_v0 type veth peer name edt_v1 && "
                      f"exec bash {ISOLATED} {sys.executable} -c \"{PROBE}\"")
    assert seen["interfaces"] == ["lo"], seen
    assert seen["lo_up"] and seen["range"] == "SUBNET", seen
    assert seen["pid"] == pid, "isolated.sh must exec the command, not run it as a child"


def test_in_a_private_namespace_already_the_namespace_is_kept() -> None:
    shell = (f"ip link set lo up && readlink /proc/self/ns/net && "
             f"bash {ISOLATED} {sys.executable} -c \"{PROBE}\"")
    proc = subprocess.run([*SCRATCH, "--", "bash", "-c", shell], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    outer, inner = proc.stdout.splitlines()
    seen = json.loads(inner)
    assert seen["netns"] == outer and seen["range"] == "SUBNET", (outer, seen)


def with_stand_in_unshare(tmp_path: Path, script: str, outer_range: str) -> subprocess.CompletedProcess:
    """isolated.sh from a scratch namespace with a veth pair, a stand-in ``unshare`` (``script``)
    first on PATH; stdout: the scratch namespace, then the probe's JSON."""
    fake = tmp_path / "bin"
    fake.mkdir()
    (fake / "unshare").write_text(script)
    (fake / "unshare").chmod(0o755)
    shell = (f"ip link add edt_v0 type veth peer name edt_v1 && readlink /proc/self/ns/net && "
             f"PATH={fake}:$PATH exec bash {ISOLATED} {sys.executable} -c \"{PROBE}\"")
    proc = subprocess.run([*SCRATCH, "--", "bash", "-c", shell], capture_output=True, text=True, timeout=60,
                          env=dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE=outer_range))
    assert proc.returncode == 0, proc.stderr
    return proc


def test_where_no_namespace_is_allowed_it_runs_the_command_under_localhost(tmp_path: Path) -> None:
    """An ``unshare`` that is refused (a stand-in first on PATH, as on a machine that allows no user
    namespaces): one line on stderr, and the command runs where it is, under LOCALHOST."""
    proc = with_stand_in_unshare(tmp_path, "#!/bin/sh\necho 'unshare: Operation not permitted' >&2\nexit 1\n",
                                 "SUBNET")
    outer, inner = proc.stdout.splitlines()
    seen = json.loads(inner)
    assert seen["netns"] == outer and seen["range"] == "LOCALHOST", (outer, seen)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "no private network namespace" in lines[0], proc.stderr


def test_a_namespace_whose_lo_cannot_be_brought_up_is_passed_over_for_the_user_namespace_form(
        tmp_path: Path) -> None:
    """As root in a container with SYS_ADMIN and without NET_ADMIN: ``unshare --net`` is allowed,
    bringing the new namespace's ``lo`` up is not (a stand-in ``unshare`` drops NET_ADMIN from what
    ``--net`` runs). The probe must catch it and the user-namespace form run the command, with
    only ``lo``, up, and nothing said."""
    proc = with_stand_in_unshare(tmp_path, (
        "#!/bin/sh\n"
        'if [ "$1" = --net ]; then\n'
        '  shift; [ "$1" = -- ] && shift\n'
        '  exec /usr/bin/unshare --net -- setpriv --bounding-set -net_admin --inh-caps -net_admin -- "$@"\n'
        "fi\n"
        'exec /usr/bin/unshare "$@"\n'), "LOCALHOST")
    seen = json.loads(proc.stdout.splitlines()[-1])
    assert seen["interfaces"] == ["lo"] and seen["lo_up"] and seen["range"] == "SUBNET", seen
    assert proc.stderr == "", proc.stderr


def test_a_command_is_required() -> None:
    proc = subprocess.run(["bash", str(ISOLATED)], capture_output=True, text=True, timeout=30)
    assert proc.returncode == 2 and "usage" in proc.stderr


@pytest.mark.parametrize(("network", "private", "tried", "expected"), [
    ("private", False, False, True),   # the host's network: run again under isolated.sh
    ("private", True, False, False),   # a private namespace already
    ("private", False, True, False),   # isolated.sh allowed no namespace: do not loop
    ("host", False, False, False),     # asked for the host's network
])
def test_isolation_command(monkeypatch, network: str, private: bool, tried: bool, expected: bool) -> None:
    monkeypatch.setattr(dds_network, "private_network", lambda: private)
    env = {"EDT_ROS2_WS": str(ROOT / "ros2_ws")}
    if tried:
        env[dds_network.ISOLATION_TRIED_ENV] = "1"
    command = dds_network.isolation_command(["transfer", "--scenario", "landsat"], network, env)
    case = f"{network} private={private} tried={tried}"
    if expected:
        assert command == ["bash", str(ISOLATED), sys.executable, "-m", "edt_tools",
                           "transfer", "--scenario", "landsat"], case
    else:
        assert command is None, case


def test_isolation_command_refuses_an_unknown_network() -> None:
    with pytest.raises(ValueError, match="--network: must be one of private, host, got 'lan'"):
        dds_network.isolation_command([], "lan", {})
