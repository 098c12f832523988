<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>edt_sim</name>
  <version>0.1.0</version>
  <description>Plant simulator node of the electrodynamic-tether orbit transfer.</description>
  <maintainer email="dev@example.com">EDT developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>edt_msgs</exec_depend>
  <exec_depend>edt_core</exec_depend>
  <exec_depend>edt_ros</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <!-- numba compiles the plant's integrator. The upstream key python3-numba has no rule for
       Ubuntu noble (rosdistro rosdep/python.yaml: bionic and focal only), so this pip key is
       defined in docker/rosdep.yaml (debian/ubuntu: pip: [numba]), which the Dockerfile
       registers as a rosdep source. -->
  <exec_depend>python3-numba-pip</exec_depend>
  <!-- ppigrf: the IGRF-14 coefficients of the igrf field model (pulls pandas); no upstream key,
       defined in docker/rosdep.yaml (pip). -->
  <exec_depend>python3-ppigrf-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
