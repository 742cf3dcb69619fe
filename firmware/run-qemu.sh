#!/usr/bin/env bash
# Runs a firmware image on QEMU's mps2-an386 (Cortex-M4F) with semihosting on stdout; exits
# with the firmware's status (nonzero on a fault exception or a failed init).
# Usage: firmware/run-qemu.sh ELF [TRACE_FILE]
# With TRACE_FILE, QEMU also logs one line per executed instruction there (-singlestep makes
# every translation block one instruction, nochain makes each execution log): the input of
# firmware/count-instructions.sh. QEMU 7.2's Debian build has no instruction-count plugin.
set -euo pipefail
elf="$1"
trace="${2:-}"
args=(-M mps2-an386 -cpu cortex-m4 -nographic -monitor none -serial none
  -semihosting-config enable=on,target=native -kernel "$elf")
if [ -n "$trace" ]; then
  args+=(-singlestep -d exec,nochain -D "$trace")
fi
# QEMU writes semihosting output to its stderr; the firmware's output is the script's stdout.
exec timeout 300 qemu-system-arm "${args[@]}" 2>&1
