#!/usr/bin/env bash
# The main job, end to end: set up if needed, start the simulated rig graph (plant, force
# lookup, controller, form-finding service, demand generator, recorder), run the thesis's
# 10 mm bend square wave at 200 N with B = 0.4 mm for two periods after 3 s at zero, stop
# everything, and leave a run folder with the bag, the plots and the metrics.
#
#   scripts/demo.sh [--realtime] [--scenario square10|sine10|shear10|twist10] [--rig]
#                   [--runs DIR] [--structure FILE]
#
# --realtime paces the plant by the wall clock (default: lockstep, deterministic).
# --structure FILE runs the simulated graph on that structure (a path or a packaged name),
# the scenario's wave on its controller's first (shear10: second, twist10: third) coordinate.
# --rig runs the real rig's graph instead of the simulator (needs the NI board).
# --runs DIR puts the run folder under DIR (default: runs/ in the repository).
# Every process it starts is stopped when it ends (SIGTERM, then SIGKILL after 3 s with a
# warning naming it), also on Ctrl-C or an error.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() { sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'; }
MODE=lockstep SCENARIO=square10 GRAPH=sim RUNS= STRUCTURE=rig.yaml
while [[ $# -gt 0 ]]; do
    case "$1" in
        --realtime) MODE=realtime; shift ;;
        --lockstep) MODE=lockstep; shift ;;
        --scenario) SCENARIO="$2"; shift 2 ;;
        --rig) GRAPH=rig; MODE=realtime; shift ;;
        --runs) RUNS="$(realpath -m "$2")"; shift 2 ;;
        --structure) STRUCTURE="$2"; [[ -f "$2" ]] && STRUCTURE="$(realpath "$2")"; shift 2 ;;
        -h|--help) usage; exit 0 ;;
        *) echo "demo.sh: unknown option $1 (--help for the usage)" >&2; exit 2 ;;
    esac
done
case "$SCENARIO" in
    square10) WAVE=square DOF=0 ;;
    sine10) WAVE=sine DOF=0 ;;
    shear10) WAVE=square DOF=1 ;;
    twist10) WAVE=square DOF=2 ;;
    *) echo "unknown scenario $SCENARIO" >&2; exit 2 ;;
esac
[[ $GRAPH == rig && $STRUCTURE != rig.yaml ]] && { echo "demo.sh: --structure is for the simulated graph" >&2; exit 2; }
bash "$ROOT/scripts/setup.sh"
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
# The demand generator's waves, one per coordinate of the structure's controller.
WAVES="$(python3 - "$STRUCTURE" "$WAVE" "$DOF" <<'PY'
import sys
from tensegrity_control.analysis.kinematic_transforms import controller_names
structure, wave, dof = sys.argv[1], sys.argv[2], int(sys.argv[3])
try:
    d = len(controller_names(structure))
except (ValueError, OSError) as exc:
    sys.exit(f'demo.sh: {exc}')
if dof >= d:
    sys.exit(f'demo.sh: {structure} has {d} coordinates: no coordinate {dof} for this scenario')
kinds = ['constant'] * d
kinds[dof] = wave
amps = [0.0] * d
amps[dof] = 0.01
print(f'{kinds}|{amps}|{[3.0] * d}|{[0.0] * d}')
PY
)" || exit 2
IFS='|' read -r KINDS AMPS PERIODS OFFSETS <<< "$WAVES"
cd "$ROOT"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$((10 + RANDOM % 80))}"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
RUN_DIR="${RUNS:-$ROOT/runs}/$(date +%Y%m%d-%H%M%S)-$SCENARIO-$MODE"
mkdir -p "$RUN_DIR"
GRAPH_FILE="config/graphs/$GRAPH.graph"
# 3 s at zero, then two 3 s periods: 9 s of (simulated) time.
RUN_END=9.0
SIM_TIME=false RECORD_ARGS=() LEAD=0.0
if [[ $MODE == lockstep ]]; then
    # The lockstep plant also waits for the recorder (a third subscriber) and for plant/start,
    # called below once the recorder records every topic of the run, so that the bag
    # holds the run from its first sample, and stops after the sample at RUN_END: the bag
    # holds exactly the run (901 samples), whatever else the graph does. The recorder logs
    # on the plant's clock; the demand is sent 0.1 s ahead, stamped with its time, and the
    # controller answers a sample only once its demand is in (demand_coverage), so that
    # the demand changes at the same sample in every run.
    # At most 3 x real time (TENSEGRITY_DEMO_MAX_SPEED overrides; 0 = no limit): the
    # recorder takes 24 % of a core at 1 x, and must keep up with every topic.
    MAX_SPEED=${TENSEGRITY_DEMO_MAX_SPEED:-3.0}
    GRAPH_FILE="$RUN_DIR/lockstep.graph"
    sed -e "s/start_subscribers:=2/start_subscribers:=3 -p stop_at:=$RUN_END -p start_on_trigger:=true -p max_speed:=$MAX_SPEED/" \
        -e "s/^controller \(.*\)/controller \1 -p demand_coverage:=true/" \
        config/graphs/sim_lockstep.graph > "$GRAPH_FILE"
    SIM_TIME=true RECORD_ARGS=(--use-sim-time) LEAD=0.1
fi
echo "[demo] $SCENARIO on the $GRAPH graph ($MODE), domain $ROS_DOMAIN_ID; run folder $RUN_DIR"
# shellcheck disable=SC1091
source "$ROOT/scripts/lib/processes.sh"
proc_start recorder "$RUN_DIR/recorder.log" tensegrity-bag record "${RECORD_ARGS[@]}" -o "$RUN_DIR/bag"
STRUCTURE_ARGS=()
[[ $STRUCTURE != rig.yaml ]] && STRUCTURE_ARGS=(--structure "$STRUCTURE")
proc_start launch "$RUN_DIR/launch.log" bash scripts/launch_graph.sh "$GRAPH_FILE" --run-dir "$RUN_DIR/logs" \
    "${STRUCTURE_ARGS[@]}"
proc_start demand_generator "$RUN_DIR/demand.log" demand_generator --ros-args -r __ns:=/tensegrity \
    -p use_sim_time:=$SIM_TIME -p "kinds:=$KINDS" \
    -p "amplitudes:=$AMPS" -p "periods:=$PERIODS" -p "delays:=$PERIODS" \
    -p "offsets:=$OFFSETS" -p 'force:=[200.0]' -p "lead:=$LEAD"
cleanup() {
    # the demand first, then the graph (launch_graph.sh stops its nodes, within 3 s each),
    # the recorder last: it keeps what the others sent until they stopped
    proc_stop demand_generator
    PROC_STOP_BOUND_S=8 proc_stop launch
    proc_stop recorder
}
trap cleanup EXIT
if [[ $SIM_TIME == true ]]; then
    # A lockstep run takes about 2 s: the recorder must take every topic before it starts.
    deadline=$((SECONDS + 120))
    for topic in /clock /tensegrity/muscle/sensors /tensegrity/muscle/forces \
        /tensegrity/valve/command /tensegrity/valve/state /tensegrity/controller/state \
        /tensegrity/demand /tensegrity/plant/top_pose; do
        until grep -q "^recording $topic " "$RUN_DIR/recorder.log"; do
            if ((SECONDS > deadline)); then
                echo "[demo] the recorder has not taken $topic after 120 s: starting anyway" >&2
                break
            fi
            sleep 0.1
        done
    done
    tensegrity-topic call /tensegrity/plant/start std_srvs/srv/Trigger > /dev/null
fi
# Run RUN_END s of (simulated) time. In lockstep the plant stops by itself and says so in
# its log: wait for that line, not for /clock (a lockstep run takes about 2 s, so a late
# /clock subscriber could miss the whole of it), then 0.5 s for the last sample's command
# and state to reach the recorder.
if [[ $SIM_TIME == true ]]; then
    for _ in $(seq 6000); do  # 600 s at most
        grep -q 'stopped at' "$RUN_DIR/logs/plant.log" 2>/dev/null && break
        sleep 0.1
    done
    sleep 0.5
    sed -n 's/.*\(stopped at .*\)/[demo] plant \1/p' "$RUN_DIR/logs/plant.log"
else
    sleep "$(python3 -c "print($RUN_END + 5.0)")"  # start-up, then the run in wall time
fi
tensegrity-topic call /tensegrity/form_find tensegrity_msgs/srv/FormFind \
    "{structure_path: $STRUCTURE}" > "$RUN_DIR/form_find.yaml" || true
cleanup
trap - EXIT
tensegrity-bag info "$RUN_DIR/bag" > "$RUN_DIR/bag_info.txt"
tensegrity-plot "$RUN_DIR/bag" --out "$RUN_DIR/plots" --title "$SCENARIO ($MODE)" \
    --controller-config config/controller.yaml --structure "$STRUCTURE" > "$RUN_DIR/metrics.json"
sed 's/^/[demo]   /' "$RUN_DIR/metrics.json"
echo "[demo] done: bag $RUN_DIR/bag, plots and metrics in $RUN_DIR/plots"
