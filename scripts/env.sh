# shellcheck shell=bash
# Source me (from any cwd):   source scripts/env.sh
#
# Default: activates .venv (ROS 2 Jazzy from PyPI wheels, made by scripts/setup.sh), puts the
# venv's ament prefix on AMENT_PREFIX_PATH/CMAKE_PREFIX_PATH and sources the built workspace
# (ros2_ws/install/local_setup.sh), so rclpy, snake_msgs, snake_sim and snake_gait_controller
# import and the executables in ros2_ws/install/<pkg>/lib/<pkg>/ run.
#
# SNAKE_USE_SYSTEM_ROS=1: use a system ROS 2 install instead of the venv (docker image, a
# machine with apt ROS): sources /opt/ros/$ROS_DISTRO/setup.bash (ROS_DISTRO default jazzy),
# then the workspace.
#
# Never exits or changes the options of the calling shell; returns non-zero, with one line on
# stderr saying what to do, when anything fails. Works from a path with spaces.

# Prepend value to the :-list variable $1 unless it is there already.
_snake_env_prepend() {
    local current
    eval "current=\"\${$1:-}\""
    case ":$current:" in
        *":$2:"*) ;;
        *) export "$1=$2${current:+:$current}" ;;
    esac
}

# Apply one colcon .dsv file of the package installed at prefix $1 (file $2).
_snake_env_dsv() {
    local prefix="$1" file="$2" line kind rest var sub
    if [ ! -r "$file" ]; then
        echo "env.sh: cannot read $file: rebuild with 'bash scripts/setup.sh'" >&2
        return 1
    fi
    while IFS= read -r line || [ -n "$line" ]; do
        [ -z "$line" ] && continue
        kind="${line%%;*}"
        rest="${line#*;}"
        case "$kind" in
            source)  # x.sh and x.dsv describe the same: apply the .dsv
                rest="${rest%.sh}"
                rest="${rest%.dsv}.dsv"
                if [ -f "$prefix/$rest" ]; then
                    _snake_env_dsv "$prefix" "$prefix/$rest" || return 1
                fi
                ;;
            prepend-non-duplicate | prepend-non-duplicate-if-exists)
                var="${rest%%;*}"
                sub="${rest#*;}"
                if [ "$kind" = prepend-non-duplicate-if-exists ] && [ ! -e "$prefix/$sub" ]; then
                    continue
                fi
                _snake_env_prepend "$var" "$prefix${sub:+/$sub}"
                ;;
            *)
                echo "env.sh: $file: cannot apply '$line'" >&2
                return 1
                ;;
        esac
    done <"$file"
}

_snake_env_main() {
    local root venv ws distro
    root="$(cd "$(dirname "${BASH_SOURCE[0]:-$0}")/.." && pwd)" || return 1
    venv="$root/.venv"
    ws="$root/ros2_ws/install"

    if [ "${SNAKE_USE_SYSTEM_ROS:-0}" = 1 ]; then
        distro="${ROS_DISTRO:-jazzy}"
        if [ ! -f "/opt/ros/$distro/setup.bash" ]; then
            echo "env.sh: SNAKE_USE_SYSTEM_ROS=1 but /opt/ros/$distro/setup.bash is missing" >&2
            return 1
        fi
        # shellcheck disable=SC1090
        . "/opt/ros/$distro/setup.bash" || return 1
    else
        if [ ! -f "$venv/bin/activate" ]; then
            echo "env.sh: $venv is missing: run 'bash scripts/setup.sh' (or 'make setup') first" >&2
            return 1
        fi
        # shellcheck disable=SC1091
        . "$venv/bin/activate" || return 1
        case ":${AMENT_PREFIX_PATH:-}:" in
            *":$venv:"*) ;;
            *) export AMENT_PREFIX_PATH="$venv${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}" ;;
        esac
        case ":${CMAKE_PREFIX_PATH:-}:" in
            *":$venv:"*) ;;
            *) export CMAKE_PREFIX_PATH="$venv${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}" ;;
        esac
        export ROS_VERSION=2 ROS_PYTHON_VERSION=3
        export ROS_DISTRO="${ROS_DISTRO:-jazzy}"
        # The ROS wheels' .pth re-executes every Python process once to set LD_LIBRARY_PATH;
        # set it here, once, so each process starts once (saves ~0.1 s per process).
        if [ -z "${_ROS_WHEELS_BOOTSTRAP_COMPLETE:-}" ]; then
            local ld
            ld="$(_ROS_WHEELS_BOOTSTRAP_COMPLETE=1 "$venv/bin/python" -c \
                'from ros_wheels_bootstrapper import get_ros_paths; print(get_ros_paths())')" \
                || return 1
            export LD_LIBRARY_PATH="$ld" _ROS_WHEELS_BOOTSTRAP_COMPLETE=1
        fi
    fi

    # The workspace's environment, read from the packages' .dsv files (what colcon's
    # local_setup.sh does, but quoted: colcon's script breaks on a path with spaces).
    if [ ! -f "$ws/local_setup.sh" ]; then
        echo "env.sh: $ws/local_setup.sh is missing: run 'bash scripts/setup.sh' first" >&2
        return 1
    fi
    local pkg pkgs
    # tf2_msgs: the workspace's message-only package where no ROS install has it (the venv);
    # a system install brings its own (the Dockerfile builds with --packages-skip tf2_msgs).
    pkgs="snake_msgs snake_model snake_ros_common snake_bags snake_study snake_sim"
    pkgs="$pkgs snake_gait_controller snake_bringup snake_mujoco"
    if [ "${SNAKE_USE_SYSTEM_ROS:-0}" != 1 ] || [ -d "$ws/tf2_msgs" ]; then
        pkgs="tf2_msgs $pkgs"
    fi
    for pkg in $pkgs; do
        if [ ! -f "$ws/$pkg/share/$pkg/package.dsv" ]; then
            echo "env.sh: $ws/$pkg is not built: run 'bash scripts/setup.sh'" >&2
            return 1
        fi
        _snake_env_dsv "$ws/$pkg" "$ws/$pkg/share/$pkg/package.dsv" || return 1
    done
    export COLCON_PREFIX_PATH="$ws${COLCON_PREFIX_PATH:+:$COLCON_PREFIX_PATH}"

    # The engine's matrices are tiny: threaded BLAS only spins (a 64-link SVD took 100 ms
    # instead of 1 ms on a loaded machine); one thread per process, sweeps use processes.
    export OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}"
    # The PyPI wheels ship Fast DDS only; a system install may default to it as well.
    export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
    export SNAKE_ROOT="$root"
    return 0
}

# Run with the caller's errexit/nounset switched off (ROS setup scripts are not nounset-safe),
# then switch back on what the caller had on.
_snake_env_flags="$-"
set +eu
_snake_env_main
_snake_env_rc=$?
case "$_snake_env_flags" in *e*) set -e ;; esac
case "$_snake_env_flags" in *u*) set -u ;; esac
unset _snake_env_flags
unset -f _snake_env_main _snake_env_dsv _snake_env_prepend
# `return` works when sourced; the fallback keeps `bash scripts/env.sh` harmless.
# shellcheck disable=SC2317
return "$_snake_env_rc" 2>/dev/null || true
