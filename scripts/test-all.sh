#!/usr/bin/env bash
# Every test of zerog, on a fresh machine: installs what it needs (Debian packages, the rustup
# target, the Python venv with Pinocchio), then runs formatting and lint checks, the Rust tests,
# the no-std/no-alloc check, the Pinocchio fixture freshness check and the Python tests.
# Usage: scripts/test-all.sh
set -euo pipefail
cd "$(dirname "$0")/.."
# Each step says when it starts (seconds since the script began), so a slow CI run shows where.
step() { printf '\n==> %s  [%ds]\n' "$*" "$SECONDS"; }

step "system packages"
need=()
command -v valgrind >/dev/null || need+=(valgrind)
command -v bc >/dev/null || need+=(bc)
if [ ${#need[@]} -gt 0 ]; then
  if command -v apt-get >/dev/null; then
    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}") >/dev/null \
      || echo "could not install ${need[*]}: the tests that need them will say so"
  else
    echo "no apt-get: install ${need[*]} by hand"
  fi
fi

step "Python environment (.venv: Pinocchio 4.1, example-robot-data, numpy, pytest)"
python=$(scripts/python-env.sh)

step "zerog Python package (abi3 wheel by maturin, installed into .venv)"
python=$(scripts/python-package.sh)

step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy"
cargo clippy --workspace --all-targets --quiet -- -D warnings

step "cargo test"
cargo test --workspace

step "no std, no alloc on the servo path"
scripts/no-std-check.sh

step "C ABI and firmware: host C test, header freshness, Cortex-M build, QEMU run, figures"
scripts/firmware-check.sh

step "Pinocchio fixtures are what the generator makes"
"$python" tools/oracle/make_pinocchio_fixtures.py >/dev/null
git diff --exit-code --stat -- crates/dynamics/tests/fixtures \
  || { echo "the committed fixtures differ from what Pinocchio computes now"; exit 1; }

if [ -d tests/python ]; then
  step "Python tests"
  "$python" -m pytest -q tests/python
fi

step "all tests passed"
