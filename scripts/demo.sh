#!/usr/bin/env bash
# The main job: set up if needed, start the simulated rig graph (plant, force lookup,
# controller, form-finding service), form-find the rig, command a 10 mm bend at 200 N,
# report the controller's state, stop everything, and leave a run folder.
#   scripts/demo.sh [--bend MM] [--seconds S]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BEND_MM=10 SECONDS_RUN=6
while [[ $# -gt 0 ]]; do
    case "$1" in
        --bend) BEND_MM="$2"; shift 2 ;;
        --seconds) SECONDS_RUN="$2"; shift 2 ;;
        *) echo "unknown option $1" >&2; exit 2 ;;
    esac
done
bash "$ROOT/scripts/setup.sh"
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
cd "$ROOT"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$((10 + RANDOM % 80))}"
RUN_DIR="$ROOT/runs/$(date +%Y%m%d-%H%M%S)-demo"
mkdir -p "$RUN_DIR"
bash "$ROOT/scripts/launch_sim.sh" --run-dir "$RUN_DIR" > "$RUN_DIR/launch.log" 2>&1 &
LAUNCH=$!
trap 'kill -TERM $LAUNCH 2>/dev/null; wait $LAUNCH 2>/dev/null || true' EXIT
echo "[demo] simulated rig starting (domain $ROS_DOMAIN_ID); run folder $RUN_DIR"
tensegrity-topic call /tensegrity/form_find tensegrity_msgs/srv/FormFind \
    "{structure_path: config/structures/rig.yaml}" > "$RUN_DIR/form_find.yaml"
grep -E '^(success|message|stable|stability):' "$RUN_DIR/form_find.yaml" | sed 's/^/[demo]   form_find /'
BEND_M=$(python -c "print($BEND_MM / 1000.0)")
tensegrity-topic pub /tensegrity/demand tensegrity_msgs/msg/Demand \
    "{position: [$BEND_M, 0.0, 0.0], force: [200.0]}" 2>> "$RUN_DIR/demand.log"
echo "[demo] demand: bend $BEND_MM mm, mean force 200 N; running $SECONDS_RUN s"
sleep "$SECONDS_RUN"
tensegrity-topic echo /tensegrity/controller/state --count 1 --timeout 10 > "$RUN_DIR/controller_state.yaml"
python - "$RUN_DIR/controller_state.yaml" <<'PY'
import sys, yaml
s = next(d for d in yaml.safe_load_all(open(sys.argv[1])) if d)
fb, f = s['position_feedback'], s['force_feedback']
print(f"[demo]   bend/shear/twist {', '.join(f'{x * 1e3:.2f}' for x in fb)} mm, mean force {f[0]:.1f} N, "
      f"holding: {s['holding']} {s['hold_reason']}")
PY
echo "[demo] done; logs and results in $RUN_DIR"
