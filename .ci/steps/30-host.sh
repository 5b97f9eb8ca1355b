#!/usr/bin/env bash
# Host CLI smoke run on a synthetic 1032 x 772 PhoXi-like scan written by the example:
# PLY and depth TIFF through `budge plan --cloud` and `budge segment`, the segmented scene
# replayed by `budge plan --scene`, and a wrong-units run that must fail with a sentence.
set -euo pipefail
cd "$(dirname "$0")/../.."
export CARGO_TERM_COLOR=never

cargo build --release -p budge-host --bin budge --example synthetic_scan
target_dir="${CARGO_TARGET_DIR:-$PWD/target}"
budge="$target_dir/release/budge"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

"$target_dir/release/examples/synthetic_scan" "$work" 1 0
common=(--bin "$work/bin.toml" --extrinsics "$work/extrinsics.toml")

"$budge" plan --cloud "$work/scan.ply" "${common[@]}" --json --overlay "$work/plan.png" > "$work/ply.json"
"$budge" plan --cloud "$work/depth.tif" --intrinsics "$work/intrinsics.toml" "${common[@]}" --json > "$work/tif.json"
"$budge" segment --cloud "$work/scan.ply" "${common[@]}" --out "$work/scene.json"
"$budge" plan --scene "$work/scene.json" > "$work/replay.json"

python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
ply, tif, replay = (json.load(open(f"{w}/{n}.json")) for n in ("ply", "tif", "replay"))
for name, out in (("ply", ply), ("tif", tif)):
    assert len(out["clusters"]) == 10, (name, out["clusters"])
    assert out["method"] == "grid", name
    ok = [p for p in out["pushes"] if "start" in p]
    assert len(ok) >= 3, (name, out["pushes"])
    times = {t["stage"]: t["ms"] for t in out["timings_ms"]}
    print(f"{name}: 10 clusters, {len(ok)}/5 pushes, " + ", ".join(f"{k} {v:.1f} ms" for k, v in times.items()))
assert replay["pushes"] == ply["pushes"], "segment + plan --scene must replay plan --cloud"
assert open(f"{w}/plan.png", "rb").read(4) == b"\x89PNG"
print("replay of the segmented scene gives the same pushes")
PY

if "$budge" plan --cloud "$work/scan.ply" "${common[@]}" --units metres 2> "$work/err.txt"; then
  echo "a millimetre scan read as metres must fail"; exit 1
fi
grep -q "wrong units or extrinsics" "$work/err.txt"
echo "wrong units: $(cat "$work/err.txt")"
