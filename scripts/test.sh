#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the whole test suite: the full build in
# build/, then the cores alone without Fast DDS (-DHIL_WITH_DDS=OFF) in build-nodds/.
# Arguments go to both ctest runs (e.g. -R Lockstep).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
# Stale shared-memory segments of crashed runs would only waste /dev/shm.
command -v fastdds >/dev/null && fastdds shm clean >/dev/null 2>&1 || true
ctest --test-dir build --output-on-failure -j2 "$@"
./scripts/build.sh --no-dds
ctest --test-dir build-nodds --output-on-failure -j2 "$@"
