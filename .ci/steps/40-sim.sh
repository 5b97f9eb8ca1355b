#!/usr/bin/env bash
# budge-sim end to end on one small heap: heap -> push (all policies) -> scan (PLY, TIFF) ->
# render. Bounded: one 5-object heap, well under a minute on 2 cores after the release
# build the test step already made.
set -euo pipefail
# shellcheck source=../lib/sim-bin.sh
source "$(dirname "$0")/../lib/sim-bin.sh"
sim() { "$bin" "$@"; }
sim heap --seed 11 --objects 5 --out "$out/heap.json"
sim push --heap "$out/heap.json" --policy all --out-dir "$out/push"
sim scan --heap "$out/heap.json" --out "$out/scan.ply"
sim scan --heap "$out/heap.json" --out "$out/scan.tif"
push_file="$(ls "$out"/push/*.push.json | head -n 1)"
after="${push_file%.push.json}.heap.json"
sim render --heap "$out/heap.json" --push "$push_file" --after "$after" --out "$out/pair.png"
for f in heap.json push/pushes.png scan.ply scan.tif scan.intrinsics.toml scan.extrinsics.toml \
  scan.labels.png pair.png; do
  test -s "$out/$f" || { echo "missing $out/$f"; exit 1; }
done
# An unknown policy is a clear error, not a crash.
if sim push --heap "$out/heap.json" --policy nope --out-dir "$out/bad" 2>"$out/err"; then
  echo "unknown policy accepted"; exit 1
fi
grep -q "unknown policy" "$out/err"
echo "budge-sim end to end: ok"
