#!/usr/bin/env bash
# The host C test of zerog's C ABI: builds the staticlib and the Rust reference tool (profile
# `firmware`, host target), compiles tests/ffi/*.c with gcc against crates/ffi/include/zerog.h,
# and requires every torque of every run (6 controller set-ups x f64 and f32 x the 128 stored
# steps of firmware/sequence.h) to equal the Rust reference's bit for bit, and the contract
# checks to pass. Also compiles the header as C++ (it claims C++ compatibility).
# Usage: tests/ffi/run.sh [OUT_DIR]
#
# Why bit-for-bit holds: the C side does no arithmetic (it converts stored floats, exactly,
# and passes arrays); both sides run the same Rust functions of zerog-dynamics and
# zerog-controllers from the same build (one cargo invocation, one feature set), in IEEE
# arithmetic that Rust never contracts into fused multiply-adds or reassociates, with zerog's
# own sin/cos kernel and correctly rounded sqrt; x86-64 uses SSE, not x87's wider registers.
# The check below counts FMA instructions in the staticlib to show the first point held.
set -euo pipefail
cd "$(dirname "$0")/../.."
target_dir="${CARGO_TARGET_DIR:-$PWD/target}"
out="${1:-$target_dir/ffi-host-test}"
mkdir -p "$out"

cargo build --quiet -p zerog-ffi --profile firmware
lib="$target_dir/firmware/libzerog_ffi.a"
reference="$target_dir/firmware/zerog-ffi-reference"

g++ -std=c++11 -Wall -Wextra -Werror -fsyntax-only -x c++ crates/ffi/include/zerog.h
gcc -std=c11 -O2 -Wall -Wextra -Werror -pedantic -Icrates/ffi/include -Ifirmware \
  tests/ffi/ffi_test.c tests/ffi/contract.c "$lib" -lgcc_s -lutil -lrt -lpthread -lm -ldl -lc \
  -o "$out/ffi_test"

"$reference" expected firmware/sequence.h > "$out/rust.txt"
status=0
"$out/ffi_test" > "$out/c.txt" || status=$?
if ! cmp -s "$out/c.txt" "$out/rust.txt"; then
  diff "$out/rust.txt" "$out/c.txt" | head -20
  echo "host C test: the C ABI's torques differ from the Rust reference (above: < Rust, > C)"
  exit 1
fi
[ "$status" -eq 0 ] || { echo "host C test: $status contract or init failures (above)"; exit 1; }
# Fused multiply-adds outside libm's own fma()/fmaf() (which exist to compute one, exactly).
fma=$(objdump -d "$lib" 2>/dev/null | awk '/^[0-9a-f]+ <.*>:$/ { f = $2 }
  /[ \t]v?fn?m(add|sub)[0-9][0-9][0-9]/ && f !~ /fma/ { n++ } END { print n + 0 }')
echo "host C test: $(wc -l < "$out/c.txt") steps through the C ABI, torques bit-identical to the Rust reference in f64 and f32; $fma fused multiply-adds in the host staticlib outside libm's fma()"
