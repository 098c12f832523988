#!/usr/bin/env bash
# Prints the ROS_AUTOMATIC_DISCOVERY_RANGE for the network namespace this runs in (one rule for
# env.sh and isolated.sh; edt_tools.graph.dds_network is its Python twin):
#   SUBNET     in a private network namespace, whose only interface is `lo`: nothing but
#              loopback to discover on, and rmw_fastrtps leaves the participant with the Fast DDS
#              profile's loopback-only transport, so every DDS socket is bound to 127.0.0.1;
#   LOCALHOST  anywhere else (rmw_fastrtps then adds a UDPv4 transport of its own, whose two send
#              sockets are on 0.0.0.0 and the machine's address: docs/faults.md).
interfaces="$(awk -F: 'NR > 2 { gsub(/ /, "", $1); print $1 }' /proc/self/net/dev)"
if [ "$interfaces" = lo ]; then echo SUBNET; else echo LOCALHOST; fi
