#!/usr/bin/env bash
# The settling floors of the sim README ("Settling on bundled and held-out meshes"): 100 fresh
# 10-object heaps of the bundled meshes and 100 of a held-out set (pybullet 3.2.7's
# random_urdfs/900..999, outside the 000..899 the bundled 80 were taken from; none of them used
# to tune a setting), each dropped and settled, then every policy's push on each heap, settled;
# and the blind held-out set: the meshes of random_urdfs/800..899 that are not bundled, looked at
# only after the rest rule was fixed.
#
#   sim-harness/scripts/settle-floors.sh [HEAPS] [-- extra settle_sweep flags]
#
# Needs pybullet for the held-out meshes (`pip install pybullet==3.2.7`; only its data folder is
# read, with `${PYTHON:-python3} -c "import pybullet_data"`). Prints the machine's load before
# and after, and each set's summary line (heaps settled, pushes settled, objects lost, stalled
# pushes).
set -euo pipefail
heaps=${1:-100}
shift || true
[ "${1:-}" = "--" ] && shift
repo=$(cd "$(dirname "$0")/../.." && pwd)
cd "$repo"
cargo build --release -q -p budge-sim --example settle_sweep
exe=${CARGO_TARGET_DIR:-$repo/target}/release/examples/settle_sweep
data=$(${PYTHON:-python3} -c 'import pybullet_data; print(pybullet_data.getDataPath())')
held=$(mktemp -d)
blind=$(mktemp -d)
trap 'rm -rf "$held" "$blind"' EXIT
for d in "$data"/random_urdfs/9??; do
    cp "$d/$(basename "$d").obj" "$held/"
done
for d in "$data"/random_urdfs/8??; do
    n=$(basename "$d")
    [ -e "$repo/sim-harness/assets/random/$n.obj" ] || cp "$d/$n.obj" "$blind/"
done
echo "load before: $(uptime)"
echo "bundled: $("$exe" heaps --heaps "$heaps" "$@" | tail -n 1)"
echo "held-out ($(ls "$held" | wc -l) meshes): $("$exe" heaps --heaps "$heaps" --assets "$held" "$@" | tail -n 1)"
echo "blind held-out ($(ls "$blind" | wc -l) meshes): $("$exe" heaps --heaps "$heaps" --assets "$blind" "$@" | tail -n 1)"
echo "load after: $(uptime)"
