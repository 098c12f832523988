# shellcheck shell=bash
# The ROS underlay of the image, for the entry point and the build: the official image's
# /opt/ros/$ROS_DISTRO, or (local flavour) the venv of the ROS 2 PyPI wheels at /opt/edt/venv.
if [ -n "${ROS_DISTRO:-}" ] && [ -f "/opt/ros/$ROS_DISTRO/setup.bash" ]; then
  # shellcheck disable=SC1090
  source "/opt/ros/$ROS_DISTRO/setup.bash"
else
  export VIRTUAL_ENV=/opt/edt/venv
  export PATH="$VIRTUAL_ENV/bin:$PATH"
  export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
  export CMAKE_PREFIX_PATH="$VIRTUAL_ENV${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
  # the wheels' shared libraries (what their bootstrapper would set by re-exec'ing Python)
  for _edt_libs in "$VIRTUAL_ENV"/lib/python3*/site-packages/ros_*.libs "$VIRTUAL_ENV/lib"; do
    [ -d "$_edt_libs" ] && LD_LIBRARY_PATH="$_edt_libs${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
  done
  unset _edt_libs
  export LD_LIBRARY_PATH _ROS_WHEELS_BOOTSTRAP_COMPLETE=1
fi
