#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
# Stale shared-memory segments of crashed runs would only waste /dev/shm.
command -v fastdds >/dev/null && fastdds shm clean >/dev/null 2>&1 || true
ctest --test-dir build --output-on-failure -j2 "$@"
