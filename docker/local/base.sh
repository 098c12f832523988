#!/usr/bin/env bash
# The local base images, once: Debian 12 minbase from mmdebstrap, loaded with podman import.
#   edt-base:bookworm        Python 3.11 only (the runtime stage)
#   edt-build-base:bookworm  the same and cmake, g++, make, Python headers (the build stage)
# Each tarball is kept in $EDT_CACHE; an image that exists is not made again.
set -euo pipefail
# shellcheck source=docker/local/common.sh
source "$(dirname "$0")/common.sh"
EDT_STEP=base
RUNTIME_PACKAGES=python3,python3-venv
BUILD_PACKAGES=$RUNTIME_PACKAGES,python3-dev,cmake,g++,make

make_base() {  # make_base IMAGE TARBALL PACKAGES
  local image="$1" tarball="$2" packages="$3"
  podman image exists "$image" && return 0
  mkdir -p "$EDT_CACHE"
  if [ ! -s "$tarball" ]; then
    edt_log "mmdebstrap --variant=minbase bookworm (+ $packages)"
    mmdebstrap --quiet --format=tar --variant=minbase --include="$packages" bookworm "$tarball.part"
    mv "$tarball.part" "$tarball"
  fi
  edt_log "podman import $tarball $image"
  podman import --quiet --change 'CMD ["bash"]' "$tarball" "$image" >/dev/null
}
make_base "$EDT_BASE_IMAGE" "$EDT_CACHE/edt-base-bookworm.tar" "$RUNTIME_PACKAGES"
make_base "$EDT_BUILD_BASE_IMAGE" "$EDT_CACHE/edt-build-base-bookworm.tar" "$BUILD_PACKAGES"
