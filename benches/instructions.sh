#!/usr/bin/env bash
# Instructions per call of every dynamics algorithm, counted by callgrind (stable on a shared
# machine, unlike times). Usage: benches/instructions.sh [ROBOT...]  (default: kr210 ur5 ur10)
set -euo pipefail
cd "$(dirname "$0")/.."
command -v valgrind >/dev/null || { echo "valgrind is not installed (apt-get install valgrind)"; exit 1; }
cargo build --release --no-default-features --example instruction_probe >/dev/null
probe="${CARGO_TARGET_DIR:-target}/release/examples/instruction_probe"
robots=("$@"); [ ${#robots[@]} -gt 0 ] || robots=(kr210 ur5 ur10)
out=$(mktemp -d)
count() { # algorithm robot scalar calls -> instructions inside measured_calls
  valgrind --tool=callgrind --toggle-collect='*measured_calls*' --callgrind-out-file="$out/cg" \
    "$probe" "$1" "$2" "$3" "$4" >/dev/null 2>&1
  awk '/^summary:/ {print $2}' "$out/cg"
}
# Pinocchio's side, when benches/peers/run.sh has built it: whole-program counts at two pass
# counts over the same 100 states, differenced, so parsing and set-up cancel.
pinocchio=benches/peers/build/pinocchio_bench
urdf_of() { case "$1" in kr210) echo crates/dynamics/data/kr210l150.urdf ;; *) echo "crates/dynamics/tests/fixtures/urdf/$1.urdf" ;; esac; }
pinocchio_count() { # algorithm robot passes
  valgrind --tool=callgrind --callgrind-out-file="$out/pg" "$pinocchio" "$(urdf_of "$2")" tool0 \
    "$out/states.txt" --algos "$1" --iters "$3" --repeats 1 >/dev/null 2>&1
  awk '/^summary:/ {print $2}' "$out/pg"
}
if [ -x "$pinocchio" ]; then
  awk 'BEGIN { srand(1); print 6, 100; for (s = 0; s < 100; s++) { line = "";
    for (k = 0; k < 24; k++) { r = rand(); v = (k < 6) ? 3*r - 1.5 : (k < 12) ? 4*r - 2 : (k < 18) ? 10*r - 5 : 200*r - 100;
      line = line sprintf("%.17g ", v) } print line } }' > "$out/states.txt"
fi
printf '%-8s %-4s %-17s %12s %12s %8s\n' robot type algorithm zerog pinocchio ratio
for robot in "${robots[@]}"; do
  for scalar in f64 f32; do
    for algo in rnea gravity mass_matrix coriolis forward_dynamics regressor; do
      # Difference of two call counts removes the fixed cost of entering the loop.
      a=$(count "$algo" "$robot" "$scalar" 100); b=$(count "$algo" "$robot" "$scalar" 300)
      z=$(echo "($b - $a) / 200" | bc -l)
      p=-; r=-
      if [ -x "$pinocchio" ] && [ "$scalar" = f64 ]; then
        pa=$(pinocchio_count "$algo" "$robot" 2); pb=$(pinocchio_count "$algo" "$robot" 6)
        p=$(printf '%.0f' "$(echo "($pb - $pa) / 400" | bc -l)"); r=$(printf '%.2fx' "$(echo "$p / $z" | bc -l)")
      fi
      printf '%-8s %-4s %-17s %12.0f %12s %8s\n' "$robot" "$scalar" "$algo" "$z" "$p" "$r"
    done
  done
done
rm -rf "$out"
