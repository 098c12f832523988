#!/usr/bin/env bash
# Installs what the local container flavour needs on a Debian host, where missing: podman, runc
# and mmdebstrap, catatonit (the compose file's init: true) from apt, and podman-compose at a
# pinned version in the project's venv.
set -euo pipefail
# shellcheck source=docker/local/common.sh
source "$(dirname "$0")/common.sh"
EDT_STEP=host_tools
PODMAN_COMPOSE_VERSION=1.6.0

need=()
for tool in podman:podman runc:runc mmdebstrap:mmdebstrap newuidmap:uidmap catatonit:catatonit; do
  command -v "${tool%%:*}" >/dev/null 2>&1 || need+=("${tool#*:}")
done
if [ "${#need[@]}" -gt 0 ]; then
  [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1 ||
    { edt_log "missing ${need[*]}: install them (Debian: apt-get install ${need[*]})"; exit 1; }
  edt_log "apt-get install ${need[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
fi

VPY="$EDT_ROOT/ros2_ws/.venv/bin/python"
have="$("$VPY" -c 'import importlib.metadata as m; print(m.version("podman-compose"))' 2>/dev/null || true)"
if [ "$have" != "$PODMAN_COMPOSE_VERSION" ]; then
  edt_log "pip install podman-compose==$PODMAN_COMPOSE_VERSION (project venv)"
  PIP_ROOT_USER_ACTION=ignore "$VPY" -m pip install --disable-pip-version-check --no-input -q \
    "podman-compose==$PODMAN_COMPOSE_VERSION"
fi
