#!/usr/bin/env bash
# Builds benches/peers/build/pinocchio_bench, the Pinocchio side of zerog's
# peer benchmark.
#
# usage: benches/peers/build_pinocchio_bench.sh [VENV]
#
# VENV (default: .venv at the repository root) is a Python virtual environment;
# it is created if missing, and pin==4.1.0 and cmeel-urdfdom-headers are
# pip-installed into it if missing. Pinocchio's C++ headers and libraries come
# from the wheels' cmeel.prefix folder; Eigen comes from Debian's
# libeigen3-dev (apt-get installed if /usr/include/eigen3 is missing).
#
# The algorithms are compiled header-only (PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION
# is deliberately NOT defined, so nothing is taken from libpinocchio_default);
# only the URDF parser is linked, from libpinocchio_parsers and urdfdom, with an
# rpath to cmeel.prefix/lib so the binary runs without LD_LIBRARY_PATH.
#
# Flags: plain -O3 -DNDEBUG, and NO -march=native: zerog's Rust side is built
# for Rust's default target (x86-64 baseline, SSE2), so the C++ side gets the
# same instruction set for a fair comparison. (-march=native is also unsafe
# here: on an AVX-512 machine it raises Eigen's alignment to 64 bytes, which no
# longer matches the 16-byte layout libpinocchio_parsers was built with, and the
# binary segfaults while parsing the URDF.) CXXFLAGS_EXTRA adds flags.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="${1:-$root/.venv}"
out_dir="$here/build"
out="$out_dir/pinocchio_bench"
cxx="${CXX:-g++}"

log() { echo "build_pinocchio_bench: $*" >&2; }

# --- the venv with pin 4.1.0 and the urdfdom headers ---------------------------
if [ ! -x "$venv/bin/python" ]; then
  log "creating venv $venv"
  python3 -m venv "$venv"
fi
py="$venv/bin/python"
pin_version="$("$py" -m pip show pin 2>/dev/null | sed -n 's/^Version: //p' || true)"
if [ "$pin_version" != 4.1.0 ]; then
  log "installing pin==4.1.0 into $venv"
  "$py" -m pip install -q pin==4.1.0
fi
if ! "$py" -m pip show cmeel-urdfdom-headers >/dev/null 2>&1; then
  log "installing cmeel-urdfdom-headers into $venv"
  "$py" -m pip install -q cmeel-urdfdom-headers
fi

# --- locate cmeel.prefix ---------------------------------------------------------
prefix=""
# `python -m cmeel cmake` prints the cmeel.prefix folders on sys.path, ':'-joined.
IFS=':' read -r -a cands <<<"$("$py" -m cmeel cmake 2>/dev/null || true)"
for c in "${cands[@]}" "$venv"/lib/python3*/site-packages/cmeel.prefix; do
  if [ -n "$c" ] && [ -f "$c/include/pinocchio/config.hpp" ]; then
    prefix="$c"
    break
  fi
done
[ -n "$prefix" ] || { log "no cmeel.prefix with Pinocchio headers in $venv"; exit 1; }
[ -f "$prefix/include/urdfdom_headers/urdf_model/model.h" ] ||
  { log "urdfdom headers missing in $prefix (cmeel-urdfdom-headers)"; exit 1; }
log "cmeel.prefix: $prefix ($(grep -o 'PINOCCHIO_VERSION "[^"]*"' "$prefix/include/pinocchio/config.hpp"))"

# --- Eigen -----------------------------------------------------------------------
if [ ! -f /usr/include/eigen3/Eigen/Core ]; then
  log "installing libeigen3-dev"
  sudo_=""
  [ "$(id -u)" = 0 ] || sudo_="sudo"
  $sudo_ apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_ apt-get install -y -qq libeigen3-dev >/dev/null
fi

# --- compile ---------------------------------------------------------------------
# The BOOST_* defines are those that Pinocchio's CMake target pinocchio_headers
# exports (Pinocchio's joint variant needs the bigger MPL limits); the
# PINOCCHIO_URDFDOM_* ones are those of pinocchio_parsers (urdfdom headers 3.0.0
# from cmeel-urdfdom-headers).
mkdir -p "$out_dir"
cmd=(
  "$cxx" -std=c++17 -O3 -DNDEBUG
  -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
  -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12
  -DPINOCCHIO_WITH_URDFDOM
  -DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3 -DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0
  -DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0
  -isystem "$prefix/include" -isystem "$prefix/include/urdfdom_headers"
  -isystem /usr/include/eigen3
  ${CXXFLAGS_EXTRA:-}
  "$here/pinocchio_bench.cpp" -o "$out"
  -L"$prefix/lib" -Wl,-rpath,"$prefix/lib"
  -lpinocchio_parsers -lurdfdom_model -lconsole_bridge
)
log "${cmd[*]}"
"${cmd[@]}"
log "built $out"
