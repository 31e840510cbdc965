# Source this file (bash): `source scripts/env.sh`. Gives a shell in which every node
# executable and project CLI runs without ros2cli: PATH, PYTHONPATH, LD_LIBRARY_PATH,
# AMENT_PREFIX_PATH, and the RMW. Run scripts/setup.sh once first.
case $- in *u*) _tg_nounset=1; set +u ;; *) _tg_nounset=0 ;; esac
_tg_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
_tg_venv="$_tg_root/.venv"
if [[ ! -x "$_tg_venv/bin/python" || ! -f "$_tg_root/install/setup.bash" ]]; then
    echo "[env] not set up yet: run $_tg_root/scripts/setup.sh first" >&2
    [[ $_tg_nounset == 1 ]] && set -u
    return 1 2>/dev/null || exit 1
fi
_tg_mode="$(cat "$_tg_venv/.tensegrity-mode" 2>/dev/null || echo wheels)"
if [[ "$_tg_mode" == system ]]; then
    source "${TENSEGRITY_ROS_DIR:-/opt/ros/jazzy}/setup.bash"
else
    export AMENT_PREFIX_PATH="$_tg_venv${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
    export CMAKE_PREFIX_PATH="$_tg_venv${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
    _tg_site="$("$_tg_venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
    _tg_libs="$_tg_venv/lib"
    for _d in "$_tg_site"/ros_*.libs; do [[ -d "$_d" ]] && _tg_libs="$_tg_libs:$_d"; done
    export LD_LIBRARY_PATH="$_tg_libs${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
    # rclpy's wheel re-executes python to set LD_LIBRARY_PATH unless told it is done.
    export _ROS_WHEELS_BOOTSTRAP_COMPLETE=1
    export ROS_DISTRO=jazzy ROS_VERSION=2 ROS_PYTHON_VERSION=3
    unset _tg_site _tg_libs _d
fi
export PATH="$_tg_venv/bin:$PATH"
export VIRTUAL_ENV="$_tg_venv"
# The workspace overlay (colcon's own script: PYTHONPATH, AMENT_PREFIX_PATH, libraries).
COLCON_CURRENT_PREFIX="$_tg_root/install" source "$_tg_root/install/setup.bash"
# ament_python node executables live in install/<pkg>/lib/<pkg>: put them on PATH so that
# `controller`, `force_lookup`, ... and the tensegrity-* CLIs run like commands.
for _d in "$_tg_root"/install/tensegrity_*/lib/tensegrity_*; do
    [[ -d "$_d" ]] && PATH="$_d:$PATH"
done
export PATH
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
export TENSEGRITY_ROOT="$_tg_root"
unset _tg_root _tg_venv _tg_mode _d
[[ $_tg_nounset == 1 ]] && set -u
unset _tg_nounset
