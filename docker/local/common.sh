# shellcheck shell=bash
# Sourced by the docker/local scripts: where the cache lives, the image names, podman's config.
# EDT_CACHE (default /var/cache/edt) is outside the clone, so a fresh clone reuses the local base
# images' tarballs and the wheelhouse.
EDT_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
EDT_CACHE="${EDT_CACHE:-/var/cache/edt}"
EDT_WHEELHOUSE="$EDT_CACHE/wheelhouse"
EDT_BASE_IMAGE="localhost/edt-base:bookworm"          # runtime base: Python, no compiler
EDT_BUILD_BASE_IMAGE="localhost/edt-build-base:bookworm"  # + cmake, g++, make, Python headers
EDT_LOCAL_IMAGE="localhost/edt:local"
export CONTAINERS_CONF="$EDT_ROOT/docker/local/containers.conf"
edt_log() { echo "[${EDT_STEP:-container}] $*" >&2; }
