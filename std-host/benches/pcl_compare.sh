#!/usr/bin/env bash
# Side by side on one machine: PCL's pcl_cluster_extraction (Debian pcl-tools) on the object
# points of a synthetic frame versus budge's whole path from the PLY file to five pushes.
# Usage: std-host/benches/pcl_compare.sh [RUNS]   (needs `apt-get install pcl-tools`)
set -euo pipefail
cd "$(dirname "$0")/../.."
runs="${1:-5}"
command -v pcl_cluster_extraction >/dev/null || { echo "pcl_cluster_extraction not found (apt-get install pcl-tools)"; exit 1; }
cargo build --release -p budge-host --bin budge --example synthetic_scan >/dev/null
target_dir="${CARGO_TARGET_DIR:-$PWD/target}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
for scale in 1 2; do
  d="$work/s$scale"
  "$target_dir/release/examples/synthetic_scan" "$d" "$scale" 0
  : > "$d/pcl.txt"; : > "$d/budge.txt"
  for _ in $(seq "$runs"); do
    pcl_cluster_extraction "$d/objects.pcd" "$d/out.pcd" -tolerance 0.004 -min 100 -max 10000000 \
      2>/dev/null | sed -n 's/.*\[done, \([0-9.]*\) ms : \([0-9]*\) clusters\].*/\1 \2/p' >> "$d/pcl.txt"
    s=$(date +%s.%N)
    "$target_dir/release/budge" plan --cloud "$d/scan.ply" --bin "$d/bin.toml" \
      --extrinsics "$d/extrinsics.toml" --min-cluster-size 100 --json > "$d/plan.json" 2>/dev/null
    e=$(date +%s.%N)
    echo "($e - $s) * 1000" | bc >> "$d/budge.txt"
  done
  n=$(python3 -c "import json; print(len(json.load(open('$d/plan.json'))['clusters']))")
  echo "scale $scale: PCL clustering median $(cut -d' ' -f1 "$d/pcl.txt" | median) ms ($(head -1 "$d/pcl.txt" | cut -d' ' -f2) clusters);" \
       "budge file -> pushes median $(median < "$d/budge.txt") ms ($n clusters to the planner, at most 16)"
done
