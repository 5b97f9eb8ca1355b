#!/usr/bin/env bash
# budge-sim study (§VI) end to end on four procedural heaps: Algorithm 1, every policy's
# rollout, the statistics, the CSV, the reports and both charts; run twice, the records and
# the JSON report must be byte-identical, and so must two shards merged. Seconds on 2 cores after the release test build.
set -euo pipefail
# shellcheck source=../lib/sim-bin.sh
source "$(dirname "$0")/../lib/sim-bin.sh"
study() { "$bin" study --heaps 4 --seed 0 --objects procedural "$@"; }
study --out "$out/a" > "$out/a.log" 2>/dev/null
study --out "$out/b" > /dev/null 2>&1
cat "$out/a.log"
for f in records.csv report.json report.md fig2.png fig3.png; do
  test -s "$out/a/$f" || { echo "missing or empty $out/a/$f"; exit 1; }
done
ls "$out"/a/dataset/heap-*.entry.json > /dev/null
cmp "$out/a/records.csv" "$out/b/records.csv"
cmp "$out/a/report.json" "$out/b/report.json"
# Two shards merged, and the outputs rebuilt from a journal alone, give the same bytes.
study --shard 0/2 --out "$out/s0" > /dev/null 2>&1
study --shard 1/2 --out "$out/s1" > /dev/null 2>&1
"$bin" study analyse "$out/s1" "$out/s0" --out "$out/m" > /dev/null
for f in records.csv report.json report.md fig2.png fig3.png; do cmp "$out/a/$f" "$out/m/$f"; done
study --resume --out "$out/a" > /dev/null 2>&1
# One row per recorded heap and policy.
recorded="$(ls "$out"/a/dataset/heap-*.entry.json | wc -l)"
rows="$(($(wc -l < "$out/a/records.csv") - 1))"
test "$rows" -eq "$((5 * recorded))" || { echo "$rows rows for $recorded heaps"; exit 1; }
# A bad argument is a usage error (exit code 2) with a message, not a crash.
set +e
"$bin" study --threshold 1.5 --out "$out/bad" 2> "$out/err"
code=$?
set -e
test "$code" -eq 2 || { echo "--threshold 1.5 exited with $code"; exit 1; }
grep -q "threshold" "$out/err"
echo "budge-sim study: ok"
