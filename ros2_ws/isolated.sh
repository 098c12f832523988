#!/usr/bin/env bash
# Runs a command in a private network namespace with only loopback, up: DDS cannot reach past this
# machine, and every DDS socket is bound to 127.0.0.1 (docs/faults.md, "DDS on loopback").
# `edt transfer` (so `make demo` too) and `make test` run under it.
#   ros2_ws/isolated.sh CMD [ARG...]
# In such a namespace already, CMD runs in it. Otherwise a new one comes from `unshare --net`
# (root) or `unshare --user --map-root-user --net`; CMD keeps this process (unshare execs it), so
# signals reach it as before. Where neither is allowed, CMD runs on the host's network under
# ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, and one line on stderr says so.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ $# -gt 0 ] || { echo "usage: $0 CMD [ARG...]" >&2; exit 2; }

if [ "$1" = --inside ]; then
  shift
  if command -v ip >/dev/null 2>&1; then
    ip link set lo up
  else  # no iproute2: SIOCGIFFLAGS / SIOCSIFFLAGS with IFF_UP
    python3 -c 'import fcntl, socket, struct
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
flags = struct.unpack("16sH14x", fcntl.ioctl(s, 0x8913, struct.pack("16sH14x", b"lo", 0)))[1]
fcntl.ioctl(s, 0x8914, struct.pack("16sH14x", b"lo", flags | 1))'
  fi
fi

range="$(bash "$HERE/discovery_range.sh")"
if [ "$range" = SUBNET ]; then
  export ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET
  exec "$@"
fi
if [ "$(id -u)" = 0 ]; then flags=(--net); else flags=(--user --map-root-user --net); fi
if unshare "${flags[@]}" true 2>/dev/null; then
  exec unshare "${flags[@]}" -- bash "$HERE/isolated.sh" --inside "$@"
fi
echo "[isolated.sh] no private network namespace here (unshare ${flags[*]} is not allowed):" \
     "DDS stays on this machine by LOCALHOST discovery" >&2
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
exec "$@"
