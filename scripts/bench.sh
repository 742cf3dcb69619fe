#!/usr/bin/env bash
# zerog's main job on a fresh clone: sets up the project venv (.venv, with MuJoCo and
# matplotlib) and the zerog wheel, then runs the comparison bench (`zerog bench`) on the
# embedded KUKA KR 210, or on what the options say (scripts/bench.sh --help).
# Usage: scripts/bench.sh [zerog bench options]
# The bench runs in the caller's directory: relative paths (--out, --urdf, --gains) are the
# caller's, and the report goes to ./zerog-bench-report unless --out says otherwise.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
python=$("$repo/scripts/python-package.sh")
exec "$(dirname "$python")/zerog" bench "$@"
