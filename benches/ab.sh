#!/usr/bin/env bash
# Ranks a change by time: the dynamics algorithms' nanoseconds per call at two revisions, side
# by side in one run. Builds this tree's examples/instruction_probe.rs against each revision
# (so both are timed by the same code; it needs the revision's benches/robots.rs and API), then
# runs the two probes interleaved, RUNS times each (default 8), alternating which goes first,
# and keeps each one's best: on a shared machine the best of interleaved runs is what moves
# least with the load. Prints the times and revision A's time over revision B's. Only the
# probe comes from this tree: library changes must be committed to be measured.
# Usage: benches/ab.sh REV_A REV_B [ROBOT] [ALGORITHM...]
#   ROBOT: kr210 (default), ur5 or ur10; ALGORITHM: rnea gravity mass_matrix coriolis
#   forward_dynamics regressor (default: all six). Environment: RUNS, CARGO_TARGET_DIR.
set -euo pipefail
self=$(realpath "$0")
cd "$(dirname "$self")/.."
[ $# -ge 2 ] || { sed -n '2,11s/^# \{0,1\}//p' "$self"; exit 2; }
rev_a=$(git rev-parse --verify --quiet "$1^{commit}") || { echo "not a revision: $1"; exit 2; }
rev_b=$(git rev-parse --verify --quiet "$2^{commit}") || { echo "not a revision: $2"; exit 2; }
robot=${3:-kr210}
shift $(($# < 3 ? $# : 3))
all_algorithms=(rnea gravity mass_matrix coriolis forward_dynamics regressor)
algorithms=("$@"); [ ${#algorithms[@]} -gt 0 ] || algorithms=("${all_algorithms[@]}")
runs=${RUNS:-8}
# Checked before the builds, which take minutes.
case "$robot" in kr210 | ur5 | ur10) ;; *) echo "ROBOT must be kr210, ur5 or ur10, not $robot"; exit 2 ;; esac
for algorithm in "${algorithms[@]}"; do
  [[ " ${all_algorithms[*]} " == *" $algorithm "* ]] || { echo "unknown algorithm $algorithm (one of ${all_algorithms[*]})"; exit 2; }
done
[[ "$runs" =~ ^[1-9][0-9]*$ ]] || { echo "RUNS must be a whole number of at least 1, not $runs"; exit 2; }
# One target directory for both revisions: the dependencies build once.
target=$(realpath -m "${CARGO_TARGET_DIR:-target}/ab")
work=$(mktemp -d)
cleanup() {
  for side in a b; do git worktree remove --force "$work/$side" 2>/dev/null || true; done
  rm -rf "$work"
  git worktree prune
}
trap cleanup EXIT

build() { # side revision
  git worktree add --quiet --detach "$work/$1" "$2"
  cp examples/instruction_probe.rs "$work/$1/examples/instruction_probe.rs"
  echo "building the probe at ${2:0:12}" >&2
  (cd "$work/$1" && CARGO_TARGET_DIR="$target" cargo build --quiet --release --no-default-features --example instruction_probe)
  cp "$target/release/examples/instruction_probe" "$work/probe-$1"
}
build a "$rev_a"
build b "$rev_b"

declare -A best
time_one() { # side algorithm
  local t; t=$("$work/probe-$1" "$2" "$robot" f64 64 time)
  best[$1,$2]=$(awk -v old="${best[$1,$2]:-inf}" -v new="$t" 'BEGIN { print (old == "inf" || new < old) ? new : old }')
}
for ((run = 1; run <= runs; run++)); do
  for algorithm in "${algorithms[@]}"; do
    if ((run % 2)); then time_one a "$algorithm"; time_one b "$algorithm"
    else time_one b "$algorithm"; time_one a "$algorithm"; fi
  done
done

# The rounds and calls per round are the probe's constants (examples/instruction_probe.rs).
echo "$robot, f64, best of $runs interleaved runs (each the best of 15 rounds of 200 000 calls over 64 states)"
printf '%-17s %14s %14s %8s\n' algorithm "A ${rev_a:0:9} ns" "B ${rev_b:0:9} ns" "A/B"
for algorithm in "${algorithms[@]}"; do
  a=${best[a,$algorithm]} b=${best[b,$algorithm]}
  printf '%-17s %14s %14s %8s\n' "$algorithm" "$a" "$b" "$(awk -v a="$a" -v b="$b" 'BEGIN { printf "%.3f", a / b }')"
done
