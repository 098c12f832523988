<?xml version="1.0" encoding="UTF-8" ?>
<!--
  edt: the Fast DDS profile of every node of the graph (edt transfer, ros2 launch edt_bringup
  transfer.launch.py, docker/compose.yaml), selected with
  FASTDDS_DEFAULT_PROFILES_FILE=<prefix>/share/edt_tools/config/fastdds_profile.xml.
  A participant's lease is 5 s (Fast DDS default 20 s), announced every 0.5 s: a node killed with
  kill -9 is dropped by the others after 5 s, so a restarted node gets the per-step topics again
  (edt_tools/graph/processes.py, docs/faults.md).
  Writers: a heartbeat every 0.1 s while a sample is unacknowledged (Fast DDS default 3 s). A node
  that stops waits until its readers acknowledged what it sent (edt_ros.ros_common.flush_publishers),
  and a reader acknowledges a last sample only in answer to a heartbeat: with 3 s, the guidance and
  the controller each waited 1.5-2 s at the end of every transfer; with 0.1 s, under 0.1 s.
  Transport: UDPv4 on the loopback interface only (the Fast DDS 3.x interface allowlist), so that
  every socket DDS receives on is bound to 127.0.0.1, not to 0.0.0.0 or the machine's addresses.
  Discovery: unicast to and from 127.0.0.1 (no multicast locator, so no socket on 239.255.0.1).
  In a private network namespace (ros2_ws/isolated.sh: edt transfer, make test, make demo) the
  discovery range is SUBNET and this is the participant's only transport: every socket is on
  127.0.0.1. Under ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (anywhere else), rmw_fastrtps appends
  its own shared-memory and UDPv4 transports after this one; this one, first, takes every
  receiving locator, and the rmw's UDPv4 is left with two send sockets (docs/faults.md,
  tests/faults/test_loopback_sockets.py).
-->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>edt_udp_loopback</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaces>
          <allowlist>
            <interface name="127.0.0.1" netmask_filtering="OFF"/>
          </allowlist>
        </interfaces>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="edt_participant" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>edt_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <discovery_config>
            <leaseDuration><sec>5</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
    <data_writer profile_name="edt_data_writer" is_default_profile="true">
      <times>
        <heartbeat_period><sec>0</sec><nanosec>100000000</nanosec></heartbeat_period>
      </times>
    </data_writer>
  </profiles>
</dds>
