#!/usr/bin/env bash
# zerog's main job on a fresh clone: sets up the project venv (.venv, with MuJoCo and
# matplotlib) and the zerog wheel, then runs the comparison bench (`zerog bench`) on the
# embedded KUKA KR 210, or on what the options say (scripts/bench.sh --help).
# Usage: scripts/bench.sh [zerog bench options]      The report goes to ./zerog-bench-report.
set -euo pipefail
cd "$(dirname "$0")/.."
python=$(scripts/python-package.sh)
exec "$(dirname "$python")/zerog" bench "$@"
