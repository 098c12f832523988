# edt in containers: one service per node, ros2 bag record and a one-shot goal sender.
#
#   cd docker && docker compose up --exit-code-from goal
#
# builds the image (docker/Dockerfile, context: the repository root), flies the orbit_raising
# scenario with the shipped parameter files, and records the edt topics to
# docker/recordings/rosbag2_<date>-<time>/ on the host (EDT_BAGS: another host folder). When the goal service exits (with the
# Transfer result code), --exit-code-from stops the other services with SIGINT, which closes the
# bag. Plain `docker compose up` flies the same and keeps the nodes running until Ctrl-C (which
# also closes the bag). Then plot it on the host (`./edt report docker/recordings/<bag>`) or here:
#   docker compose run --rm report /bags/<bag>
#
# Network: host networking and ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, so DDS discovery and
# traffic stay on the host's loopback (the project's network rule); set ROS_DOMAIN_ID to keep
# the graph apart from other ROS 2 graphs on the host. ipc: host, since under LOCALHOST discovery
# rmw_fastrtps adds Fast DDS's shared-memory transport, which needs one /dev/shm for all nodes.
# The local flavour (podman, Debian base, no ros2 CLI) is docker/compose.local.yaml over this
# file: `make container-demo` (docs/container.md). Every service uses edt_tools' Fast DDS
# profile (FASTDDS_DEFAULT_PROFILES_FILE; participant lease 5 s, as under `edt transfer`), so a
# killed and restarted service gets the per-step topics again after 5 s, not the default 20 s.
# EDT_UID/EDT_GID: owner of the bag files (default 1000:1000; e.g. EDT_UID=$(id -u)
# EDT_GID=$(id -g) docker compose up ...).
name: edt

x-edt: &edt
  image: edt:kilted
  build:
    context: ..
    dockerfile: docker/Dockerfile
  network_mode: host
  ipc: host
  init: true
  stop_signal: SIGINT
  stop_grace_period: 30s
  environment: &edt-env
    ROS_DOMAIN_ID: ${ROS_DOMAIN_ID:-0}
    ROS_AUTOMATIC_DISCOVERY_RANGE: LOCALHOST
    FASTDDS_BUILTIN_TRANSPORTS: UDPv4
    RMW_IMPLEMENTATION: rmw_fastrtps_cpp
    FASTDDS_DEFAULT_PROFILES_FILE: /ws/install/edt_tools/share/edt_tools/config/fastdds_profile.xml

services:
  plant:
    <<: *edt
    # expected_subscribers 3: guidance, current_controller and the recorder, so that the first
    # step is published only when the bag records it; /clock every step for ros2 bag record's
    # --use-sim-time receive stamps
    entrypoint: [/entrypoint.sh, ros2, run, edt_sim, plant]
    command: [--ros-args, -r, "__ns:=/edt",
              --params-file, /ws/install/edt_sim/share/edt_sim/config/plant.yaml,
              -p, "expected_subscribers:=3", -p, "clock_period_s:=0.0"]

  guidance:
    <<: *edt
    entrypoint: [/entrypoint.sh, ros2, run, edt_guidance, guidance]
    command: [--ros-args, -r, "__ns:=/edt",
              --params-file, /ws/install/edt_guidance/share/edt_guidance/config/guidance.yaml]

  current_controller:
    <<: *edt
    restart: on-failure  # a killed controller comes back and takes the flight up again
    entrypoint: [/entrypoint.sh, ros2, run, edt_guidance, current_controller]
    command: [--ros-args, -r, "__ns:=/edt",
              --params-file, /ws/install/edt_guidance/share/edt_guidance/config/current_controller.yaml,
              -p, "expected_subscribers:=3"]

  recorder:
    <<: *edt
    user: "${EDT_UID:-1000}:${EDT_GID:-1000}"
    environment:
      <<: *edt-env
      HOME: /tmp
    working_dir: /bags
    volumes:
      - ${EDT_BAGS:-./recordings}:/bags
    command: [ros2, bag, record, -s, mcap, --use-sim-time,
              --qos-profile-overrides-path, /ws/install/edt_tools/share/edt_tools/config/record_qos.yaml,
              --topics, /edt/elements, /edt/tether_current, /edt/current_law, /edt/elements_truth,
              /edt/libration, /diagnostics, /edt/plant/transition_event, /edt/guidance/transition_event,
              /edt/current_controller/transition_event]

  lifecycle_manager:
    <<: *edt
    # the managed nodes start unconfigured: this brings them up through their lifecycle services
    # in one order (guidance, current_controller, plant: lifecycle_manager.BRING_UP_ORDER). It
    # depends on them, so compose stops it first: on SIGINT it deactivates and shuts the nodes
    # down in the reverse order while they still run, then compose stops them.
    restart: "no"
    depends_on: [plant, guidance, current_controller, recorder]
    entrypoint: [/entrypoint.sh, ros2, run, edt_tools, lifecycle_manager]
    command: [--ros-args, -r, "__ns:=/edt"]

  goal:
    <<: *edt
    restart: "no"
    depends_on: [plant, guidance, current_controller, recorder, lifecycle_manager]
    entrypoint: [/entrypoint.sh, ros2, run, edt_tools, send_goal]
    command: [--ros-args, -r, "__ns:=/edt",
              --params-file, /ws/install/edt_tools/share/edt_tools/config/send_goal.yaml]

  report:
    <<: *edt
    profiles: [report]
    user: "${EDT_UID:-1000}:${EDT_GID:-1000}"
    environment:
      <<: *edt-env
      HOME: /tmp
    volumes:
      - ${EDT_BAGS:-./recordings}:/bags
    entrypoint: [/entrypoint.sh, ros2, run, edt_tools, report]
    command: [--help]
