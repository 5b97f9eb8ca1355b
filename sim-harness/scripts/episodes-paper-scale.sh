#!/usr/bin/env bash
# Closed-loop bin-clearing episodes at the issue's scale, each arm a resumable folder under OUT
# (default episodes-scale/): HEAPS_THRESHOLD starting heaps (default 200) under grasp-only and
# every policy with the threshold rule, then HEAPS_PSI (default 50) under each Ψ rule (psi, the
# simulated lookahead and oracle upper bound; psi-core, the core's rule). The README's episode
# figures come from these folders' report.md and charts; run it again after an interruption and
# every run resumes its journal. Say the machine and `uptime` with any figure you publish.
#
#   sim-harness/scripts/episodes-paper-scale.sh [HEAPS_THRESHOLD] [HEAPS_PSI] [OUT]
#
# NICE sets the runs' niceness (default 19). Extra arguments for every run go in EPISODE_ARGS (e.g. EPISODE_ARGS="--objects procedural").
set -euo pipefail
threshold_heaps="${1:-200}"
psi_heaps="${2:-50}"
out="${3:-episodes-scale}"
# BIN: a budge-sim binary to use instead of building one.
# shellcheck source=lib/sim-bin.sh
source "$(dirname "$0")/lib/sim-bin.sh"
mkdir -p "$out"
uptime | tee -a "$out/uptime.txt"
for rule in threshold psi psi-core; do
  heaps="$psi_heaps"
  [ "$rule" = threshold ] && heaps="$threshold_heaps"
  resume=()
  [ -e "$out/$rule/journal.jsonl" ] && resume=(--resume)
  TIMEFORMAT="$rule: %R s wall, %U s user, %S s system"
  # shellcheck disable=SC2086 # EPISODE_ARGS is a list of arguments
  time nice -n "${NICE:-19}" "$bin" episodes --heaps "$heaps" --seed 0 --policy all --rule "$rule" \
    ${EPISODE_ARGS:-} "${resume[@]}" --out "$out/$rule" > "$out/$rule.log" 2> "$out/$rule.progress"
  tail -n 7 "$out/$rule.log"
  uptime | tee -a "$out/uptime.txt"
done
for rule in threshold psi psi-core; do
  echo "== $rule"
  cat "$out/$rule/report.md"
done
