"""The Fast DDS profile of the graph's nodes: one source file, installed with edt_tools.

``edt transfer`` (edt_tools.graph.processes.Graph), ``transfer.launch.py``, docker/compose.yaml and env.sh all
point FASTDDS_DEFAULT_PROFILES_FILE at ``share/edt_tools/config/fastdds_profile.xml``
(test_launch_file.py, test_container.py); this checks the file itself and that no other copy of
its XML exists in the sources; tests/faults/test_loopback_sockets.py checks that Fast DDS loads it
(the nodes' sockets are on loopback).
"""

import xml.etree.ElementTree as ET

from edt_tools.graph.processes import FAST_DDS_PROFILE_FILE, fast_dds_profile
from workspace_layout import ROOT, SRC, share

NS = {"dds": "http://www.eprosima.com"}


def test_the_installed_profile_is_the_source_file() -> None:
    installed = fast_dds_profile()
    assert installed == share("edt_tools", "config", FAST_DDS_PROFILE_FILE)
    assert installed.resolve() == (SRC / "edt_tools" / "config" / FAST_DDS_PROFILE_FILE).resolve()


def test_default_participant_profile_has_a_5_s_lease_announced_every_half_second() -> None:
    root = ET.parse(fast_dds_profile()).getroot()
    participants = root.findall("dds:profiles/dds:participant", NS)
    assert len(participants) == 1 and participants[0].get("is_default_profile") == "true"
    discovery = participants[0].find("dds:rtps/dds:builtin/dds:discovery_config", NS)
    lease = discovery.find("dds:leaseDuration", NS)
    announce = discovery.find("dds:leaseAnnouncement", NS)
    assert int(lease.findtext("dds:sec", namespaces=NS)) == 5 and lease.find("dds:nanosec", NS) is None
    assert int(announce.findtext("dds:sec", namespaces=NS)) == 0
    assert int(announce.findtext("dds:nanosec", namespaces=NS)) == 500_000_000


def test_no_other_copy_of_the_profile_in_the_sources() -> None:
    element = "<" + "leaseDuration>"  # spelled so that this file does not contain it
    copies = [str(path.relative_to(ROOT)) for folder in ("src", "docker", "tests", "benchmarks", "docs")
              for path in (ROOT / folder).rglob("*")
              if path.is_file() and path.suffix in (".py", ".xml", ".yaml", ".yml", ".sh", ".md", "")
              and element in path.read_text(errors="replace")]
    assert copies == [f"src/edt_tools/config/{FAST_DDS_PROFILE_FILE}"], copies


def test_default_participant_uses_only_a_udpv4_transport_allowed_on_loopback() -> None:
    root = ET.parse(fast_dds_profile()).getroot()
    rtps = root.find("dds:profiles/dds:participant/dds:rtps", NS)
    assert rtps.findtext("dds:useBuiltinTransports", namespaces=NS).strip() == "false"
    used = [e.text.strip() for e in rtps.findall("dds:userTransports/dds:transport_id", NS)]
    found = root.findall("dds:profiles/dds:transport_descriptors/dds:transport_descriptor", NS)
    descriptors = {d.findtext("dds:transport_id", namespaces=NS).strip(): d for d in found}
    assert used and set(used) <= set(descriptors), (used, list(descriptors))
    for transport_id in used:
        descriptor = descriptors[transport_id]
        assert descriptor.findtext("dds:type", namespaces=NS).strip() == "UDPv4", transport_id
        interfaces = descriptor.findall("dds:interfaces/dds:allowlist/dds:interface", NS)
        allowed = [i.get("name") for i in interfaces]
        assert allowed == ["127.0.0.1"], (transport_id, allowed)
        assert descriptor.find("dds:interfaceWhiteList", NS) is None, "the Fast DDS 3.x allowlist only"
        # more than the default 4 participants per host reachable through the initial peers
        assert int(descriptor.findtext("dds:maxInitialPeersRange", namespaces=NS)) >= 32


def test_discovery_is_unicast_to_and_from_loopback() -> None:
    """Initial peer and metatraffic unicast locator 127.0.0.1, no multicast locator: with SUBNET
    discovery in a private namespace (edt_tools.graph.dds_network) no socket joins 239.255.0.1."""
    root = ET.parse(fast_dds_profile()).getroot()
    builtin = root.find("dds:profiles/dds:participant/dds:rtps/dds:builtin", NS)
    for element in ("initialPeersList", "metatrafficUnicastLocatorList"):
        found = builtin.findall(f"dds:{element}/dds:locator/dds:udpv4/dds:address", NS)
        addresses = [a.text.strip() for a in found]
        assert addresses == ["127.0.0.1"], (element, addresses)
    assert builtin.find("dds:metatrafficMulticastLocatorList", NS) is None
