#!/usr/bin/env bash
# The deployment aids parse: the systemd units under deploy/systemd (systemd-analyze verify,
# with their /opt/hil/bin paths pointed at this build) and deploy/Containerfile (every
# instruction known, FROM first, what it copies and runs exists in the tree).
#   units_parse.sh BIN_DIR SOURCE_DIR
set -u
BIN=$1 SRC=$2
WORK=$(mktemp -d /tmp/hil-units-XXXXXX)
trap 'rm -rf "$WORK"' EXIT
fail() { echo "units_parse: FAILED: $*"; exit 1; }

n=0
for unit in "$SRC"/deploy/systemd/*.service; do
  name=$(basename "$unit")
  sed "s|/opt/hil/bin|$BIN|g" "$unit" >"$WORK/$name"
  grep -q "^ExecStart=$BIN/hil" "$WORK/$name" || fail "$name: no ExecStart of a hil executable"
  exe=$(sed -n "s|^ExecStart=\($BIN/[^ ]*\).*|\1|p" "$WORK/$name")
  [ -x "$exe" ] || fail "$name: $exe is not an executable of this build"
  n=$((n + 1))
done
[ $n -ge 4 ] || fail "expected the units of plant, controller, gateway and the discovery server, found $n"
if command -v systemd-analyze >/dev/null; then
  # Template units are verified as one instance each.
  for f in "$WORK"/*.service; do
    case $f in *@.service) cp "$f" "${f%@.service}@bench0.service" ;; esac
  done
  out=$(cd "$WORK" && SYSTEMD_LOG_LEVEL=warning systemd-analyze verify --man=no ./*@bench0.service ./hil-discovery-server.service 2>&1)
  # Only complaints about our files count (the host's own units may have their own).
  mine=$(echo "$out" | grep -E "hil-[a-z-]+(@bench0)?\.service" | grep -v "Failed to put bus name\|bus\b" || true)
  [ -z "$mine" ] || fail "systemd-analyze verify: $mine"
  echo "units_parse: $n systemd units verified by systemd-analyze"
else
  echo "units_parse: systemd-analyze not installed: the units were checked for their executables only"
fi

# The container recipe.
cf="$SRC/deploy/Containerfile"
first=$(grep -vE '^\s*(#|$)' "$cf" | head -1)
case $first in FROM\ *) ;; *) fail "Containerfile: the first instruction is not FROM: $first" ;; esac
prev=""
while IFS= read -r line; do
  case $line in ''|'#'*) prev=""; continue ;; esac
  if [ -z "$prev" ]; then
    word=${line%% *}
    case $word in FROM|RUN|CMD|LABEL|EXPOSE|ENV|ADD|COPY|ENTRYPOINT|VOLUME|USER|WORKDIR|ARG|ONBUILD|STOPSIGNAL|HEALTHCHECK|SHELL) ;;
      *) fail "Containerfile: unknown instruction '$word'" ;; esac
  fi
  case $line in *\\) prev=1 ;; *) prev="" ;; esac
done <"$cf"
for f in $(grep -o '/src/[A-Za-z0-9_./-]*' "$cf" | sort -u); do
  [ -e "$SRC/${f#/src/}" ] || fail "Containerfile uses $f, which is not in the tree"
done
echo "units_parse: deploy/Containerfile parses"
