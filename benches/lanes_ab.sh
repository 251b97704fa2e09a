#!/bin/bash
# Lane kernel off vs on (DUSTMD_LANES=0 vs default), best-of-N CPU seconds of examples/profile,
# interleaved: benches/lanes_ab.sh [ROW] [STEPS] [BALL_RADIUS] [N] (default 4 4000 8e-6 5).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -j1 --example profile >/dev/null 2>&1
row=${1:-4}; steps=${2:-4000}; rad=${3:-8e-6}; n=${4:-5}
off=99; on=99
for r in $(seq $n); do
  a=$(DUSTMD_LANES=0 target/release/examples/profile $row $steps $rad 2>&1 | tail -1 | grep -o "cpu [0-9.]*" | cut -d' ' -f2)
  b=$(target/release/examples/profile $row $steps $rad 2>&1 | tail -1 | grep -o "cpu [0-9.]*" | cut -d' ' -f2)
  off=$(python3 -c "print(min($off,$a))"); on=$(python3 -c "print(min($on,$b))")
done
python3 -c "print(f'row $row: lanes off {$off:.3f} s, on {$on:.3f} s, off/on {$off/$on:.2f}')"
