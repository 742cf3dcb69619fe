#!/usr/bin/env bash
# Instructions per call of every dynamics algorithm, counted by callgrind (stable on a shared
# machine, unlike times). Usage: benches/instructions.sh [ROBOT...]  (default: kr210 ur5 ur10)
set -euo pipefail
cd "$(dirname "$0")/.."
command -v valgrind >/dev/null || { echo "valgrind is not installed (apt-get install valgrind)"; exit 1; }
cargo build --release --no-default-features --example instruction_probe >/dev/null
probe=target/release/examples/instruction_probe
robots=("$@"); [ ${#robots[@]} -gt 0 ] || robots=(kr210 ur5 ur10)
out=$(mktemp -d)
count() { # algorithm robot scalar calls -> instructions inside measured_calls
  valgrind --tool=callgrind --toggle-collect='*measured_calls*' --callgrind-out-file="$out/cg" \
    "$probe" "$1" "$2" "$3" "$4" >/dev/null 2>&1
  awk '/^summary:/ {print $2}' "$out/cg"
}
printf '%-8s %-4s %-17s %12s\n' robot type algorithm instr/call
for robot in "${robots[@]}"; do
  for scalar in f64 f32; do
    for algo in rnea gravity mass_matrix coriolis forward_dynamics regressor; do
      # Difference of two call counts removes the fixed cost of entering the loop.
      a=$(count "$algo" "$robot" "$scalar" 100); b=$(count "$algo" "$robot" "$scalar" 300)
      printf '%-8s %-4s %-17s %12.0f\n' "$robot" "$scalar" "$algo" "$(echo "($b - $a) / 200" | bc -l)"
    done
  done
done
rm -rf "$out"
