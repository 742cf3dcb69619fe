#!/usr/bin/env bash
# Builds the zerog Python package (an abi3 wheel, by maturin, from crates/pybind and python/)
# and installs it into the project venv .venv. Idempotent: it rebuilds only when a source
# the wheel is made from changed since the last install. Prints the venv's python.
# Usage: scripts/python-package.sh
set -euo pipefail
cd "$(dirname "$0")/.."
python=$(scripts/python-env.sh)
venv=$(dirname "$(dirname "$python")")
stamp="$venv/.zerog-package"
# Everything the wheel is built from (the crates it links, the Python sources, the build files).
sources=$(git ls-files -co --exclude-standard -- crates/dynamics/src crates/dynamics/data \
  crates/dynamics/Cargo.toml crates/controllers/src crates/controllers/Cargo.toml \
  crates/identify/src crates/identify/Cargo.toml crates/record crates/user-file crates/pybind python \
  pyproject.toml Cargo.toml Cargo.lock rust-toolchain.toml | grep -v '/tests/' | sort)
hash=$(for f in $sources; do [ -f "$f" ] && { echo "$f"; cat "$f"; }; done | sha256sum | cut -d' ' -f1)
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$hash" ] && "$python" -c "import zerog" 2>/dev/null; then
  echo "$python"
  exit 0
fi
wheels=$(mktemp -d)
trap 'rm -rf "$wheels"' EXIT
"$venv/bin/maturin" build --release --quiet --interpreter "$python" --out "$wheels" >&2
"$python" -m pip install --quiet --disable-pip-version-check --no-deps --force-reinstall "$wheels"/zerog-*.whl >&2
printf '%s' "$hash" > "$stamp"
echo "$python"
