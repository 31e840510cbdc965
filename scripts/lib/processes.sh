# Processes a script starts, and how it stops them: sourced by the launch and demo scripts.
#
#   proc_start NAME LOG CMD [ARG...]   start CMD in its own session (process group), output
#                                      to LOG; remembered under NAME
#   proc_stop_all [SIGNAL]             SIGNAL (default TERM) to every group still running,
#                                      wait up to PROC_STOP_BOUND_S (3 s; a node stops
#                                      within 2 s) for each, then SIGKILL the group of any
#                                      that is left, with a warning naming it, and reap all
#   proc_stop NAME [SIGNAL]            the same for one of them
#
# Nothing a script starts this way outlives it: call proc_stop_all from an EXIT trap.
# TERM, not INT, by default: a background command of a non-interactive shell starts with
# SIGINT ignored, and only programs that install their own handler (the nodes do) hear it.
PROC_STOP_BOUND_S=${PROC_STOP_BOUND_S:-3}
PROC_PIDS=()
PROC_NAMES=()

proc_start() {
    local name="$1" log="$2"
    shift 2
    setsid "$@" > "$log" 2>&1 &
    PROC_PIDS+=($!)
    PROC_NAMES+=("$name")
}

proc_pid() {  # the pid of NAME (empty if unknown)
    local i
    for i in "${!PROC_NAMES[@]}"; do
        [[ "${PROC_NAMES[$i]}" == "$1" ]] && { echo "${PROC_PIDS[$i]}"; return; }
    done
}

_proc_group_alive() {  # any process left in the group of pid $1
    pgrep -r R,S,D,T,t,I -g "$1" > /dev/null 2>&1
}

_proc_stop_pids() {  # SIGNAL PID NAME [PID NAME ...]
    local sig="$1"
    shift
    local -a pids=() names=()
    while [[ $# -gt 0 ]]; do pids+=("$1"); names+=("$2"); shift 2; done
    local i
    for i in "${!pids[@]}"; do kill -"$sig" -- "-${pids[$i]}" 2>/dev/null; done
    local deadline=$((SECONDS + PROC_STOP_BOUND_S))
    for i in "${!pids[@]}"; do
        while _proc_group_alive "${pids[$i]}" && ((SECONDS < deadline)); do sleep 0.05; done
        if _proc_group_alive "${pids[$i]}"; then
            echo "[processes] WARNING: ${names[$i]} (pid ${pids[$i]}) did not stop within" \
                "${PROC_STOP_BOUND_S} s of SIG$sig: SIGKILL" >&2
            kill -KILL -- "-${pids[$i]}" 2>/dev/null
        fi
        wait "${pids[$i]}" 2>/dev/null
    done
}

proc_stop() {  # NAME [SIGNAL]
    local pid
    pid="$(proc_pid "$1")"
    [[ -n "$pid" ]] && _proc_stop_pids "${2:-TERM}" "$pid" "$1"
    return 0
}

proc_stop_all() {  # [SIGNAL]
    local -a args=()
    local i
    for i in "${!PROC_PIDS[@]}"; do args+=("${PROC_PIDS[$i]}" "${PROC_NAMES[$i]}"); done
    ((${#args[@]})) && _proc_stop_pids "${1:-TERM}" "${args[@]}"
    return 0
}
