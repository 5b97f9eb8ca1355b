#!/usr/bin/env bash
# budge-sim validate end to end on 8 heaps (ground truth) and 3 (scan): every policy's push
# checked against each promise, the report and the worst-case pictures; run twice, the reports
# must be byte-identical, and so must two shards merged. The broken-on-purpose checks and the
# promise corpus are tests of the release test step. Under a minute on 2 cores after it.
set -euo pipefail
# shellcheck source=../lib/sim-bin.sh
source "$(dirname "$0")/../lib/sim-bin.sh"
v() { "$bin" validate --heaps 8 --seed 3 "$@"; }
v --out "$out/a" > "$out/a.log" 2>/dev/null
v --out "$out/b" > /dev/null 2>&1
cat "$out/a.log"
for f in journal.jsonl report.json report.md; do
  test -s "$out/a/$f" || { echo "missing or empty $out/a/$f"; exit 1; }
done
cmp "$out/a/report.json" "$out/b/report.json"
cmp "$out/a/report.md" "$out/b/report.md"
v --shard 0/2 --out "$out/s0" > /dev/null 2>&1
v --shard 1/2 --out "$out/s1" > /dev/null 2>&1
"$bin" validate analyse "$out/s1" "$out/s0" --out "$out/m" > /dev/null
cmp "$out/a/report.json" "$out/m/report.json"
cmp "$out/a/report.md" "$out/m/report.md"
"$bin" validate --heaps 3 --seed 3 --perception scan --out "$out/scan" > /dev/null 2>&1
grep -q "Scan perception" "$out/scan/report.md"
# A bad argument is a usage error (exit code 2) with a message.
set +e
"$bin" validate --shard 2/2 --out "$out/bad" 2> "$out/err"
code=$?
set -e
test "$code" -eq 2 || { echo "--shard 2/2 exited with $code"; exit 1; }
grep -q "shard" "$out/err"
echo "budge-sim validate: ok"
