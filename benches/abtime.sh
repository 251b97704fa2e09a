#!/usr/bin/env bash
# Interleaved timing comparison of two builds of the profile probe (benches/probes/profile.rs,
# target/release/examples/profile) on the same machine:
# `benches/abtime.sh OLD NEW [ROUNDS] [STEPS] [CONFIGS...]`. Runs OLD and NEW alternately
# ROUNDS times per configuration and prints the fastest wall-clock and thread-CPU time of each
# and NEW/OLD. On a busy machine only these ratios (measured interleaved) mean anything; the CPU
# time ratio is the less disturbed one (time spent descheduled is not counted).
set -euo pipefail
old=$1; new=$2; rounds=${3:-7}; steps=${4:-2000}
shift 4 || shift $#
configs=${*:-0 4 9}
printf "%-3s %10s %10s %8s   %10s %10s %8s\n" "#" "old wall" "new wall" "new/old" "old cpu" "new cpu" "new/old"
min() { awk -v a="$1" -v b="$2" 'BEGIN{print (b < a) ? b : a}'; }
for c in $configs; do
  bo=1e9; bn=1e9; co=1e9; cn=1e9
  for ((r = 0; r < rounds; r++)); do
    lo=$("$old" "$c" "$steps"); ln=$("$new" "$c" "$steps")
    bo=$(min "$bo" "$(echo "$lo" | sed -E 's/.*time ([0-9.]+) s.*/\1/')")
    bn=$(min "$bn" "$(echo "$ln" | sed -E 's/.*time ([0-9.]+) s.*/\1/')")
    if [[ $lo == *cpu* ]]; then co=$(min "$co" "$(echo "$lo" | sed -E 's/.*cpu ([0-9.]+) s.*/\1/')"); fi
    if [[ $ln == *cpu* ]]; then cn=$(min "$cn" "$(echo "$ln" | sed -E 's/.*cpu ([0-9.]+) s.*/\1/')"); fi
  done
  printf "%-3s %10.5f %10.5f %8.3f   %10.5f %10.5f %8.3f\n" "$c" "$bo" "$bn" "$(awk -v a="$bo" -v b="$bn" 'BEGIN{print b / a}')" \
    "$co" "$cn" "$(awk -v a="$co" -v b="$cn" 'BEGIN{print b / a}')"
done
