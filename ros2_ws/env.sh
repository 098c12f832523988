# shellcheck shell=bash
# Source this (bash): `source ros2_ws/env.sh`, after `bash ros2_ws/setup.sh`.
# Puts the ROS 2 venv + the colcon workspace on the environment, with the Python source trees of
# src/edt_core, src/edt_ros, src/edt_sim, src/edt_guidance and src/edt_tools first on PYTHONPATH (edits need no
# rebuild), and DDS discovery confined to this machine.

_edt_ws="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
_edt_root="$(dirname "$_edt_ws")"
_edt_venv="$_edt_ws/.venv"

if [ ! -f "$_edt_ws/install/setup.bash" ] || [ ! -x "$_edt_venv/bin/python" ]; then
  echo "env.sh: workspace not built; run: bash $_edt_ws/setup.sh" >&2
  unset _edt_ws _edt_root _edt_venv
  return 1 2>/dev/null || exit 1
fi

# colcon's scripts are not nounset-clean: relax -u while sourcing them.
_edt_had_u=0
case $- in *u*) _edt_had_u=1; set +u ;; esac
# shellcheck disable=SC1091
source "$_edt_ws/install/setup.bash"

_edt_clean() {  # _edt_clean VAR: drop empty entries (an empty entry means the current directory)
  local var="$1" cur
  cur=":${!var:-}:"
  while [[ $cur == *::* ]]; do cur="${cur//::/:}"; done
  cur="${cur#:}"; cur="${cur%:}"
  printf -v "$var" '%s' "$cur"
}
_edt_prepend() {  # _edt_prepend VAR DIR: put DIR first in VAR, without duplicates
  local var="$1" dir="$2" cur
  _edt_clean "$var"
  cur=":${!var}:"
  cur="${cur//:$dir:/:}"
  cur="${cur#:}"; cur="${cur%:}"
  printf -v "$var" '%s' "$dir${cur:+:$cur}"
  export "${var?}"
}
_edt_append() {  # _edt_append VAR DIR: add DIR at the end of VAR unless present
  local var="$1" dir="$2"
  _edt_clean "$var"
  case ":${!var}:" in *":$dir:"*) ;; *) printf -v "$var" '%s' "${!var:+${!var}:}$dir" ;; esac
  export "${var?}"
}

# The venv is the underlay (ROS packages from the wheels): after the workspace's prefixes.
_edt_append AMENT_PREFIX_PATH "$_edt_venv"
_edt_append CMAKE_PREFIX_PATH "$_edt_venv"
_edt_prepend PATH "$_edt_venv/bin"
export VIRTUAL_ENV="$_edt_venv"

# What the wheels' ros_wheels_bootstrapper.pth would otherwise do by re-exec'ing every Python
# process: the shared-library path of the wheels. Setting it here saves one interpreter start.
for _edt_d in "$_edt_venv"/lib/python3.11/site-packages/ros_*.libs; do
  [ -d "$_edt_d" ] && _edt_append LD_LIBRARY_PATH "$_edt_d"
done
_edt_prepend LD_LIBRARY_PATH "$_edt_venv/lib"
export _ROS_WHEELS_BOOTSTRAP_COMPLETE=1

# Source trees first: edits to the Python packages take effect without a rebuild.
for _edt_p in edt_tools edt_guidance edt_sim edt_ros edt_core; do
  _edt_prepend PYTHONPATH "$_edt_root/src/$_edt_p"
done

# Middleware and network: discovery never leaves the machine.
export RMW_IMPLEMENTATION=rmw_fastrtps_cpp
# LOCALHOST, or SUBNET in a private network namespace with only loopback (ros2_ws/isolated.sh).
ROS_AUTOMATIC_DISCOVERY_RANGE="$(bash "$_edt_ws/discovery_range.sh")"
export ROS_AUTOMATIC_DISCOVERY_RANGE
export FASTDDS_BUILTIN_TRANSPORTS=UDPv4
# edt's Fast DDS profile (loopback-only UDP, 5 s lease) for every process started from here, the
# CLI's own client and the tests' in-process nodes included; the graph's nodes get it anyway.
export FASTDDS_DEFAULT_PROFILES_FILE="${FASTDDS_DEFAULT_PROFILES_FILE:-$_edt_ws/install/edt_tools/share/edt_tools/config/fastdds_profile.xml}"
export ROS_HOME="${ROS_HOME:-$_edt_ws/log/ros_home}"
export ROS_LOG_DIR="${ROS_LOG_DIR:-$_edt_ws/log/ros}"
mkdir -p "$ROS_HOME" "$ROS_LOG_DIR"
export EDT_ROS2_WS="$_edt_ws"

[ "$_edt_had_u" = 1 ] && set -u
unset -f _edt_clean _edt_prepend _edt_append
unset _edt_ws _edt_root _edt_venv _edt_had_u _edt_d _edt_p
