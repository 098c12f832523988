#!/usr/bin/env bash
# One flight of the compose services (local flavour), one container per node, run under
# ros2_ws/isolated.sh by its callers:
#   fly.sh BAG [-f EXTRA_COMPOSE_FILE]...
# BAG (a folder that must not exist) is the recorder's bag on the host. Starts the services,
# waits for the goal sender's exit, then stops them all with their stop signal (SIGINT: the
# recorder closes the bag) and removes them; a signal to this script does the same. The exit
# status is the goal sender's (0: transfer complete).
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
# shellcheck source=docker/local/common.sh
source "$HERE/common.sh"
EDT_STEP=fly
[ $# -ge 1 ] || { echo "usage: $0 BAG [-f COMPOSE_FILE]..." >&2; exit 2; }
bag="$(realpath -m "$1")"; shift
[ ! -e "$bag" ] || { edt_log "$bag exists"; exit 2; }
mkdir -p "$(dirname "$bag")"
export EDT_BAGS="$(dirname "$bag")" EDT_BAG_NAME="$(basename "$bag")" EDT_UID="$(id -u)" EDT_GID="$(id -g)"
project="${EDT_COMPOSE_PROJECT:-edt_$$}"
compose=("$EDT_ROOT/ros2_ws/.venv/bin/podman-compose" -p "$project"
         -f "$EDT_ROOT/docker/compose.yaml" -f "$EDT_ROOT/docker/compose.local.yaml" "$@")

down() {
  trap - INT TERM HUP EXIT
  "${compose[@]}" down >/dev/null 2>&1 || true
}
on_signal() { edt_log "stopped by SIG$1: stopping the containers"; down; exit "$2"; }
trap 'on_signal INT 130' INT
trap 'on_signal TERM 143' TERM
trap 'on_signal HUP 129' HUP
trap down EXIT

edt_log "podman-compose up ($project, bag $bag)"
"${compose[@]}" up -d --no-build >/dev/null
goal="$(podman ps -a --filter "label=com.docker.compose.project=$project" \
          --filter label=com.docker.compose.service=goal --format '{{.Names}}')"
# in the background, so that a signal to this script is handled at once
podman wait "$goal" > "$EDT_BAGS/.$EDT_BAG_NAME.exit" &
wait $!
code="$(cat "$EDT_BAGS/.$EDT_BAG_NAME.exit")"; rm -f "$EDT_BAGS/.$EDT_BAG_NAME.exit"
edt_log "goal sender exited $code; stopping the nodes"
podman logs "$goal" 2>&1 | tail -n 3 >&2
"${compose[@]}" stop >/dev/null 2>&1
down
exit "$code"
