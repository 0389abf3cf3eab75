# Source this to use the workspace from a shell: the venv, the colcon install tree and the DDS profile.
#   source scripts/env.sh
# Afterwards `cell maze_sim` and `ros2-run PKG EXE [--ros-args ...]` work as on a robot PC.
_lfo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$_lfo_root/.venv/bin/activate"
# The venv is an ament prefix of its own (the ROS wheels), but nothing sets it.
export AMENT_PREFIX_PATH="$VIRTUAL_ENV"
if [ -f "$_lfo_root/install/setup.bash" ]; then
  source "$_lfo_root/install/setup.bash"
  export AMENT_PREFIX_PATH="$AMENT_PREFIX_PATH:$VIRTUAL_ENV"
fi
export FASTRTPS_DEFAULT_PROFILES_FILE="${FASTRTPS_DEFAULT_PROFILES_FILE:-$_lfo_root/config/dds/fastdds_profile.xml}"
export PATH="$_lfo_root/scripts/bin:$PATH"
unset _lfo_root
