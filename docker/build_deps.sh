#!/usr/bin/env bash
# The build stage's dependencies, from the package.xml files in /ws/src:
#   official image (/opt/ros/$ROS_DISTRO): rosdep installs them, and writes the runtime stage's
#     installs (exec dependencies only) to /opt/edt/runtime_deps.sh;
#   local base: a venv at /opt/edt/venv from the wheelhouse mounted at /wheels, offline.
set -euo pipefail
mkdir -p /opt/edt
if [ -n "${ROS_DISTRO:-}" ] && [ -d "/opt/ros/$ROS_DISTRO" ]; then
  apt-get update
  apt-get install -y --no-install-recommends python3-pip
  rosdep update --rosdistro "$ROS_DISTRO"
  PIP_BREAK_SYSTEM_PACKAGES=1 rosdep install --from-paths src --ignore-src --rosdistro "$ROS_DISTRO" \
    --default-yes
  # rosdep's own commands (sudo dropped: the build runs as root), apt without recommends
  {
    echo 'set -euxo pipefail'
    echo 'export PIP_BREAK_SYSTEM_PACKAGES=1'
    echo 'apt-get update && apt-get install -y --no-install-recommends python3-pip'
    rosdep install --simulate --reinstall --from-paths src --ignore-src --rosdistro "$ROS_DISTRO" \
      --dependency-types exec | sed -n 's/^ *\(sudo -H \)\{0,1\}\(apt-get\|pip3\?\) /\2 /p' \
      | sed 's/^apt-get install /apt-get install --no-install-recommends /'
    echo 'rm -rf /var/lib/apt/lists/* /root/.cache/pip'
  } > /opt/edt/runtime_deps.sh
  rm -rf /var/lib/apt/lists/* /root/.cache/pip
else
  [ -f /wheels/requirements.txt ] || { echo "no wheelhouse at /wheels (docker/local/wheelhouse.sh)" >&2; exit 1; }
  python3 -m venv /opt/edt/venv
  /opt/edt/venv/bin/pip install --disable-pip-version-check --no-input --progress-bar off -q \
    --no-index --find-links /wheels -r /wheels/requirements.txt
  # the wheels' exported CMake files name the wheel builder's Python; point them at this one
  paths="$(/opt/edt/venv/bin/python -c 'import sysconfig; p = sysconfig.get_paths(); print(p["include"], p["purelib"])')"
  read -r include site <<< "$paths"
  grep -l '/opt/python/cp311-cp311' /opt/edt/venv/share/*/cmake/*.cmake | xargs -r sed -i \
    -e "s|/opt/python/cp311-cp311/include/python3.11|$include|g" \
    -e "s|/opt/python/cp311-cp311/lib/python3.11/site-packages|$site|g"
  echo 'echo "runtime: the venv of the build stage"' > /opt/edt/runtime_deps.sh
fi
