#!/usr/bin/env bash
# Instructions per controller step from a QEMU trace (firmware/run-qemu.sh ELF TRACE) of the
# firmware: counts the trace lines between consecutive calls of zerog_fw_mark(), which main.c
# makes once as an empty pair (the counting overhead, subtracted) and then around every step.
# Usage: firmware/count-instructions.sh ELF TRACE RUN_OUTPUT
# Prints one line per step class (steady; first, after init or after the reset that follows
# a fault; faulted) and, last,
# `steady <count>`: the instructions of every computed step but the first after init/reset.
set -euo pipefail
elf="$1"
trace="$2"
output="$3"
symbol=$(arm-none-eabi-nm "$elf" | awk '$3 == "zerog_fw_mark" { print $1 }')
[ -n "$symbol" ] || { echo "count-instructions: no zerog_fw_mark in $elf"; exit 1; }
mark=$(printf '%08x' $((0x$symbol & ~1))) # the trace shows Thumb addresses without bit 0
# The status of each step, from the firmware's own lines: "vs f32 STEP STATUS ...".
awk '$1 == "vs" && $2 == "f32" { print $3, $4 }' "$output" > "$trace.status"
awk -v mark="$mark" -v statuses="$trace.status" '
  BEGIN { while ((getline line < statuses) > 0) { split(line, f, " "); status[f[1]] = f[2] } }
  { split($4, f, "/"); if (f[2] == mark) idx[++n] = NR }
  END {
    if (n < 4 || n % 2) { print "count-instructions: " n " markers, expected an even number >= 4"; exit 1 }
    empty = idx[2] - idx[1]
    steps = (n - 2) / 2
    for (k = 0; k < steps; k++) {
      c = idx[4 + 2 * k] - idx[3 + 2 * k] - empty
      s = status[k]
      if (s >= 2 && s <= 6) class = "faulted"
      else if (k == 0 || status[k - 1] >= 2 && status[k - 1] <= 6) class = "first"
      else class = "steady"
      if (!(class in lo) || c < lo[class]) lo[class] = c
      if (!(class in hi) || c > hi[class]) hi[class] = c
      count[class]++
    }
    printf "counting overhead (an empty marker pair): %d instructions, subtracted\n", empty
    for (class in count)
      printf "%-8s steps: %3d, instructions %d..%d\n", class, count[class], lo[class], hi[class]
    printf "steady %d\n", hi["steady"]
  }' "$trace"
