#!/bin/bash
# Entry point of the edt image: the ROS underlay and the workspace overlay, then the command.
set -e
# shellcheck disable=SC1090,SC1091
source "/opt/ros/${ROS_DISTRO}/setup.bash"
# shellcheck disable=SC1091
source /ws/install/setup.bash
mkdir -p "${ROS_LOG_DIR:-/tmp/ros/log}"
exec "$@"
