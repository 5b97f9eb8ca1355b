#!/usr/bin/env bash
# The §VI study at the paper's scale: HEAPS heaps (default 1000, study seed 0) in three arms on
# the same heaps: ground-truth perception (`truth`), the paper's centroid proximity model
# (`centroid`, ground truth) and the host's segmentation of a simulated scan (`scan`). Each arm
# runs as SHARDS shard folders (default 10), shard by shard and arm by arm, so an interrupted
# run has the same complete shards in every arm; run it again and every study resumes its
# journal. Then each arm is merged into OUT/ARM (report.md, report.json, records.csv,
# fig2-5.png) and its report printed. OUT/times.tsv has every shard's wall, CPU and peak
# memory; say the machine and `uptime` (OUT/uptime-*.txt) with any figure you publish.
#
#   sim-harness/scripts/paper-scale.sh [HEAPS] [OUT]
#
# PARTIAL=1 merges only the shards finished so far (`study analyse --partial`; report.md says
# which). NICE sets the runs' niceness (default 19). Extra study arguments go in STUDY_ARGS (e.g. STUDY_ARGS="--oracle-repeats 4"). About
# 12 min per 1000 ground-truth heaps on an idle 2-core machine (the scan arm up to twice that).
set -euo pipefail
heaps="${1:-1000}"
out="${2:-paper-scale}"
shards="${SHARDS:-10}"
# ARMS: which arms this process runs, e.g. ARMS=scan (several processes, one arm each, run
# side by side on a machine with idle cores).
read -r -a arms <<< "${ARMS:-truth centroid scan}"
# BIN: a budge-sim binary to use instead of building one.
# shellcheck source=lib/sim-bin.sh
source "$(dirname "$0")/lib/sim-bin.sh"
mkdir -p "$out"
uptime | tee -a "$out/uptime-start.txt"
[ -e "$out/times.tsv" ] || printf 'arm\tshard\twall_s\tuser_s\tsys_s\tmax_rss_kb\n' > "$out/times.tsv"

arm_args() {
  case "$1" in
    truth) echo "--perception truth" ;;
    centroid) echo "--perception truth --proximity centroid" ;;
    scan) echo "--perception scan" ;;
  esac
}

if [ "${PARTIAL:-0}" != 1 ]; then
  for ((s = 0; s < shards; s++)); do
    for arm in "${arms[@]}"; do
      dir="$out/$arm/shard-$s"
      [ -e "$dir/done" ] && continue
      resume=()
      [ -e "$dir/journal.jsonl" ] && resume=(--resume)
      mkdir -p "$out/$arm"
      # shellcheck disable=SC2046,SC2086 # the arm's and STUDY_ARGS' words are arguments
      /usr/bin/time -f "$arm\t$s\t%e\t%U\t%S\t%M" -a -o "$out/times.tsv" \
        nice -n "${NICE:-19}" "$bin" study --heaps "$heaps" --seed 0 $(arm_args "$arm") ${STUDY_ARGS:-} \
        --shard "$s/$shards" "${resume[@]}" --out "$dir" > "$dir.log" 2> "$dir.progress"
      touch "$dir/done"
      tail -n 1 "$dir.log"
    done
  done
fi
uptime | tee -a "$out/uptime-end.txt"
partial=()
[ "${PARTIAL:-0}" = 1 ] && partial=(--partial)
for arm in "${arms[@]}"; do
  finished=()
  for ((s = 0; s < shards; s++)); do
    [ -e "$out/$arm/shard-$s/done" ] && finished+=("$out/$arm/shard-$s")
  done
  [ "${#finished[@]}" -gt 0 ] || continue
  /usr/bin/time -f "$arm\tanalyse\t%e\t%U\t%S\t%M" -a -o "$out/times.tsv" \
    "$bin" study analyse "${partial[@]}" "${finished[@]}" --out "$out/$arm" > "$out/$arm.log"
  echo "== $arm"
  cat "$out/$arm/report.md"
done
