<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>edt_core</name>
  <version>0.1.0</version>
  <description>The ROS-free core of the electrodynamic-tether orbit transfer: edt_core.physics (orbit, gravity, geomagnetic field, tether circuit, the plant and its integrator, the navigation sensor) and edt_core.guidance (the paper's current law and segment schemes, the environment-aware and costate guidance, estimation, the Guidance interface and the CurrentController), on bare floats.</description>
  <maintainer email="dev@example.com">EDT developers</maintainer>
  <license>Apache-2.0</license>

  <!-- The bottom layer: no ROS at all (tests/static/test_package_layers.py). -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-numba-pip</exec_depend>
  <exec_depend>python3-ppigrf-pip</exec_depend>
  <exec_depend>python3-pyiri-pip</exec_depend>
  <exec_depend>python3-pymsis-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
