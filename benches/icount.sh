#!/usr/bin/env bash
# Deterministic instruction counts of the benchmark configurations (callgrind), per
# contact-step: `benches/icount.sh [STEPS] [CONFIGS...]` (default 200 steps, all 10 rows of
# `dustmd bench`). Needs valgrind; builds the profile probe (benches/probes/profile.rs, target/release/examples/profile)
# in release mode first.
set -euo pipefail
cd "$(dirname "$0")/.."
steps=${1:-200}
shift || true
configs=${*:-0 1 2 3 4 5 6 7 8 9}
cargo build --release -j1 --example profile >/dev/null 2>&1
out=$(mktemp -d)
printf "%-3s %-24s %14s %12s\n" "#" "configuration" "Ir (steps)" "Ir/contact"
for c in $configs; do
  info=$(valgrind --tool=callgrind --callgrind-out-file="$out/cg.$c" \
    --toggle-collect='*measured_steps*' target/release/examples/profile "$c" "$steps" 2>/dev/null)
  name=$(echo "$info" | sed -E 's/^config [0-9]+ \(([^)]*\)?)\).*/\1/')
  contacts=$(echo "$info" | sed -E 's/.* ([0-9]+) contacts.*/\1/')
  ir=$(callgrind_annotate "$out/cg.$c" 2>/dev/null | awk '/PROGRAM TOTALS/ && !done {gsub(",","",$1); print $1; done=1}')
  per=$(awk -v ir="$ir" -v s="$steps" -v c="$contacts" 'BEGIN{printf "%.1f", ir/(s*c)}')
  printf "%-3s %-24s %14s %12s\n" "$c" "$name" "$ir" "$per"
done
echo "(callgrind output in $out)"
