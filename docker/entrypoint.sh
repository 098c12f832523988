#!/bin/bash
# Entry point of the edt image: the ROS underlay and the workspace overlay, then the command.
set -e
# shellcheck disable=SC1091
source /opt/edt/ros_env.sh
# shellcheck disable=SC1091
source /ws/install/setup.bash
mkdir -p "${ROS_LOG_DIR:-/tmp/ros/log}"
exec "$@"
