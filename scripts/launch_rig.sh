#!/usr/bin/env bash
# Start the real-rig graph (config/graphs/rig.graph); a node that exits stops the graph.
#
#   scripts/launch_rig.sh [--host daq|control] [--peer ADDRESS] [launch_graph.sh options]
#
# On one PC: everything, discovery on this host only. Split across two (docs/how-to/two-hosts.md):
# --host daq on the rig PC (the DAQ node only), --host control on the workstation (force
# lookup, controller, form-finding service); both then discover over the subnet
# (ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET), and --peer names the other PC's address as a
# static peer (ROS_STATIC_PEERS), for networks without multicast. Use the same --domain.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
GRAPH="$ROOT/config/graphs/rig.graph" HOST="" ARGS=()
while [[ $# -gt 0 ]]; do
    case "$1" in
        --host) HOST="$2"; shift 2 ;;
        --peer) export ROS_STATIC_PEERS="$2"; shift 2 ;;
        -h|--help) sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'
            echo "launch_graph.sh options:"; bash "$ROOT/scripts/launch_graph.sh" --help | sed 's/^/  /'
            exit 0 ;;
        *) ARGS+=("$1"); shift ;;
    esac
done
if [[ -n "$HOST" ]]; then
    case "$HOST" in
        daq) KEEP='^daq ' ;;
        control) KEEP='^(force_lookup|controller|formfind_service) ' ;;
        *) echo "launch_rig.sh: --host must be daq or control, got '$HOST'" >&2; exit 2 ;;
    esac
    export ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET
    SPLIT="$(mktemp -d)/rig-$HOST.graph"
    grep -E "$KEEP" "$GRAPH" > "$SPLIT"
    GRAPH="$SPLIT"
fi
exec bash "$ROOT/scripts/launch_graph.sh" "$GRAPH" --stop-on-exit "${ARGS[@]}"
