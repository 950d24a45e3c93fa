#!/usr/bin/env bash
# Installs the dependencies (and the tests' own tools), builds, and runs the whole test suite: the full build in
# build/, then the cores alone without Fast DDS (-DHIL_WITH_DDS=OFF) in build-nodds/.
# Arguments go to both ctest runs (e.g. -R Lockstep).
# Both builds compile without debug info (-g; same -O2 code, HIL_DEBUG_INFO=OFF) and through
# ccache when it is installed, with its cache in build/.ccache unless CCACHE_DIR is set: the
# second (no-DDS) build then compiles none of the sources it shares with the first.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/install-test-tools.sh
export HIL_DEBUG_INFO="${HIL_DEBUG_INFO:-OFF}"
if [ -z "${CMAKE_CXX_COMPILER_LAUNCHER:-}" ] && command -v ccache >/dev/null; then
  export CMAKE_CXX_COMPILER_LAUNCHER=ccache
  export CCACHE_DIR="${CCACHE_DIR:-$PWD/build/.ccache}"
  # Paths below the checkout hashed relative to the build directory: build/ and
  # build-nodds/ compile the same files with the same relative paths.
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}"
fi
./scripts/build.sh
# Stale shared-memory segments of crashed runs would only waste /dev/shm.
command -v fastdds >/dev/null && fastdds shm clean >/dev/null 2>&1 || true
ctest --test-dir build --output-on-failure -j2 "$@"
./scripts/build.sh --no-dds
ctest --test-dir build-nodds --output-on-failure -j2 "$@"
