"""DDS stays on loopback: every socket of the graph's nodes is bound to 127.0.0.1.

The tests run in a private network namespace with only loopback (``make test`` runs pytest under
``ros2_ws/isolated.sh``, as ``edt transfer`` runs its graph). There the discovery range is SUBNET
(:mod:`edt_tools.graph.dds_network`) and the installed Fast DDS profile's UDPv4 transport, with
the interface allowlist 127.0.0.1 and unicast discovery to 127.0.0.1, is each participant's only
transport. The graph's real executables (recorder, guidance, current_controller, plant) are
started; once the test's own node has discovered each of them, each process's sockets are read
from /proc (``/proc/<pid>/fd`` -> ``/proc/<pid>/net/{udp,tcp}{,6}``).

On main (23e32a3) every node had its discovery and data sockets on 0.0.0.0 and one on the
machine's address; under LOCALHOST discovery on the host's network (where no namespace is
allowed) rmw_fastrtps adds a UDPv4 transport of its own whose two send sockets are on 0.0.0.0
and the machine's address (docs/faults.md). Here: every socket on 127.0.0.1, none on a multicast
group, no TCP socket at all. ``test_isolated_sh`` shows that isolated.sh makes such a namespace
from one that has another interface.
"""

import ipaddress
import json
import os
import socket
from pathlib import Path

import pytest
from edt_tools.graph.dds_network import private_network
from fault_graph import LiveGraph, short_scenario

NODES = ("recorder", "guidance", "current_controller", "plant")
TOPIC_OF = {"recorder": ("elements", "subscriptions"), "guidance": ("current_law", "publishers"),
            "current_controller": ("tether_current", "publishers"), "plant": ("elements", "publishers")}
"""An endpoint of each node the test's node sees once it discovered that node."""


def socket_inodes(pid: int) -> set[str]:
    inodes = set()
    for fd in os.listdir(f"/proc/{pid}/fd"):
        try:
            target = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:  # closed meanwhile
            continue
        if target.startswith("socket:["):
            inodes.add(target[len("socket:["):-1])
    return inodes


def _address(hex_address: str) -> str:
    raw = bytes.fromhex(hex_address)
    if len(raw) == 4:
        return socket.inet_ntop(socket.AF_INET, raw[::-1])
    return socket.inet_ntop(socket.AF_INET6, b"".join(raw[k:k + 4][::-1] for k in range(0, 16, 4)))


def process_sockets(pid: int) -> list[tuple[str, str, int]]:
    """(protocol, local address, local port) of every IP socket of process ``pid``."""
    inodes = socket_inodes(pid)
    out = []
    for proto in ("udp", "udp6", "tcp", "tcp6"):
        for line in Path(f"/proc/{pid}/net/{proto}").read_text().splitlines()[1:]:
            fields = line.split()
            if fields[9] in inodes:
                address, port = fields[1].rsplit(":", 1)
                out.append((proto, _address(address), int(port, 16)))
    return out


def is_loopback(address: str) -> bool:
    return ipaddress.ip_address(address).is_loopback


@pytest.fixture(scope="module")
def sockets(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[tuple[str, str, int]]]:
    assert private_network(), ("the tests run in a private network namespace (make test: "
                               "ros2_ws/isolated.sh); here the interfaces are "
                               f"{[name for _, name in socket.if_nameindex()]}")
    tmp = tmp_path_factory.mktemp("loopback")
    with LiveGraph(tmp, short_scenario(), names=NODES) as g:
        for name, (topic, kind) in TOPIC_OF.items():
            query = getattr(g.node, f"get_{kind}_info_by_topic")
            g.spin_until(lambda topic=topic, query=query, name=name: any(
                info.node_name == name for info in query(f"{g.namespace}/{topic}")),
                30.0, f"the test's node to discover {name}")
        found = {name: process_sockets(g.pid(name)) for name in NODES}
        codes = g.close()
    assert all(code == 0 for code in codes.values()), codes
    out = Path(__file__).resolve().parents[2] / "out" / "faults"
    out.mkdir(parents=True, exist_ok=True)
    (out / "measured_loopback_sockets.json").write_text(json.dumps(found, indent=1) + "\n")
    return found


@pytest.mark.parametrize("name", NODES)
def test_every_socket_is_on_loopback_and_no_tcp(sockets, name: str) -> None:
    found = sockets[name]
    assert len(found) >= 2, f"{name}: discovery and data sockets expected, got {found}"
    assert not [s for s in found if s[0].startswith("tcp")], f"{name}: TCP sockets {found}"
    assert [s for s in found if not is_loopback(s[1])] == [], f"{name}: {found}"
