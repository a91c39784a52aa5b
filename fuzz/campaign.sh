#!/usr/bin/env bash
# The open-ended half of the robustness campaign, bounded: builds every cargo-fuzz target,
# seeds the corpora (seed.sh), then runs each target for SECONDS of wall time and prints one
# line per target (executions, CPU seconds, corpus entries, crashes). Figures go to
# BENCHMARKS.md (Robustness). Needs nightly and cargo-fuzz (see README.md).
#
#   fuzz/campaign.sh [SECONDS=600] [TARGET...]
#   CORE=1 NICE=19 fuzz/campaign.sh 900      # one core, yielding to everything else
#   SANITIZER=address fuzz/campaign.sh        # default none: the readers are safe Rust, where
#                                             # a panic, an abort or a stack overflow is the bug
#                                             # and libFuzzer catches each without ASan
set -euo pipefail
cd "$(dirname "$0")"
seconds=${1:-600}
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(cdr_decode bus_receive aircraft session pilot_script node_config mcap)
run=()
[ -n "${CORE:-}" ] && run+=(taskset -c "$CORE")
[ -n "${NICE:-}" ] && run+=(nice -n "$NICE")
sanitizer=${SANITIZER:-none}
"${run[@]}" cargo +nightly fuzz build --release --sanitizer "$sanitizer"
./seed.sh
mkdir -p logs
printf '%-14s %8s %12s %8s %8s %s\n' target wall_s execs cpu_s corpus crashes
for t in "${targets[@]}"; do
  dict=()
  case $t in aircraft|session|pilot_script|node_config) dict=(-dict=toml.dict) ;; esac
  log=logs/$t.log
  start=$(date +%s)
  /usr/bin/time -f '%U %S' -o "logs/$t.time" "${run[@]}" cargo +nightly fuzz run --release --sanitizer "$sanitizer" "$t" "corpus/$t" -- \
    -max_total_time="$seconds" -rss_limit_mb=4096 -timeout=10 -print_final_stats=1 "${dict[@]}" >"$log" 2>&1 || true
  wall=$(( $(date +%s) - start ))
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')
  # The last line: /usr/bin/time puts "Command exited with non-zero status" first on a crash.
  cpu=$(tail -n 1 "logs/$t.time" 2>/dev/null | awk '{printf "%.0f", $1 + $2}' || echo '?')
  corpus=$(find "corpus/$t" -type f | wc -l)
  crashes=$(find "artifacts/$t" -type f 2>/dev/null | wc -l)
  printf '%-14s %8s %12s %8s %8s %s\n' "$t" "$wall" "$execs" "$cpu" "$corpus" "$crashes"
done
