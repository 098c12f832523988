"""Where DDS may reach: this machine only, by one of the two rules every process runs under.

- In a **private network namespace** whose only interface is ``lo`` (``ros2_ws/isolated.sh``,
  which ``edt transfer``, ``make demo`` and ``make test`` run under), the discovery range is
  ``SUBNET``: rmw_fastrtps then adds no transport of its own, and the Fast DDS profile's
  loopback-only UDPv4 transport (``edt_tools/config/fastdds_profile.xml``) is the participant's
  only one, so every DDS socket is bound to 127.0.0.1.
- **Anywhere else**, ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``; rmw_fastrtps then appends a
  UDPv4 transport with no allowlist, whose two send sockets are on 0.0.0.0 and the machine's
  address (docs/faults.md).

The same rule as ``ros2_ws/discovery_range.sh`` (env.sh, isolated.sh), for the processes Python
starts.
"""

import os
import socket
import sys
from pathlib import Path

DISCOVERY_RANGE_ENV = "ROS_AUTOMATIC_DISCOVERY_RANGE"


def private_network() -> bool:
    """True in a network namespace whose only interface is ``lo``."""
    return [name for _, name in socket.if_nameindex()] == ["lo"]


def discovery_range() -> str:
    """``SUBNET`` in a private network namespace, ``LOCALHOST`` anywhere else."""
    return "SUBNET" if private_network() else "LOCALHOST"


def with_discovery_range(env: dict[str, str]) -> dict[str, str]:
    """``env`` with :data:`DISCOVERY_RANGE_ENV` set by :func:`discovery_range`."""
    return dict(env, **{DISCOVERY_RANGE_ENV: discovery_range()})


NETWORKS = ("private", "host")
"""``edt transfer --network``: a private network namespace (default), or the host's network."""

ISOLATION_TRIED_ENV = "EDT_ISOLATION_TRIED"
"""Set on the way into ``ros2_ws/isolated.sh``, so that a machine which allows no namespace
(isolated.sh then runs the command on the host's network) does not loop."""


def isolation_command(argv: list[str], network: str, env: dict[str, str]) -> list[str] | None:
    """The command that runs ``python -m edt_tools argv`` again under ``ros2_ws/isolated.sh``, or
    None where it runs as it is: ``network`` is ``host``, this is a private network namespace
    already, isolation was tried, or there is no workspace (``EDT_ROS2_WS``, set by env.sh)."""
    if network not in NETWORKS:
        raise ValueError(f"--network: must be one of {', '.join(NETWORKS)}, got {network!r}")
    script = Path(env.get("EDT_ROS2_WS", "")) / "isolated.sh"
    if network == "host" or private_network() or env.get(ISOLATION_TRIED_ENV) or not script.is_file():
        return None
    return ["bash", str(script), sys.executable, "-m", "edt_tools", *argv]


def enter_private_network(argv: list[str], network: str) -> None:
    """Replace this process by itself in a private network namespace (:func:`isolation_command`);
    return at once where it runs as it is. Call it before any rclpy context exists."""
    command = isolation_command(argv, network, dict(os.environ))
    if command is None:
        return
    os.environ[ISOLATION_TRIED_ENV] = "1"
    sys.stdout.flush()
    sys.stderr.flush()
    os.execvp(command[0], command)
