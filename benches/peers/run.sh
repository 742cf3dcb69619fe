#!/usr/bin/env bash
# The peer benchmark in one go: builds Pinocchio's side from the `pin` wheel in the project's
# venv (benches/peers/build_pinocchio_bench.sh), then runs zerog, Pinocchio and dynibo side by
# side (benches/peers.rs). Usage: benches/peers/run.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
scripts/python-env.sh >/dev/null
benches/peers/build_pinocchio_bench.sh .venv
cargo bench --no-default-features --bench peers
