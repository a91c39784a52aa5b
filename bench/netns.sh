#!/usr/bin/env bash
# The default session split over two network namespaces, as over two machines: the node in
# one, the launcher and the bridges in the other, joined by a veth pair (10.77.0.1/30 and
# 10.77.0.2/30, addresses that exist only inside them), over zenoh. Runs it on loopback,
# split, and split with `tc netem` on both ends, in lockstep and in realtime, and prints
# steps/s, the state hash, deadline misses, lateness and command age of each run.
# What node/cli/tests/netns_session.rs asserts, by hand and longer. Needs root.
#
#   sudo bench/netns.sh                       # 10 s lockstep, 10 s realtime, netem 1 ms 1 %
#   LOCKSTEP_S=30 REALTIME_S=60 NETEM="delay 5ms 1ms loss 2%" sudo -E bench/netns.sh
#
# Env: VTOL (default target/release/vtol), LOCKSTEP_S, REALTIME_S, NETEM (tc netem
# arguments), DELAY_MS and LOSS (the same for the user-space link of bench/netns_link.py,
# used when the kernel has no netem), OUT (default a temporary directory), BASE_PORT
# (default 22500; run i takes ports BASE_PORT+10*i and up).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
VTOL=${VTOL:-$ROOT/target/release/vtol}
LOCKSTEP_S=${LOCKSTEP_S:-10}
REALTIME_S=${REALTIME_S:-10}
NETEM=${NETEM:-delay 1ms loss 1%}
DELAY_MS=${DELAY_MS:-1}
LOSS=${LOSS:-0.01}
BASE_PORT=${BASE_PORT:-22500}
OUT=${OUT:-$(mktemp -d /tmp/vtol-netns-bench.XXXXXX)}
mkdir -p "$OUT"
[ -x "$VTOL" ] || { echo "no $VTOL: cargo build --workspace --release --locked" >&2; exit 1; }
[ "$(id -u)" = 0 ] || { echo "needs root (ip netns, tc)" >&2; exit 1; }

NS_NODE=vtol-netns-$$-node NS_BRIDGES=vtol-netns-$$-bridges IF_NODE=vn$$n IF_BRIDGES=vn$$b
LINK_PID=
cleanup() {
  [ -n "$LINK_PID" ] && kill -TERM "$LINK_PID" 2>/dev/null && wait "$LINK_PID" || true
  ip netns del "$NS_NODE" 2>/dev/null || true
  ip netns del "$NS_BRIDGES" 2>/dev/null || true
}
trap cleanup EXIT
ip netns add "$NS_NODE"
ip netns add "$NS_BRIDGES"
ip link add "$IF_NODE" netns "$NS_NODE" type veth peer name "$IF_BRIDGES" netns "$NS_BRIDGES"
ip -n "$NS_NODE" addr add 10.77.0.1/30 dev "$IF_NODE"
ip -n "$NS_BRIDGES" addr add 10.77.0.2/30 dev "$IF_BRIDGES"
for n in "$NS_NODE:$IF_NODE" "$NS_BRIDGES:$IF_BRIDGES"; do
  ip -n "${n%%:*}" link set "${n#*:}" up
  ip -n "${n%%:*}" link set lo up
done

# session_file NAME PORT split|loopback COMMAND_TIMEOUT_S: the default session over zenoh.
session_file() {
  local f=$OUT/$1.toml
  sed -e "s|^name = \"default\"|name = \"$1\"|" \
      -e "s|\"../aircraft/lift_cruise.toml\"|\"$ROOT/aircraft/lift_cruise.toml\"|" \
      -e "s|\"default_pilot.toml\"|\"$ROOT/sessions/default_pilot.toml\"|" \
      -e "s|^kind = \"iceoryx2\"|kind = \"zenoh\"|" \
      -e "s|^command_timeout_s = 0.5|command_timeout_s = $4|" \
      "$ROOT/sessions/default.toml" > "$f"
  if [ "$3" = split ]; then
    sed -i -e "s|^base_port = 7600|base_port = $2\nhost = \"10.77.0.2\"\nzenoh_config = \"$ROOT/sessions/zenoh_across_hosts.json5\"|" \
           -e "s|^\[processes.pilot\]|[processes.node]\nhost = \"10.77.0.1\"\nwrap = [\"ip\", \"netns\", \"exec\", \"$NS_NODE\"]\n\n[processes.pilot]|" "$f"
  else
    sed -i -e "s|^base_port = 7600|base_port = $2|" "$f"
  fi
  echo "$f"
}

i=0
# steps/s: the node's loop (its steps over its own wall time, start-up excluded).
printf '%-44s %-9s %9s %-17s %7s %7s %20s %24s %8s\n' run completed steps/s state_hash misses skipped "lateness p99/max ms" "cmd age p50/p99/max ms" failsafe
# one LABEL split|loopback PACING DURATION_S
one() {
  local label=$1 where=$2 pacing=$3 dur=$4 timeout=2.0
  [ "$pacing" = realtime ] && timeout=0.5   # the default session's; lockstep: above TCP's 0.2 s minimum retransmission timeout
  local name=netns-$$-$i out=$OUT/run-$i
  local f; f=$(session_file "$name" $((BASE_PORT + 10 * i)) "$where" "$timeout")
  i=$((i + 1))
  local cmd=("$VTOL" run "$f" --quiet --output-dir "$out" --pacing "$pacing" --duration-s "$dur")
  [ "$where" = split ] && cmd=(ip netns exec "$NS_BRIDGES" "${cmd[@]}")
  "${cmd[@]}" > "$out.stdout" 2>&1 || echo "  ($label: vtol run failed, see $out.stdout)"
  local node; node=$(grep '^{' "$out/logs/node.log" | tail -1 || true)
  [ -f "$out/summary.json" ] || { echo "$label: no summary"; return; }
  printf '%-44s %-9s %9.0f %-17s %7s %7s %20s %24s %8s\n' "$label" \
    "$(jq -r .completed "$out/summary.json")" "$(echo "$node" | jq -r '.steps / .wall_s')" \
    "$(jq -r .state_stream_hash "$out/summary.json")" "$(jq -r .deadline_misses "$out/summary.json")" \
    "$(jq -r .skipped_steps "$out/summary.json")" \
    "$(echo "$node" | jq -r '"\(.lateness_p99_s*1e3|.*1000|round/1000)/\(.lateness_max_s*1e3|.*1000|round/1000)"')" \
    "$(echo "$node" | jq -r '"\(.command_age_p50_s*1e3|.*1000|round/1000)/\(.command_age_p99_s*1e3|.*1000|round/1000)/\(.command_age_max_s*1e3|.*1000|round/1000)"')" \
    "$(echo "$node" | jq -r .failsafe_entries)"
}

one "loopback lockstep" loopback lockstep "$LOCKSTEP_S"
one "split lockstep" split lockstep "$LOCKSTEP_S"
one "loopback realtime" loopback realtime "$REALTIME_S"
one "split realtime" split realtime "$REALTIME_S"
# shellcheck disable=SC2086
if ip netns exec "$NS_NODE" tc qdisc replace dev "$IF_NODE" root netem $NETEM 2>/dev/null; then
  ip netns exec "$NS_BRIDGES" tc qdisc replace dev "$IF_BRIDGES" root netem $NETEM
  IMPAIRED="netem $NETEM"
else
  # No sch_netem in this kernel: the same addresses on TUN devices, joined in user space.
  for e in "$NS_NODE:$IF_NODE:10.77.0.1:10.77.0.2" "$NS_BRIDGES:$IF_BRIDGES:10.77.0.2:10.77.0.1"; do
    IFS=: read -r n dev addr peer <<< "$e"
    ip -n "$n" addr del "$addr/30" dev "$dev"
    ip -n "$n" tuntap add dev "${dev}t" mode tun
    ip -n "$n" addr add "$addr" peer "$peer" dev "${dev}t"
    ip -n "$n" link set "${dev}t" up
  done
  coproc LINK { exec python3 "$ROOT/bench/netns_link.py" "$NS_NODE" "${IF_NODE}t" "$NS_BRIDGES" "${IF_BRIDGES}t" --delay-ms "$DELAY_MS" --loss "$LOSS"; }
  LINK_PID=$LINK_PID
  read -r ready <&"${LINK[0]}"
  [ "$ready" = ready ] || { echo "netns_link.py did not start" >&2; exit 1; }
  IMPAIRED="user-space link, ${DELAY_MS} ms, loss $LOSS"
fi
one "split lockstep, $IMPAIRED" split lockstep "$LOCKSTEP_S"
one "split realtime, $IMPAIRED" split realtime "$REALTIME_S"
echo "output: $OUT"
