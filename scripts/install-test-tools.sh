#!/usr/bin/env bash
# Installs what only the tests need beyond the testbed's Debian packages: the independent
# MCAP reader (npm's @mcap/core, pinned by tests/support/mcap-reader/package-lock.json)
# into tests/support/mcap-reader/node_modules, with Node.js and npm from Debian when the
# machine has none. Idempotent. The tests themselves never reach the network: without
# this, the MCAP read-back tests skip and say so.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "installing: nodejs npm"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends nodejs npm
fi
dir=tests/support/mcap-reader
stamp="$dir/node_modules/.installed-lock"
if ! cmp -s "$dir/package-lock.json" "$stamp"; then
  (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error)
  cp "$dir/package-lock.json" "$stamp"
fi
