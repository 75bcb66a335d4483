#!/usr/bin/env bash
# Builds the consumer project against mixedloop, the way `mode` says, and runs it.
#   check_consumer.sh find_package|add_subdirectory|core SOURCE_DIR WORK_DIR
# core: mixedloop configured and installed as on a machine with Eigen and nothing else of ours
# (MIXEDLOOP_BUILD_IO=OFF, nlohmann-json, urdfdom and tinyxml2 hidden from CMake), then a consumer
# of mixedloop::core alone, with the same packages hidden.
set -euo pipefail
mode=$1 src=$2 work=$3
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work" && mkdir -p "$work"
gen=()
command -v ninja >/dev/null && gen=(-G Ninja)
case "$mode" in
  find_package)
    cmake -S "$src" -B "$work/lib" "${gen[@]}" -DCMAKE_BUILD_TYPE=Release \
      -DMIXEDLOOP_BUILD_TESTS=OFF -DMIXEDLOOP_BUILD_APPS=OFF -DCMAKE_INSTALL_PREFIX="$work/prefix" >/dev/null
    cmake --build "$work/lib" -j 2 >/dev/null
    cmake --install "$work/lib" >/dev/null
    cmake -S "$here/consumer" -B "$work/consumer" "${gen[@]}" -DCMAKE_BUILD_TYPE=Release \
      -DCONSUME=find_package -DCMAKE_PREFIX_PATH="$work/prefix"
    ;;
  core)
    hide=(-DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON -DCMAKE_DISABLE_FIND_PACKAGE_urdfdom=ON
          -DCMAKE_DISABLE_FIND_PACKAGE_tinyxml2=ON)
    cmake -S "$src" -B "$work/lib" "${gen[@]}" -DCMAKE_BUILD_TYPE=Release -DMIXEDLOOP_BUILD_IO=OFF \
      "${hide[@]}" -DCMAKE_INSTALL_PREFIX="$work/prefix" >/dev/null
    cmake --install "$work/lib" >/dev/null
    if [ -n "$(find "$work/prefix" -name mixedloopIoTargets.cmake)" ]; then
      echo "the core-only install has the io targets" >&2; exit 1
    fi
    cmake -S "$here/consumer_core" -B "$work/consumer" "${gen[@]}" -DCMAKE_BUILD_TYPE=Release \
      "${hide[@]}" -DCMAKE_PREFIX_PATH="$work/prefix"
    cmake --build "$work/consumer" -j 2
    "$work/consumer/core_consumer"
    exit 0
    ;;
  add_subdirectory)
    cmake -S "$here/consumer" -B "$work/consumer" "${gen[@]}" -DCMAKE_BUILD_TYPE=Release \
      -DCONSUME=add_subdirectory -DMIXEDLOOP_SOURCE="$src"
    ;;
  *) echo "unknown mode $mode" >&2; exit 2 ;;
esac
cmake --build "$work/consumer" -j 2
"$work/consumer/consumer"
