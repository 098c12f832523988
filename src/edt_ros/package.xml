<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>edt_ros</name>
  <version>0.1.0</version>
  <description>ROS plumbing shared by every node of the electrodynamic-tether orbit transfer: topic names and QoS, the executor and node runner, typed parameters, writer-pinned subscriptions, raw CDR field reads.</description>
  <maintainer email="dev@example.com">EDT developers</maintainer>
  <license>Apache-2.0</license>

  <!-- Above edt_core and the messages only: it imports no edt_sim, edt_guidance or
       edt_tools (tests/static/test_package_layers.py), so that those can depend on it. -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>edt_msgs</exec_depend>
  <exec_depend>edt_core</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
