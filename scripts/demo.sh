#!/usr/bin/env bash
# Installs the dependencies, builds, and runs P1's GCMG -90 deg roll through the
# three processes (plant, controller, gateway) over DDS on this host only.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
exec build/bin/hil run scenarios/gcmg_roll90.yaml --out build/runs/gcmg_roll90 "$@"
