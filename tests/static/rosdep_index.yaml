# What rosdep can resolve for the edt package.xml keys on the image's platform (ROS 2 Kilted,
# Ubuntu 24.04 noble), vendored because the test cannot download the index.
#
# system_keys: verbatim excerpts (the debian and ubuntu rules) of the official rosdep index,
#   https://github.com/ros/rosdistro rosdep/python.yaml at commit
#   000730dc5f916eb05b15d3f183bd1c17bf1b4722. Keys absent from that file (checked in the same
#   version: no rosbags or ppigrf key at all, no python3-numba-pip) are listed under absent_upstream.
# ros_packages: ROS packages released for Kilted, i.e. named in a release "packages" list (or as
#   a single-package repository) of https://github.com/ros/rosdistro kilted/distribution.yaml
#   (checked there: ament_cmake, ament_index_python, launch_ros, ros2launch); the others are the
#   ROS 2 core packages of the ros_core and ros_base variants (REP 2001) that the
#   ros:kilted-ros-base image ships.
# Update this file when a package.xml gains a key (the test says which key is unknown).
system_keys:
  python3-matplotlib:
    debian: [python3-matplotlib]
    ubuntu: [python3-matplotlib]
  python3-numba:
    debian: [python3-numba]
    ubuntu:
      bionic: [python3-numba]
      focal: [python3-numba]
  python3-numpy:
    debian: [python3-numpy]
    ubuntu: [python3-numpy]
  python3-pytest:
    debian: [python3-pytest]
    ubuntu: [python3-pytest]
  python3-scipy:
    debian: [python3-scipy]
    ubuntu: [python3-scipy]
  python3-yaml:
    debian: [python3-yaml]
    ubuntu: [python3-yaml]
absent_upstream: [python3-numba-pip, python3-ppigrf, python3-ppigrf-pip, python3-rosbags,
                  python3-rosbags-pip, python3-distributed-pip, python3-pyarrow-pip,
                  python3-pyiri-pip, python3-pymsis-pip]
ros_packages:
  - action_msgs
  - ament_cmake
  - ament_index_python
  - builtin_interfaces
  - diagnostic_msgs
  - launch
  - launch_ros
  - lifecycle_msgs
  - rcl_interfaces
  - rclpy
  - ros2bag
  - ros2launch
  - rosbag2_storage_mcap
  - rosgraph_msgs
  - rosidl_default_generators
  - rosidl_default_runtime
  - std_msgs
