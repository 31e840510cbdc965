#!/usr/bin/env bash
# The main job: set up if needed, start the simulated graph, exercise it, stop it, and
# leave a run folder. (Grows into the full simulated-rig run as the graph grows.)
#   scripts/demo.sh [--structure FILE]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
STRUCTURE="$ROOT/config/structures/rig.yaml"
[[ "${1:-}" == "--structure" ]] && STRUCTURE="$(realpath "$2")"
bash "$ROOT/scripts/setup.sh"
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$((10 + RANDOM % 80))}"
RUN_DIR="$ROOT/runs/$(date +%Y%m%d-%H%M%S)-demo"
mkdir -p "$RUN_DIR"
bash "$ROOT/scripts/launch_sim.sh" --run-dir "$RUN_DIR" > "$RUN_DIR/launch.log" 2>&1 &
LAUNCH=$!
trap 'kill -TERM $LAUNCH 2>/dev/null; wait $LAUNCH 2>/dev/null || true' EXIT
echo "[demo] graph starting (domain $ROS_DOMAIN_ID), run folder $RUN_DIR"
tensegrity-topic call /tensegrity/form_find tensegrity_msgs/srv/FormFind \
    "{structure_path: '$STRUCTURE'}" > "$RUN_DIR/form_find.yaml"
grep -E '^(success|message|iterations|residual|stable|stability):' "$RUN_DIR/form_find.yaml" \
    | sed 's/^/[demo]   /'
echo "[demo] done; results in $RUN_DIR"
