#!/usr/bin/env bash
# make container-demo: orbit raising with one container per node (docker/local/fly.sh, in a
# private network namespace with only loopback), the bag in out/container-demo/bag on the host,
# then the host's `./edt report` on it (plots and the summary table).
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
# shellcheck source=docker/local/common.sh
source "$HERE/common.sh"
out="$EDT_ROOT/out/container-demo"
rm -rf "$out" && mkdir -p "$out"
"$EDT_ROOT/ros2_ws/isolated.sh" bash "$HERE/fly.sh" "$out/bag"
"$EDT_ROOT/edt" report "$out/bag" --out "$out/report"
