#!/usr/bin/env bash
# The local image, localhost/edt:local: host tools, base images and wheelhouse where missing, then
# podman build of docker/Dockerfile on the local bases, offline (no network in the build).
# Idempotent: an image built from the same inputs is kept; a change rebuilds from the first
# layer it touches (podman's layer cache).
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
bash "$HERE/host_tools.sh"
# shellcheck source=docker/local/common.sh
source "$HERE/common.sh"
EDT_STEP=build
bash "$HERE/base.sh"
bash "$HERE/wheelhouse.sh"
# What the build reads: the image carries its key as a label; the same key, no build (podman's
# layer cache would still hash the copied venv, most of a minute).
inputs_key="$(
  cd "$EDT_ROOT"
  {
    podman image inspect --format '{{.Id}}' "$EDT_BUILD_BASE_IMAGE" "$EDT_BASE_IMAGE"
    cat "$EDT_WHEELHOUSE/requirements.txt" .dockerignore
    sha256sum docker/Dockerfile docker/build_deps.sh docker/ros_env.sh docker/entrypoint.sh docker/rosdep.yaml
    find src -type f -not -path '*/__pycache__/*' -print0 | sort -z | xargs -0 sha256sum
  } | sha256sum | cut -d' ' -f1
)"
if [ "$(podman image inspect --format '{{index .Labels "edt.inputs"}}' "$EDT_LOCAL_IMAGE" 2>/dev/null)" = "$inputs_key" ]; then
  edt_log "$EDT_LOCAL_IMAGE: up to date (nothing it is built from changed)"
  exit 0
fi
log="$EDT_ROOT/out/container/build.log"
mkdir -p "$(dirname "$log")"
edt_log "podman build $EDT_LOCAL_IMAGE (log: $log)"
# --format docker: the OCI format drops SHELL (the RUN steps are bash)
if ! podman build --format docker --network none -f "$EDT_ROOT/docker/Dockerfile" \
       -v "$EDT_WHEELHOUSE:/wheels:ro" \
       --build-arg BASE="$EDT_BUILD_BASE_IMAGE" --build-arg RUNTIME_BASE="$EDT_BASE_IMAGE" \
       --label "edt.inputs=$inputs_key" -t "$EDT_LOCAL_IMAGE" "$EDT_ROOT" > "$log" 2>&1; then
  tail -n 30 "$log" >&2
  edt_log "podman build failed (the whole output: $log)"
  exit 1
fi
edt_log "$EDT_LOCAL_IMAGE: $(podman image inspect --format '{{.Size}}' "$EDT_LOCAL_IMAGE" | numfmt --to=si --round=nearest --suffix=B)"
