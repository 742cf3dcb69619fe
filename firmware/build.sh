#!/usr/bin/env bash
# Links the zerog firmware for QEMU's mps2-an386 (Cortex-M4F) with Debian's arm-none-eabi GCC
# and newlib-nano (for memcpy and memset; the semihosting output is firmware/semihosting.c).
# Usage: firmware/build.sh LIBZEROG_FFI_A OUT_DIR
# Writes OUT_DIR/zerog-firmware.elf and its map, and OUT_DIR/panic-probe.elf (every C-ABI
# function linked in, for the no-panic check).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
lib="$1"
out="$2"
mkdir -p "$out"
cflags=(-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -Os -g
  -ffunction-sections -fdata-sections -std=c11 -Wall -Wextra -Werror
  -I"$here" -I"$here/../crates/ffi/include")
ldflags=(-nostartfiles --specs=nano.specs -T"$here/mps2_an386.ld"
  -Wl,--gc-sections -Wl,--no-warn-execstack)
# Every function the header declares, for the panic probe.
grep -oE '\bzerog_[a-z0-9_]+\(' "$here/../crates/ffi/include/zerog.h" | tr -d '(' | sort -u |
  sed 's/.*/    (any_function)&,/' > "$out/panic_probe_table.inc"
# Each C file to its own object, so the link map attributes sizes to it by name.
for c in startup output semihosting main panic_probe; do
  extra=()
  [ "$c" = panic_probe ] && extra=(-I"$out")
  arm-none-eabi-gcc "${cflags[@]}" "${extra[@]}" -c "$here/$c.c" -o "$out/$c.o"
done
common=("$out/startup.o" "$out/output.o" "$out/semihosting.o")
arm-none-eabi-gcc "${cflags[@]}" "${common[@]}" "$out/main.o" "$lib" "${ldflags[@]}" \
  -Wl,-Map="$out/zerog-firmware.map" -o "$out/zerog-firmware.elf"
# The probe holds the f64 functions too (soft-float on this FPU): it gets 1 MiB of flash.
sed 's/LENGTH = 64K/LENGTH = 1024K/' "$here/mps2_an386.ld" > "$out/panic-probe.ld"
arm-none-eabi-gcc "${cflags[@]}" "${common[@]}" "$out/panic_probe.o" "$lib" \
  "${ldflags[@]/#-T*/-T$out/panic-probe.ld}" -Wl,-Map="$out/panic-probe.map" -o "$out/panic-probe.elf"
