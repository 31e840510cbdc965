#!/usr/bin/env bash
# The main job, end to end: set up if needed, start the simulated rig graph (plant, force
# lookup, controller, form-finding service, demand generator, recorder), run the thesis's
# 10 mm bend square wave at 200 N with B = 0.4 mm for two periods after 3 s at zero, stop
# everything, and leave a run folder with the bag, the plots and the metrics.
#
#   scripts/demo.sh [--realtime] [--scenario square10|sine10|shear10|twist10] [--rig]
#
# --realtime paces the plant by the wall clock (default: lockstep, deterministic).
# --rig runs the real rig's graph instead of the simulator (needs the NI board).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
MODE=lockstep SCENARIO=square10 GRAPH=sim
while [[ $# -gt 0 ]]; do
    case "$1" in
        --realtime) MODE=realtime; shift ;;
        --lockstep) MODE=lockstep; shift ;;
        --scenario) SCENARIO="$2"; shift 2 ;;
        --rig) GRAPH=rig; MODE=realtime; shift ;;
        *) echo "unknown option $1" >&2; exit 2 ;;
    esac
done
case "$SCENARIO" in
    square10) KINDS="['square', 'constant', 'constant']"; AMPS="[0.01, 0.0, 0.0]" ;;
    sine10) KINDS="['sine', 'constant', 'constant']"; AMPS="[0.01, 0.0, 0.0]" ;;
    shear10) KINDS="['constant', 'square', 'constant']"; AMPS="[0.0, 0.01, 0.0]" ;;
    twist10) KINDS="['constant', 'constant', 'square']"; AMPS="[0.0, 0.0, 0.01]" ;;
    *) echo "unknown scenario $SCENARIO" >&2; exit 2 ;;
esac
bash "$ROOT/scripts/setup.sh"
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
cd "$ROOT"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$((10 + RANDOM % 80))}"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
RUN_DIR="$ROOT/runs/$(date +%Y%m%d-%H%M%S)-$SCENARIO-$MODE"
mkdir -p "$RUN_DIR"
GRAPH_FILE="config/graphs/$GRAPH.graph"
if [[ $MODE == lockstep ]]; then
    # The lockstep plant also waits for the recorder (a third subscriber), so that the bag
    # holds the run from its first sample.
    GRAPH_FILE="$RUN_DIR/lockstep.graph"
    sed 's/start_subscribers:=2/start_subscribers:=3/' config/graphs/sim_lockstep.graph > "$GRAPH_FILE"
fi
SIM_TIME=false; [[ $MODE == lockstep ]] && SIM_TIME=true
echo "[demo] $SCENARIO on the $GRAPH graph ($MODE), domain $ROS_DOMAIN_ID; run folder $RUN_DIR"
tensegrity-bag record -o "$RUN_DIR/bag" > "$RUN_DIR/recorder.log" 2>&1 &
RECORDER=$!
bash scripts/launch_graph.sh "$GRAPH_FILE" --run-dir "$RUN_DIR/logs" > "$RUN_DIR/launch.log" 2>&1 &
LAUNCH=$!
demand_generator --ros-args -r __ns:=/tensegrity -p use_sim_time:=$SIM_TIME -p "kinds:=$KINDS" \
    -p "amplitudes:=$AMPS" -p 'periods:=[3.0, 3.0, 3.0]' -p 'delays:=[3.0, 3.0, 3.0]' \
    -p 'force:=[200.0]' > "$RUN_DIR/demand.log" 2>&1 &
DEMAND=$!
cleanup() {
    kill -INT $DEMAND 2>/dev/null || true
    kill -TERM $LAUNCH 2>/dev/null || true
    wait $LAUNCH 2>/dev/null || true
    kill -INT $RECORDER 2>/dev/null || true
    wait $RECORDER 2>/dev/null || true
}
trap cleanup EXIT
# Run 9 s of (simulated) time: 3 s at zero and two 3 s periods.
python - "$SIM_TIME" <<'PY'
import sys, time
import rclpy
from rosgraph_msgs.msg import Clock
sim = sys.argv[1] == 'true'
if not sim:
    time.sleep(9.0 + 5.0)     # start-up, then 9 s of wall time
    sys.exit(0)
rclpy.init()
node = rclpy.create_node('demo_clock_watch')
seen = []
node.create_subscription(Clock, '/clock', lambda m: seen.append(m.clock.sec + 1e-9 * m.clock.nanosec), 10)
deadline = time.monotonic() + 600
while (not seen or seen[-1] < 9.0) and time.monotonic() < deadline:
    rclpy.spin_once(node, timeout_sec=0.1)
print(f'[demo] simulated {seen[-1] if seen else 0:.2f} s')
PY
tensegrity-topic call /tensegrity/form_find tensegrity_msgs/srv/FormFind \
    "{structure_path: rig.yaml}" > "$RUN_DIR/form_find.yaml" || true
cleanup
trap - EXIT
tensegrity-bag info "$RUN_DIR/bag" > "$RUN_DIR/bag_info.txt"
tensegrity-plot "$RUN_DIR/bag" --out "$RUN_DIR/plots" > "$RUN_DIR/metrics.json"
sed 's/^/[demo]   /' "$RUN_DIR/metrics.json"
echo "[demo] done: bag $RUN_DIR/bag, plots and metrics in $RUN_DIR/plots"
