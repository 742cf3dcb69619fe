#!/usr/bin/env bash
# Creates (or refreshes) the project's Python environment .venv at the repository root with
# every pinned package the tests, oracles and peer benchmarks need. Idempotent; prints the
# venv's python. Usage: scripts/python-env.sh
set -euo pipefail
cd "$(dirname "$0")/.."
venv=.venv
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
stamp="$venv/.zerog-requirements"
reqs=$(cat requirements-dev.txt tools/*/requirements.txt 2>/dev/null | sort -u)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$reqs" ]; then
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r requirements-dev.txt \
    $(for f in tools/*/requirements.txt; do [ -f "$f" ] && printf -- '-r %s ' "$f"; done) >&2
  printf '%s' "$reqs" > "$stamp"
fi
echo "$PWD/$venv/bin/python"
