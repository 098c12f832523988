<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>edt_bringup</name>
  <version>0.1.0</version>
  <description>Bring-up of the electrodynamic-tether orbit-transfer graph: launch/transfer.launch.py
    starts the plant, guidance, current controller, ros2 bag record and the goal sender with the
    packages' parameter files and edt_tools' Fast DDS profile.</description>
  <maintainer email="dev@example.com">EDT developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>edt_sim</exec_depend>
  <exec_depend>edt_guidance</exec_depend>
  <exec_depend>edt_tools</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>ros2launch</exec_depend>
  <exec_depend>ros2bag</exec_depend>
  <exec_depend>rosbag2_storage_mcap</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
