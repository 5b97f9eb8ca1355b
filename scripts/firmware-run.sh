#!/usr/bin/env bash
# Builds the firmware (release), runs it under QEMU mps2-an386 with -icount shift=0, and checks
# its record lines against firmware/golden/records.txt (--bless rewrites that file instead).
# Leaves the full log in firmware/target/firmware.log (and the unit-cost image's in
# firmware/target/units.log) for scripts/bounds-table.sh and for
# BUDGE_FIRMWARE_LOG=firmware/target/firmware.log cargo test --test firmware_bits.
# usage: scripts/firmware-run.sh [--bless]
set -euo pipefail
cd "$(dirname "$0")/../firmware"
export CARGO_TARGET_DIR="$PWD/target"
# The unit-cost image first (one GJK gap, sweep, check, free-space search, for the analytic
# bounds), in the same target dir so the dependencies build once; the corpus image after it.
cargo build --release --quiet --features unit-costs
units=target/units.log
status=0
timeout 120 qemu-system-arm -M mps2-an386 -cpu cortex-m4 -nographic -monitor none \
  -semihosting-config enable=on,target=native -icount shift=0 \
  -kernel target/thumbv7em-none-eabihf/release/budge-firmware >"$units" || status=$?
if [[ $status -ne 0 || "$(tail -n 1 "$units")" != "done" ]]; then
  echo "unit-cost run failed (exit $status); last lines of $units:" >&2
  tail -n 5 "$units" >&2
  exit 1
fi
cargo build --release --quiet
elf=target/thumbv7em-none-eabihf/release/budge-firmware
log=target/firmware.log
# The corpus run takes about a minute of QEMU time on a 2-core machine; 15 minutes is a hang.
status=0
timeout 900 qemu-system-arm -M mps2-an386 -cpu cortex-m4 -nographic -monitor none \
  -semihosting-config enable=on,target=native -icount shift=0 -kernel "$elf" >"$log" || status=$?
if [[ $status -ne 0 || "$(tail -n 1 "$log")" != "done" ]]; then
  echo "firmware run failed (exit $status); last lines of $log:" >&2
  tail -n 5 "$log" >&2
  exit 1
fi
grep -E '^(scene|plan) ' "$log" | sed 's/ | insn [0-9]*$//' >target/records.txt
echo "firmware: $(grep -c '^scene ' target/records.txt) scenes, $(grep -c '^plan ' target/records.txt) plans; $(grep '^digest' "$log")"
if [[ "${1:-}" == "--bless" ]]; then
  cp target/records.txt golden/records.txt
  echo "blessed firmware/golden/records.txt"
elif ! diff -u golden/records.txt target/records.txt >target/records.diff; then
  echo "firmware records differ from firmware/golden/records.txt (first lines of the diff):" >&2
  head -n 20 target/records.diff >&2
  echo "if the core changed on purpose: scripts/firmware-run.sh --bless" >&2
  exit 1
fi
