# edt in containers with SROS2 (DDS security: authentication, access control, encryption).
# An override of compose.yaml; the same flight, but every participant must hold a certificate of
# the keystore's CA, so a process of the domain without one cannot join the graph or command it:
#
#   cd docker && docker compose -f compose.yaml -f compose.secure.yaml up --exit-code-from goal
#
# The one-shot `keystore` service creates the keystore in the named volume `edt_keystore` with
# `ros2 security create_keystore` and one enclave per node with `ros2 security create_enclave`
# (kept across runs: delete the volume, `docker volume rm edt_edt_keystore`, for new keys). Each
# service then runs in its enclave, /edt/<node name> (ROS_SECURITY_ENCLAVE_OVERRIDE: the same as
# --ros-args --enclave /edt/<node name>, for ros2 bag record too), with ROS_SECURITY_ENABLE=true
# and ROS_SECURITY_STRATEGY=Enforce: a node whose security files are missing refuses to start.
# The official ROS image's Fast DDS has the security plugins; the PyPI wheels of the bare-machine
# workspace do not, so this runs in containers only (docs/container.md, "Secure profile").
name: edt

x-secure: &secure
  ROS_SECURITY_ENABLE: "true"
  ROS_SECURITY_STRATEGY: Enforce
  ROS_SECURITY_KEYSTORE: /keystore

x-keystore-mount: &keystore-mount
  - edt_keystore:/keystore:ro

x-after-keystore: &after-keystore
  keystore:
    condition: service_completed_successfully

services:
  keystore:
    image: edt:kilted
    build:
      context: ..
      dockerfile: docker/Dockerfile
    restart: "no"
    network_mode: none  # creates files only
    volumes:
      - edt_keystore:/keystore
    # idempotent: an existing keystore and its enclaves are kept; the keys are made readable by
    # the services' user (the recorder runs as EDT_UID:EDT_GID)
    command:
      - bash
      - -c
      - |
        set -e
        [ -f /keystore/public/ca.cert.pem ] || ros2 security create_keystore /keystore
        for enclave in /edt/plant /edt/guidance /edt/current_controller /edt/rosbag2_recorder /edt/send_goal /edt/lifecycle_manager; do
          [ -f "/keystore/enclaves$$enclave/cert.pem" ] || ros2 security create_enclave /keystore "$$enclave"
        done
        chown -R "${EDT_UID:-1000}:${EDT_GID:-1000}" /keystore/enclaves

  plant:
    environment:
      <<: *secure
      ROS_SECURITY_ENCLAVE_OVERRIDE: /edt/plant
    volumes: *keystore-mount
    depends_on: *after-keystore

  guidance:
    environment:
      <<: *secure
      ROS_SECURITY_ENCLAVE_OVERRIDE: /edt/guidance
    volumes: *keystore-mount
    depends_on: *after-keystore

  current_controller:
    environment:
      <<: *secure
      ROS_SECURITY_ENCLAVE_OVERRIDE: /edt/current_controller
    volumes: *keystore-mount
    depends_on: *after-keystore

  recorder:
    environment:
      <<: *secure
      ROS_SECURITY_ENCLAVE_OVERRIDE: /edt/rosbag2_recorder
    volumes: *keystore-mount
    depends_on: *after-keystore

  lifecycle_manager:
    environment:
      <<: *secure
      ROS_SECURITY_ENCLAVE_OVERRIDE: /edt/lifecycle_manager
    volumes: *keystore-mount
    depends_on: *after-keystore

  goal:
    environment:
      <<: *secure
      ROS_SECURITY_ENCLAVE_OVERRIDE: /edt/send_goal
    volumes: *keystore-mount
    depends_on: *after-keystore

volumes:
  edt_keystore:
