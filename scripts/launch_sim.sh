#!/usr/bin/env bash
# Start the simulated-rig graph (config/graphs/sim.graph): plant, force lookup, controller,
# form-finding service and kinematics service. Options: those of launch_graph.sh.
set -euo pipefail
if [[ "${1:-}" == -h || "${1:-}" == --help ]]; then
    sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'
    bash "$(dirname "${BASH_SOURCE[0]}")/launch_graph.sh" --help | sed 's/^/  /'
    exit 0
fi
exec bash "$(dirname "${BASH_SOURCE[0]}")/launch_graph.sh" \
    "$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/config/graphs/sim.graph" "$@"
