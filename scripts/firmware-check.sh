#!/usr/bin/env bash
# zerog's C ABI and the controller on an emulated Cortex-M, end to end:
#   1. the host C test (tests/ffi/run.sh): gcc, the staticlib, torques bit for bit against the
#      Rust reference in f64 and f32;
#   2. the committed header crates/ffi/include/zerog.h is what cbindgen generates;
#   3. the Cortex-M build: the staticlib for thumbv7em-none-eabihf, the firmware linked with
#      Debian's arm-none-eabi GCC, no panic path in any C-ABI function;
#   4. the firmware run in QEMU (mps2-an386, Cortex-M4F): its f32 VS torques against the host's;
#   5. figures: instructions per step, flash and RAM by origin, and the goals.
# It installs what it needs (Debian packages, the rustup target, cbindgen); a part whose
# install is refused says so in one line and is skipped, and the rest still runs; in CI
# (CI=true) a skipped part fails the check, so a green CI always means every part ran.
# Usage: scripts/firmware-check.sh        Writes its files under $CARGO_TARGET_DIR/firmware-check.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}"
out="$CARGO_TARGET_DIR/firmware-check"
mkdir -p "$out"
step() { printf '\n==> %s\n' "$*"; }
skipped_in_ci() {
  if [ "${CI:-}" = "true" ]; then
    echo "CI=true: a firmware part that cannot run is a failure here, not a skip" >&2
    exit 1
  fi
}
target=thumbv7em-none-eabihf
cbindgen_version=0.29.4

step "host C test: the C ABI from gcc, bit for bit against the Rust reference"
tests/ffi/run.sh "$out/host"

step "the committed header is what cbindgen $cbindgen_version generates"
cbindgen=""
if command -v cbindgen >/dev/null && [ "$(cbindgen --version)" = "cbindgen $cbindgen_version" ]; then
  cbindgen=cbindgen
elif [ -x "$out/cbindgen/bin/cbindgen" ]; then
  cbindgen="$out/cbindgen/bin/cbindgen"
elif cargo install --quiet --locked --root "$out/cbindgen" cbindgen --version "$cbindgen_version" \
  >"$out/cbindgen-install.log" 2>&1; then
  cbindgen="$out/cbindgen/bin/cbindgen"
fi
if [ -z "$cbindgen" ]; then
  echo "SKIPPED header staleness check: cbindgen $cbindgen_version could not be installed (see $out/cbindgen-install.log)"
  skipped_in_ci
else
  (cd crates/ffi && "$cbindgen" --quiet --config cbindgen.toml --output "$out/zerog.h")
  if ! diff -u crates/ffi/include/zerog.h "$out/zerog.h" > "$out/header.diff"; then
    head -40 "$out/header.diff"
    echo "crates/ffi/include/zerog.h is stale: regenerate it with (cd crates/ffi && cbindgen --config cbindgen.toml --output include/zerog.h)"
    exit 1
  fi
  echo "header: up to date"
fi

step "Cortex-M toolchain: gcc-arm-none-eabi, newlib, qemu-system-arm, the $target target"
need=()
command -v arm-none-eabi-gcc >/dev/null || need+=(gcc-arm-none-eabi)
[ -f "$(arm-none-eabi-gcc -print-file-name=nano.specs 2>/dev/null)" ] || need+=(libnewlib-arm-none-eabi)
command -v qemu-system-arm >/dev/null || need+=(qemu-system-arm)
if [ ${#need[@]} -gt 0 ]; then
  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}") \
    >"$out/apt.log" 2>&1 || true
fi
rustup target list --installed 2>/dev/null | grep -x "$target" >/dev/null \
  || rustup target add "$target" >"$out/rustup.log" 2>&1 || true
missing=()
command -v arm-none-eabi-gcc >/dev/null || missing+=(gcc-arm-none-eabi)
[ -f "$(arm-none-eabi-gcc -print-file-name=nano.specs 2>/dev/null)" ] || missing+=(libnewlib-arm-none-eabi)
command -v qemu-system-arm >/dev/null || missing+=(qemu-system-arm)
rustup target list --installed 2>/dev/null | grep -x "$target" >/dev/null || missing+=("rustup target $target")
if [ ${#missing[@]} -gt 0 ]; then
  echo "SKIPPED Cortex-M build, QEMU run and figures: could not install ${missing[*]} (see $out/apt.log, $out/rustup.log)"
  skipped_in_ci
  exit 0
fi
echo "toolchain: $(arm-none-eabi-gcc --version | head -1); $(qemu-system-arm --version | head -1)"

step "Cortex-M build: the staticlib in f32 for $target, the firmware for mps2-an386"
cargo build --quiet -p zerog-ffi --lib --profile firmware --target "$target"
lib="$CARGO_TARGET_DIR/$target/firmware/libzerog_ffi.a"
fw="$out/cortex-m"
firmware/build.sh "$lib" "$fw"

step "no panic path: every C-ABI function linked into one ARM image pulls in no panic machinery"
# The control: the library does define the panic handler (rust_begin_unwind) and core's
# panicking functions are what any reachable panic would call, so their absence from the
# linked image means no exported function can reach them.
# readelf, not nm: nm hands the objects' embedded LLVM bitcode to an older LLVM plugin.
arm-none-eabi-readelf -sW "$lib" 2>/dev/null | grep "rust_begin_unwind" >/dev/null \
  || { echo "no-panic check: the staticlib has no panic handler symbol: the check is blind"; exit 1; }
functions=$(wc -l < "$fw/panic_probe_table.inc")
if arm-none-eabi-nm "$fw/panic-probe.elf" "$fw/zerog-firmware.elf" | grep -E "rust_begin_unwind|panicking|panic_fmt"; then
  echo "no-panic check: the symbols above are reachable from the C ABI"
  exit 1
fi
echo "no panic path: $functions C-ABI functions linked, no panic handler or core::panicking in the image"

step "QEMU (mps2-an386, Cortex-M4F): the firmware's f32 VS torques against the host's f32 run"
# One run, traced: its output is compared and its trace counted.
firmware/run-qemu.sh "$fw/zerog-firmware.elf" "$fw/trace.log" > "$fw/run.txt" \
  || { tail -5 "$fw/run.txt"; echo "the firmware failed in QEMU"; exit 1; }
grep -q "zerog firmware: done" "$fw/run.txt" || { tail -5 "$fw/run.txt"; echo "the firmware did not finish"; exit 1; }
"$CARGO_TARGET_DIR/firmware/zerog-ffi-reference" compare firmware/sequence.h "$fw/run.txt"

step "instructions per VS step (6 joints, full RNEA feedforward, f32) from the QEMU trace"
firmware/count-instructions.sh "$fw/zerog-firmware.elf" "$fw/trace.log" "$fw/run.txt" | tee "$fw/instructions.txt"
rm -f "$fw/trace.log" "$fw/trace.log.status"
steady=$(awk '$1 == "steady" && NF == 2 { print $2 }' "$fw/instructions.txt")

step "flash and RAM"
arm-none-eabi-size "$fw/zerog-firmware.elf"
awk -f firmware/sizes.awk "$fw/zerog-firmware.map" | tee "$fw/sizes.txt"
section() { arm-none-eabi-size -A "$fw/zerog-firmware.elf" | awk -v s="$1" '$1 == s { print $2 }'; }
symbol() { echo $((16#$(arm-none-eabi-nm -S "$fw/zerog-firmware.elf" | awk -v s="$1" '$4 == s { print $2 }'))); }
flash=$(( $(section .vectors) + $(section .text) + $(section .ARM.exidx) + $(section .data) ))
statics=$(( $(section .data) + $(section .bss) ))
init_stack=$(awk '/stack used by init/ { print $(NF - 1) }' "$fw/run.txt")
step_stack=$(awk '/stack used by the steps/ { print $(NF - 1) }' "$fw/run.txt")
fused=$(arm-none-eabi-objdump -d "$fw/zerog-firmware.elf" | awk '/^[0-9a-f]+ <.*>:$/ { f = $2 }
  /[ \t]v?fn?m(a|s)\.f32/ && f !~ /fma/ { n++ } END { print n + 0 }')
echo "flash: $flash bytes; static RAM: $statics bytes (data + bss, the stack reservation not included: the VS controller $(symbol vs) B)"
echo "stack (painted at reset, high-water mark): $init_stack bytes at init (once, at boot), $step_stack bytes while stepping (with printing)"
echo "fused multiply-adds in the firmware (outside libm's fma): $fused"

step "goals"
fail=0
if [ "$steady" -lt 10000 ]; then
  echo "instructions per 6-joint VS step with RNEA feedforward: $steady < 10000: met"
else
  echo "instructions per 6-joint VS step with RNEA feedforward: $steady >= 10000: NOT MET"; fail=1
fi
if [ "$flash" -lt 65536 ]; then
  echo "flash: $flash < 65536 bytes: met"
else
  echo "flash: $flash >= 65536 bytes: NOT MET"; fail=1
fi
running=$(( statics + step_stack ))
booting=$(( statics + init_stack ))
if [ "$running" -lt 8192 ]; then
  echo "RAM while stepping: $running < 8192 bytes: met"
else
  echo "RAM while stepping: $running >= 8192 bytes: NOT MET"; fail=1
fi
if [ "$booting" -lt 8192 ]; then
  echo "RAM at init: $booting < 8192 bytes: met"
else
  echo "RAM at init: $booting >= 8192 bytes: NOT MET"; fail=1
fi
[ "$fail" -eq 0 ] || exit 1
echo "firmware check: all parts passed"
