# The local flavour of compose.yaml: the same services, the image localhost/edt:local (Debian 12
# base, the ROS 2 PyPI wheels; docker/local/build.sh builds it), for podman-compose on machines
# with no ROS image registry. That image has no ros2 CLI and no rosbag2: each service starts its
# executable by its installed path, and the recorder is the project's own (the one `edt transfer`
# uses; it writes the bag folder EDT_BAG_NAME under EDT_BAGS). `make container-demo` runs
#   podman-compose -f docker/compose.yaml -f docker/compose.local.yaml up
# under ros2_ws/isolated.sh (docker/local/fly.sh), so host networking is a private network
# namespace with only loopback; docker/local/containers.conf puts every container in one IPC
# namespace (podman-compose ignores ipc:).
x-local: &local
  image: localhost/edt:local

services:
  plant:
    <<: *local
    entrypoint: [/entrypoint.sh, /ws/install/edt_sim/lib/edt_sim/plant]

  guidance:
    <<: *local
    entrypoint: [/entrypoint.sh, /ws/install/edt_guidance/lib/edt_guidance/guidance]

  current_controller:
    <<: *local
    entrypoint: [/entrypoint.sh, /ws/install/edt_guidance/lib/edt_guidance/current_controller]

  recorder:
    <<: *local
    entrypoint: [/entrypoint.sh, /ws/install/edt_tools/lib/edt_tools/recorder]
    command: [--ros-args, -r, "__ns:=/edt", -p, "bag_path:=/bags/${EDT_BAG_NAME:-bag}"]

  lifecycle_manager:
    <<: *local
    entrypoint: [/entrypoint.sh, /ws/install/edt_tools/lib/edt_tools/lifecycle_manager]

  goal:
    <<: *local
    entrypoint: [/entrypoint.sh, /ws/install/edt_tools/lib/edt_tools/send_goal]

  report:
    <<: *local
    entrypoint: [/entrypoint.sh, /ws/install/edt_tools/lib/edt_tools/report]
