# syntax=docker/dockerfile:1
# edt in a container: ROS 2 Kilted (Ubuntu 24.04 noble), the workspace colcon-built in /ws.
# Build from the repository root (the compose file does this):
#   docker build -f docker/Dockerfile -t edt:kilted .
# Then e.g.: docker run --rm --network host edt:kilted ros2 launch edt_bringup transfer.launch.py
# The base tag is pinned to the distribution and the Ubuntu release; pin a digest
# (ros:kilted-ros-base-noble@sha256:...) for bit-for-bit rebuilds.
FROM ros:kilted-ros-base-noble

SHELL ["/bin/bash", "-o", "pipefail", "-c"]
ENV DEBIAN_FRONTEND=noninteractive

# rosdep rules for the dependencies the upstream rosdep index cannot resolve on noble
# (python3-numba-pip, python3-ppigrf-pip, python3-rosbags-pip: installed with pip), registered as
# a rosdep source.
COPY docker/rosdep.yaml /etc/ros/rosdep/edt.yaml
RUN echo "yaml file:///etc/ros/rosdep/edt.yaml" > /etc/ros/rosdep/sources.list.d/50-edt.list

WORKDIR /ws
# The package manifests first: the dependency layer is rebuilt only when a package.xml changes.
COPY src/edt_msgs/package.xml src/edt_msgs/package.xml
COPY src/edt_core/package.xml src/edt_core/package.xml
COPY src/edt_ros/package.xml src/edt_ros/package.xml
COPY src/edt_sim/package.xml src/edt_sim/package.xml
COPY src/edt_guidance/package.xml src/edt_guidance/package.xml
COPY src/edt_tools/package.xml src/edt_tools/package.xml
COPY src/edt_bringup/package.xml src/edt_bringup/package.xml

# Every dependency declared in the package.xml files, resolved by rosdep (apt, and pip for the
# pip keys; PIP_BREAK_SYSTEM_PACKAGES lets pip install next to the apt Python packages, PEP 668).
# Versions follow the pinned base image and the ROS/Ubuntu archives at build time.
# hadolint ignore=DL3008
RUN apt-get update \
 && apt-get install -y --no-install-recommends python3-pip \
 && rosdep update --rosdistro "${ROS_DISTRO}" \
 && PIP_BREAK_SYSTEM_PACKAGES=1 rosdep install --from-paths src --ignore-src --rosdistro "${ROS_DISTRO}" \
      --default-yes \
 && rm -rf /var/lib/apt/lists/* /root/.cache/pip

COPY src/ src/
RUN . "/opt/ros/${ROS_DISTRO}/setup.sh" \
 && colcon build --event-handlers console_cohesion+ \
      --cmake-args -DBUILD_TESTING=OFF -DCMAKE_BUILD_TYPE=Release \
 && rm -rf build log

# Smoke test of the image and numba warm-up: fly a short transfer in-process, which also compiles
# the plant's kernels into the image's cache (otherwise every container start compiles them).
RUN . "/opt/ros/${ROS_DISTRO}/setup.sh" \
 && . /ws/install/setup.sh \
 && python3 -m edt_tools simulate --scenario orbit_raising --segments 1 --control-period 600

# The network rule of the project: DDS discovery stays on the host (the compose file runs every
# service with host networking, so the nodes of all containers meet on the loopback interface).
ENV ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST \
    FASTDDS_BUILTIN_TRANSPORTS=UDPv4 \
    RMW_IMPLEMENTATION=rmw_fastrtps_cpp \
    ROS_HOME=/tmp/ros \
    ROS_LOG_DIR=/tmp/ros/log \
    MPLBACKEND=Agg

COPY --chmod=0755 docker/entrypoint.sh /entrypoint.sh
ENTRYPOINT ["/entrypoint.sh"]
CMD ["bash"]
