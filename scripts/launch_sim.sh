#!/usr/bin/env bash
# Start the simulated-rig graph (config/graphs/sim.graph). Options: see launch_graph.sh.
exec bash "$(dirname "${BASH_SOURCE[0]}")/launch_graph.sh" \
    "$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/config/graphs/sim.graph" "$@"
