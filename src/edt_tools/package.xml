<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>edt_tools</name>
  <version>0.1.0</version>
  <description>Scenario, recording and analysis tools of the electrodynamic-tether orbit transfer.</description>
  <maintainer email="dev@example.com">EDT developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>edt_msgs</exec_depend>
  <exec_depend>edt_core</exec_depend>
  <exec_depend>edt_ros</exec_depend>
  <exec_depend>edt_sim</exec_depend>
  <exec_depend>edt_guidance</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>action_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-numba-pip</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <!-- dask[distributed] (the campaign engine) and pyarrow (its Parquet results): pip keys defined
       in docker/rosdep.yaml, at the versions of requirements.txt (dask and distributed must match). -->
  <exec_depend>python3-distributed-pip</exec_depend>
  <exec_depend>python3-pyarrow-pip</exec_depend>
  <!-- rosbags (bag writer of the recorder, bag reader of edt report) is not in the upstream
       rosdep index (rosdistro rosdep/python.yaml has no rosbags key); this pip key is defined in
       docker/rosdep.yaml (debian/ubuntu: pip: [rosbags]), registered by the Dockerfile. -->
  <exec_depend>python3-rosbags-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
