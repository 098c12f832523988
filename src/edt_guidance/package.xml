<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>edt_guidance</name>
  <version>0.1.0</version>
  <description>Guidance and tether-current controller nodes of the electrodynamic-tether orbit transfer.</description>
  <maintainer email="dev@example.com">EDT developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>edt_msgs</exec_depend>
  <exec_depend>edt_core</exec_depend>
  <exec_depend>edt_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-numba-pip</exec_depend>
  <exec_depend>python3-scipy</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
