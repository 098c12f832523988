<?xml version="1.0" encoding="UTF-8" ?>
<!--
  edt: the Fast DDS profile of every node of the graph (edt transfer, ros2 launch edt_guidance
  transfer.launch.py, docker/compose.yaml), selected with
  FASTDDS_DEFAULT_PROFILES_FILE=<prefix>/share/edt_tools/config/fastdds_profile.xml.
  A participant's lease is 5 s (Fast DDS default 20 s), announced every 0.5 s: a node killed with
  kill -9 is dropped by the others after 5 s, so a restarted node gets the per-step topics again
  (edt_tools/graph_processes.py, docs/faults.md).
-->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <participant profile_name="edt_participant" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>5</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
