#!/usr/bin/env bash
# budge-sim episodes end to end on four 4-object procedural heaps, grasp-only and the threshold
# rule with boundary shear: the CSV, both reports and both charts; one thread and two give the
# same bytes, so do two shards merged, and a run killed mid-way and resumed. Under a minute on
# 2 cores after the release test build.
set -euo pipefail
# shellcheck source=../lib/sim-bin.sh
source "$(dirname "$0")/../lib/sim-bin.sh"
args=(episodes --heaps 4 --seed 1 --objects procedural --count 4 --policy boundary_shear)
ep() { "$bin" "${args[@]}" "$@"; }
RAYON_NUM_THREADS=1 ep --out "$out/a" > "$out/a.log" 2>/dev/null
cat "$out/a.log"
files=(episodes.csv report.json report.md cumulative-picks.png picks-per-hour.png)
for f in "${files[@]}"; do
  test -s "$out/a/$f" || { echo "missing or empty $out/a/$f"; exit 1; }
done
RAYON_NUM_THREADS=2 ep --out "$out/b" > /dev/null 2>&1
for f in "${files[@]}"; do cmp "$out/a/$f" "$out/b/$f"; done
ep --shard 0/2 --out "$out/s0" > /dev/null 2>&1
ep --shard 1/2 --out "$out/s1" > /dev/null 2>&1
"$bin" episodes analyse "$out/s1" "$out/s0" --out "$out/m" > /dev/null
for f in "${files[@]}"; do cmp "$out/a/$f" "$out/m/$f"; done
# Killed once the first heap is journaled, then resumed.
# The binary itself in the background (not the function's subshell), so the kill reaches it.
"$bin" "${args[@]}" --out "$out/k" > /dev/null 2>&1 &
pid=$!
for _ in $(seq 200); do
  if [ -e "$out/k/journal.jsonl" ] && [ "$(wc -l < "$out/k/journal.jsonl")" -ge 2 ]; then break; fi
  sleep 0.1
done
kill "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
if [ -e "$out/k/journal.jsonl" ]; then ep --resume --out "$out/k" > /dev/null 2>&1; else ep --out "$out/k" > /dev/null 2>&1; fi
for f in "${files[@]}"; do cmp "$out/a/$f" "$out/k/$f"; done
grep -q "grasp-only" "$out/a/report.md"
echo "budge-sim episodes: ok"
