#!/usr/bin/env bash
# Three "hosts" on one machine: network namespaces joined by veth pairs to a bridge (in a
# namespace of its own, so the host's network is never touched), each with a private
# /dev/shm so that nothing passes through shared memory. The plant runs in the first,
# the controller in the second, the gateway and hil run's recorder in the third, all with
# `transport: network` on 10.77.0.0/24. The P1 loop is closed with the discovery MODE
# given (multicast | server | unicast) and must give the same timeseries.csv as the
# in-process run; with multicast the bench is secured by DDS-Security.
#
#   netns_p1.sh BIN_DIR SOURCE_DIR MODE
#
# Exit 77 (ctest: skipped) with the reason when namespaces are not permitted here.
set -u
BIN=$1 SRC=$2 MODE=$3
SKIP=77
say() { echo "netns_p1 [$MODE]: $*"; }
skip() { say "SKIPPED: $*"; exit $SKIP; }

[ "$(id -u)" = 0 ] || skip "needs root (CAP_NET_ADMIN and CAP_SYS_ADMIN) to create network namespaces; CI runs as root"
command -v ip >/dev/null || skip "iproute2 (ip) is not installed"
command -v unshare >/dev/null || skip "unshare (util-linux) is not installed"

TAG=h$$${MODE:0:1}                 # unique per run: interface names stay within 15 characters
NS_BR=${TAG}br NS=("${TAG}a" "${TAG}b" "${TAG}c")
ADDR=(10.77.0.1 10.77.0.2 10.77.0.3)
WORK=$(mktemp -d /tmp/hil-netns-XXXXXX)
PIDS=()
cleanup() {
  for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null; done
  wait 2>/dev/null
  for n in "${NS[@]}" "$NS_BR"; do ip netns del "$n" 2>/dev/null; done
  [ -n "${HIL_KEEP:-}" ] || rm -rf "$WORK"
}
trap cleanup EXIT

ip netns add "$NS_BR" 2>"$WORK/err" || skip "ip netns add failed: $(cat "$WORK/err")"
ip netns exec "$NS_BR" ip link add br0 type bridge || skip "cannot create a bridge in a namespace"
ip netns exec "$NS_BR" ip link set br0 up
for i in 0 1 2; do
  n=${NS[$i]}
  ip netns add "$n" || skip "ip netns add $n failed"
  # veth pair: one end in the host's namespace, the other on the bridge.
  ip link add "${n}h" netns "$n" type veth peer name "${n}p" netns "$NS_BR" || skip "cannot create veth pairs"
  ip netns exec "$NS_BR" ip link set "${n}p" master br0 up
  ip netns exec "$n" ip link set lo up
  ip netns exec "$n" ip addr add "${ADDR[$i]}/24" dev "${n}h"
  ip netns exec "$n" ip link set "${n}h" up
  # Multicast discovery leaves by this interface (there is no default route here).
  ip netns exec "$n" ip route add 224.0.0.0/4 dev "${n}h"
done
ip netns exec "${NS[0]}" unshare --mount sh -c 'mount -t tmpfs tmpfs /dev/shm' 2>"$WORK/err" ||
  skip "cannot give each namespace its own /dev/shm: $(cat "$WORK/err")"
if command -v ping >/dev/null; then
  ip netns exec "${NS[0]}" ping -c 1 -W 2 "${ADDR[2]}" >/dev/null || { say "FAILED: 10.77.0.1 cannot reach 10.77.0.3 over the bridge"; exit 1; }
fi

# A test domain of the suite's allocator (tests/support/test_domain.hpp), held while we run.
mkdir -p /tmp/hil-test-domains
DOMAIN=
for d in $(seq 100 199); do
  exec 9>"/tmp/hil-test-domains/$d.lock"
  if flock -n 9; then DOMAIN=$d; break; fi
done
[ -n "$DOMAIN" ] || { say "FAILED: no free test domain"; exit 1; }

# Multicast discovery runs secured (a lab keystore made here, each host the identity of
# its process: a network is where DDS-Security matters); unicast and the discovery
# server run with `security: off` written out, as a lab without a keystore must.
if [ "$MODE" = multicast ]; then
  "$BIN/hil" security init "$WORK/keys" >"$WORK/keys.log" 2>&1 || { say "FAILED: hil security init"; cat "$WORK/keys.log"; exit 1; }
  for r in plant controller gateway recorder; do
    "$BIN/hil" security add "$WORK/keys" $r $r >>"$WORK/keys.log" 2>&1 || { say "FAILED: hil security add $r"; cat "$WORK/keys.log"; exit 1; }
  done
fi

# One scenario file per host: the P1 scenario with its dds section for that host.
for i in 0 1 2; do
  f="$WORK/host$i.yaml"
  awk '/^dds:/ {skip=1; next} skip && /^[^ #]/ {skip=0} !skip' "$SRC/scenarios/gcmg_roll90.yaml" >"$f"
  {
    echo "dds:"
    echo "  domain_id: $DOMAIN"
    echo "  partition: netns"
    echo "  transport: network"
    echo "  interfaces: [${ADDR[$i]}]"
    if [ "$MODE" = multicast ]; then echo "  security: {keystore: $WORK/keys}"; else echo "  security: off"; fi
    if [ "$MODE" = server ]; then
      echo "  discovery: server"
      echo "  discovery_server: [\"${ADDR[0]}:11811\"]"
    elif [ "$MODE" = unicast ]; then
      echo "  discovery: unicast"
      others=$(for j in 0 1 2; do [ $j = $i ] || printf '%s, ' "${ADDR[$j]}"; done)
      echo "  peers: [${others%, }]"
    else
      echo "  discovery: multicast"
    fi
  } >>"$f"
done

# Runs a command in host i's namespace with a private /dev/shm (ip, unshare and sh each
# exec the next, so a background job's pid is the command's own).
on() {
  local i=$1; shift
  ip netns exec "${NS[$i]}" unshare --mount sh -c 'mount -t tmpfs tmpfs /dev/shm && exec "$@"' sh "$@"
}
bg_on() { exec ip netns exec "${NS[$1]}" unshare --mount sh -c 'mount -t tmpfs tmpfs /dev/shm && shift && exec "$@"' sh "$@"; }

if [ "$MODE" = server ]; then
  bg_on 0 "$BIN/hil" discovery-server --listen "${ADDR[0]}:11811" --domain "$DOMAIN" >"$WORK/server.log" 2>&1 &
  PIDS+=($!)
fi
PEERS=plant,controller,gateway,recorder
run_three() {
  bg_on 0 "$BIN/hil-plant" --config "$WORK/host0.yaml" --peers $PEERS --partition netns >"$WORK/plant.log" 2>&1 &
  PIDS+=($!)
  bg_on 1 "$BIN/hil-controller" --config "$WORK/host1.yaml" --peers $PEERS --partition netns >"$WORK/controller.log" 2>&1 &
  PIDS+=($!)
  on 2 "$BIN/hil" run "$WORK/host2.yaml" --external plant,controller --partition netns --out "$WORK/net" \
    >"$WORK/run.log" 2>&1
  code=$?
}
run_three
# Fast DDS 2.9.1 sometimes never completes one pair's DDS-Security handshake; the start
# handshake says so and the run fails with exit 2 (docs/fastdds.md#security-handshake-stall).
# That case, and only that, is run once more, and said.
if [ $code = 2 ] && grep -q "not authenticated: its DDS-Security handshake has not completed" "$WORK"/*.log; then
  say "a DDS-Security handshake stalled (docs/fastdds.md#security-handshake-stall): once more"
  for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null; wait "$p" 2>/dev/null; done
  PIDS=()  # (only the multicast mode runs secured: no discovery server to start again)
  rm -rf "$WORK/net"
  run_three
fi
"$BIN/hil" run "$SRC/scenarios/gcmg_roll90.yaml" --in-process --out "$WORK/local" >"$WORK/local.log" 2>&1 ||
  { say "FAILED: the in-process run failed"; cat "$WORK/local.log"; exit 1; }

fail() {
  say "FAILED: $*"
  for f in run plant controller server; do
    [ -f "$WORK/$f.log" ] && { echo "--- $f.log"; tail -n 30 "$WORK/$f.log"; }
  done
  [ -d "$WORK/net/logs" ] && for f in "$WORK"/net/logs/*; do echo "--- $f"; tail -n 20 "$f"; done
  exit 1
}
[ $code = 0 ] || fail "hil run exited $code"
grep -q "Verdict: ok" "$WORK/run.log" || fail "no 'Verdict: ok' from hil run"
cmp "$WORK/net/timeseries.csv" "$WORK/local/timeseries.csv" ||
  fail "timeseries.csv across three namespaces differs from the in-process run"
rows=$(($(wc -l <"$WORK/net/timeseries.csv") - 1))
# The samples crossed the bridge: bytes received on every host's interface.
for i in 0 1 2; do
  rx=$(ip netns exec "${NS[$i]}" cat "/sys/class/net/${NS[$i]}h/statistics/rx_bytes")
  [ "$rx" -gt 500000 ] || fail "only $rx bytes arrived on ${ADDR[$i]}: the loop did not run over the network"
  say "${ADDR[$i]} received $rx bytes"
done
if [ "$MODE" = server ]; then
  grep -q "+ plant" "$WORK/server.log" || fail "the discovery server never saw the plant"
fi
sec=$([ "$MODE" = multicast ] && echo ", DDS-Security on" || echo ", security off")
say "ok: $rows rows over 3 namespaces ($MODE discovery$sec) equal to the in-process run, byte for byte"
