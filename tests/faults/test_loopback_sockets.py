"""DDS stays on loopback: every socket the graph's nodes receive on is bound to 127.0.0.1.

The graph's real executables (recorder, guidance, current_controller, plant) run with the
installed Fast DDS profile (``edt_tools/config/fastdds_profile.xml``: a UDPv4 transport with the
interface allowlist 127.0.0.1) and ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, as ``edt transfer``
starts them. Once the test's own node has discovered each of them (discovery works over loopback),
each process's sockets are read from /proc (``/proc/<pid>/fd`` -> ``/proc/<pid>/net/{udp,tcp}{,6}``).

On main every node had its discovery and data sockets on 0.0.0.0 (and one on the machine's
address). Now every socket on a fixed port (the domain's RTPS ports, discovery's unicast port) is
on 127.0.0.1. The only others are the send sockets of the UDPv4 transport that rmw_fastrtps
appends in LOCALHOST mode (no allowlist: rmw_fastrtps_shared_cpp's participant set-up), on
ephemeral ports: one on 0.0.0.0 and one per other interface address at most; no locator is
announced on them, so no DDS traffic is received there. No TCP socket at all.
"""

import ipaddress
import json
import os
import socket
from pathlib import Path

import pytest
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


def ephemeral_ports() -> range:
    low, high = (int(v) for v in Path("/proc/sys/net/ipv4/ip_local_port_range").read_text().split())
    return range(low, high + 1)


def other_ipv4_addresses() -> set[str]:
    """This machine's IPv4 addresses outside 127/8 (/proc/net/fib_trie's local host routes)."""
    lines = Path("/proc/net/fib_trie").read_text().splitlines()
    return {lines[k - 1].split()[-1] for k, line in enumerate(lines)
            if "/32 host LOCAL" in line and not lines[k - 1].split()[-1].startswith("127.")}


def is_loopback(address: str) -> bool:
    return ipaddress.ip_address(address).is_loopback


@pytest.fixture(scope="module")
def sockets(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[tuple[str, str, int]]]:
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
def test_every_fixed_port_socket_is_on_loopback_and_no_tcp(sockets, name: str) -> None:
    found = sockets[name]
    assert found, f"{name}: no socket found"
    assert not [s for s in found if s[0].startswith("tcp")], f"{name}: TCP sockets {found}"
    ephemeral = ephemeral_ports()
    fixed = [s for s in found if s[2] not in ephemeral]
    assert len(fixed) >= 2, f"{name}: discovery and data ports expected, got {found}"
    assert all(is_loopback(addr) for _proto, addr, _port in fixed), f"{name}: {fixed}"


@pytest.mark.parametrize("name", NODES)
def test_non_loopback_sockets_are_only_the_rmw_transports_send_sockets(sockets, name: str) -> None:
    others = [s for s in sockets[name] if not is_loopback(s[1])]
    ephemeral = ephemeral_ports()
    assert all(port in ephemeral for _proto, _addr, port in others), f"{name}: {others}"
    allowed = {"0.0.0.0"} | other_ipv4_addresses()
    assert {addr for _proto, addr, _port in others} <= allowed, f"{name}: {others}"
    assert len(others) <= len(allowed), f"{name}: one send socket per address at most, got {others}"
