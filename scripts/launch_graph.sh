#!/usr/bin/env bash
# Start a node graph, each node its own process with its parameter file from config/,
# logs in a run folder. Ctrl-C or SIGTERM stops every node: SIGTERM to each, then SIGKILL
# (with a warning naming it) for any still running after 3 s (a node stops within 2 s).
# Used by launch_sim.sh and launch_rig.sh; a graph file lists "executable params-file" lines.
#
#   scripts/launch_graph.sh GRAPH_FILE [--run-dir DIR] [--namespace NS] [--domain ID] [--stop-on-exit]
#                           [--structure FILE] [--list]
#
# --list prints the command line of every node and starts nothing. --structure FILE (a
# path or a packaged structure) runs the graph on that structure: every node that takes a
# structure_file gets it (the plant, the force lookup, the controller, which derives its
# transforms from it, the kinematics, shape and view nodes).
# A node that exits on its own is reported with its exit code (2: refused its
# configuration, 3: the DAQ's acquisition failed, 137: SIGKILL); with --stop-on-exit (the
# rig's graph) the whole graph is then stopped, since a graph without its DAQ or controller
# holds every valve but no longer does the job.
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() { sed -n '2,/^set -uo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'; }
case "${1:-}" in
    -h|--help) usage; exit 0 ;;
    '') usage >&2; exit 2 ;;
esac
GRAPH="$1"
shift
RUN_DIR="" NS="/tensegrity" STOP_ON_EXIT=0 LIST=0 STRUCTURE=""
# The nodes that take a structure_file parameter.
STRUCTURE_NODES=" plant force_lookup controller kinematics shape view "
while [[ $# -gt 0 ]]; do
    case "$1" in
        --run-dir) RUN_DIR="$2"; shift 2 ;;
        --namespace) NS="$2"; shift 2 ;;
        --domain) export ROS_DOMAIN_ID="$2"; shift 2 ;;
        --stop-on-exit) STOP_ON_EXIT=1; shift ;;
        --structure) STRUCTURE="$2"; shift 2 ;;
        --list) LIST=1; shift ;;
        -h|--help) usage; exit 0 ;;
        *) echo "launch_graph.sh: unknown option $1 (--help for the usage)" >&2; exit 2 ;;
    esac
done
[[ -f "$GRAPH" ]] || { echo "no graph file $GRAPH" >&2; exit 2; }
if [[ -n "$STRUCTURE" && -f "$STRUCTURE" ]]; then
    STRUCTURE="$(cd "$(dirname "$STRUCTURE")" && pwd)/$(basename "$STRUCTURE")"  # nodes run in the repo
fi
structure_args() {  # the structure_file argument for node $1, if it takes one
    [[ -n "$STRUCTURE" && "$STRUCTURE_NODES" == *" $1 "* ]] && echo "-p structure_file:=$STRUCTURE"
}
if [[ $LIST == 1 ]]; then
    while read -r exe params rest; do
        [[ -z "$exe" || "$exe" == \#* ]] && continue
        line="$exe --ros-args -r __ns:=$NS"
        [[ -n "${params:-}" && "$params" != "-" ]] && line+=" --params-file $ROOT/$params"
        extra="$(structure_args "$exe")"
        echo "$line${rest:+ $rest}${extra:+ $extra}"
    done < "$GRAPH"
    echo "# discovery: ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST} ROS_STATIC_PEERS=${ROS_STATIC_PEERS:-}"
    exit 0
fi
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh" || exit 1
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
RUN_DIR="${RUN_DIR:-$ROOT/runs/$(date +%Y%m%d-%H%M%S)-$(basename "$GRAPH" .graph)}"
mkdir -p "$RUN_DIR"
export ROS_LOG_DIR="$RUN_DIR/ros-logs"

cd "$ROOT"   # parameter files name config/ paths relative to the repository
# shellcheck disable=SC1091
source "$ROOT/scripts/lib/processes.sh"
stop_all() {
    trap - INT TERM EXIT
    echo "[launch] stopping ${#PROC_PIDS[@]} node(s)"
    proc_stop_all TERM
    echo "[launch] stopped; logs in $RUN_DIR"
    exit 0
}
trap stop_all INT TERM EXIT

while read -r exe params rest; do
    [[ -z "$exe" || "$exe" == \#* ]] && continue
    args=(--ros-args -r "__ns:=$NS")
    [[ -n "${params:-}" && "$params" != "-" ]] && args+=(--params-file "$ROOT/$params")
    # shellcheck disable=SC2206
    [[ -n "${rest:-}" ]] && args+=($rest)
    # shellcheck disable=SC2207
    args+=($(structure_args "$exe"))
    proc_start "$exe" "$RUN_DIR/$exe.log" "$exe" "${args[@]}"
    echo "[launch] $exe (pid $(proc_pid "$exe")) -> $RUN_DIR/$exe.log"
done < "$GRAPH"
echo "$RUN_DIR" > "$RUN_DIR/.run-dir"
echo "[launch] graph up in namespace $NS, domain ${ROS_DOMAIN_ID:-0}; Ctrl-C stops it"
# Wait; report a node that dies on its own, keep the others running. The pause is a
# timed read of a pipe that never delivers (a builtin: no sleep process that could outlive
# the script, and a signal runs the trap at once).
exec {PAUSE_FD}<> <(:)
REPORTED=()
while true; do
    for i in "${!PROC_PIDS[@]}"; do
        if [[ -z "${REPORTED[$i]:-}" ]] && ! kill -0 "${PROC_PIDS[$i]}" 2>/dev/null; then
            wait "${PROC_PIDS[$i]}" 2>/dev/null
            echo "[launch] ${PROC_NAMES[$i]} exited with code $?; see $RUN_DIR/${PROC_NAMES[$i]}.log" >&2
            REPORTED[$i]=1
            if [[ $STOP_ON_EXIT == 1 ]]; then
                echo "[launch] --stop-on-exit: stopping the graph" >&2
                stop_all
            fi
        fi
    done
    read -r -t 0.5 -u "$PAUSE_FD" _ || true
done
