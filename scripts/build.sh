#!/usr/bin/env bash
# Configures and builds everything into build/ (incremental when run again);
# `--no-dds` builds the cores, the in-process runner and the tools without Fast DDS
# into build-nodds/ instead. A compiler launcher such as ccache is used when
# CMAKE_CXX_COMPILER_LAUNCHER is set in the environment; HIL_DEBUG_INFO=OFF in the
# environment builds without debug information (scripts/test.sh sets it; the setting
# stays in the build directory's cache until given again).
set -euo pipefail
cd "$(dirname "$0")/.."
dir=build
opts=()
if [ -n "${HIL_DEBUG_INFO:-}" ]; then
  opts+=(-DHIL_DEBUG_INFO="$HIL_DEBUG_INFO")
fi
if [ "${1:-}" = "--no-dds" ]; then
  dir=build-nodds
  opts+=(-DHIL_WITH_DDS=OFF)
fi
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo "${opts[@]}" >/dev/null
cmake --build "$dir" -j"$(nproc)"
