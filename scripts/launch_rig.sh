#!/usr/bin/env bash
# Start the real-rig graph (config/graphs/rig.graph); a node that exits stops the graph.
# Options: see launch_graph.sh.
exec bash "$(dirname "${BASH_SOURCE[0]}")/launch_graph.sh" \
    "$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/config/graphs/rig.graph" --stop-on-exit "$@"
