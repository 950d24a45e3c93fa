#!/usr/bin/env bash
# Installs what the testbed needs from Debian's packages (idempotent, safe to rerun).
set -euo pipefail
pkgs=(build-essential cmake libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
      libeigen3-dev libyaml-cpp-dev libgtest-dev libmodbus-dev socat libcli11-dev nlohmann-json3-dev
      iproute2 libsqlite3-dev libssl-dev gnuplot-nox ccache)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "installing: ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
