#!/usr/bin/env bash
# Runs a command in a private network namespace with only loopback, up: DDS cannot reach past this
# machine, and every DDS socket is bound to 127.0.0.1 (docs/faults.md, "DDS on loopback").
# `edt transfer` (so `make demo` too) and `make test` run under it.
#   ros2_ws/isolated.sh CMD [ARG...]
# In such a namespace already, CMD runs in it. Otherwise a new one comes from `unshare --net`
# (root only) or `unshare --user --map-root-user --net` (root too: in a container, root may be
# allowed a network namespace but not to bring its `lo` up); each form is probed with the step
# that needs the permission, `lo` up, and the first that passes runs CMD. CMD keeps this process
# (unshare execs it), so signals reach it as before. Where no form passes, CMD runs on the host's
# network under ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, and one line on stderr says so.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ $# -gt 0 ] || { echo "usage: $0 CMD [ARG...]" >&2; exit 2; }

lo_up() {
  if command -v ip >/dev/null 2>&1; then
    ip link set lo up
  else  # no iproute2: SIOCGIFFLAGS / SIOCSIFFLAGS with IFF_UP
    python3 -c 'import fcntl, socket, struct
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
flags = struct.unpack("16sH14x", fcntl.ioctl(s, 0x8913, struct.pack("16sH14x", b"lo", 0)))[1]
fcntl.ioctl(s, 0x8914, struct.pack("16sH14x", b"lo", flags | 1))'
  fi
}
case "$1" in
  --probe) lo_up; exit ;;
  --inside) shift; lo_up ;;
esac

range="$(bash "$HERE/discovery_range.sh")"
if [ "$range" = SUBNET ]; then
  export ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET
  exec "$@"
fi
forms=("--user --map-root-user --net")
[ "$(id -u)" = 0 ] && forms=("--net" "${forms[@]}")
for form in "${forms[@]}"; do
  read -r -a flags <<< "$form"
  if unshare "${flags[@]}" -- bash "$HERE/isolated.sh" --probe >/dev/null 2>&1; then
    exec unshare "${flags[@]}" -- bash "$HERE/isolated.sh" --inside "$@"
  fi
done
tried="$(printf 'unshare %s, ' "${forms[@]}")"
echo "[isolated.sh] no private network namespace here (${tried%, }: not allowed, or lo not brought up):" \
     "DDS stays on this machine by LOCALHOST discovery" >&2
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
exec "$@"
