cmake_minimum_required(VERSION 3.16)
project(edt_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(action_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/OrbitalElements.msg"
  "msg/CurrentLaw.msg"
  "msg/TetherCurrent.msg"
  "msg/LibrationState.msg"
  "action/Transfer.action"
  DEPENDENCIES builtin_interfaces std_msgs action_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
