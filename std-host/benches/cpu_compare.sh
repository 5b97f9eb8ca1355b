#!/usr/bin/env bash
# Side by side in one run, alternating: another build of `budge` (BASELINE, e.g. main's copied
# aside before a change) against this tree's, on the frames of pcl_compare.sh (the issue's:
# ten boxes, 0.2 mm depth noise plus 0.3 mm isotropic noise, 1 % dropouts, 1032 x 772 and
# 2064 x 1544), each from the PLY and from the bag, `budge plan ... --min-cluster-size 100
# --json` as pcl_compare.sh runs it. Each pair's printed clusters and pushes must be equal
# (timings aside). For each: median wall time and median user+sys CPU time (getrusage of the
# child: load on the machine inflates wall, not CPU). Prints `uptime` before and after.
# Usage: std-host/benches/cpu_compare.sh BASELINE [RUNS]   (RUNS default 7)
# On a shared machine, in its own session with a raised autogroup priority:
#   setsid bash -c 'echo -10 > /proc/$$/autogroup; exec std-host/benches/cpu_compare.sh OLD 7'
set -euo pipefail
baseline="$(realpath "$1")"
runs="${2:-7}"
cd "$(dirname "$0")/../.."
cargo build --release -p budge-host --bin budge --example synthetic_scan >/dev/null
target_dir="${CARGO_TARGET_DIR:-$PWD/target}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
echo "load before: $(uptime)"
for scale in 1 2; do
  "$target_dir/release/examples/synthetic_scan" "$work/s$scale" "$scale" 0 0.0003 0.01 >/dev/null
done
python3 - "$baseline" "$target_dir/release/budge" "$work" "$runs" <<'EOF'
import json, resource, statistics, subprocess, sys, time

baseline, current, work, runs = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])

def run(cmd):
    """Wall s, user+sys s and the printed JSON (timings dropped) of one child process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        sys.exit(f"{cmd[0]} failed ({p.returncode})")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    out = json.loads(p.stdout)
    out.pop("timings_ms")
    return wall, cpu, out

med = statistics.median
print(f"medians of {runs} alternating runs; baseline {baseline}")
print("| frame, source | baseline wall | baseline user+sys | this wall | this user+sys | CPU this / baseline |")
print("| --- | --- | --- | --- | --- | --- |")
for scale in (1, 2):
    d = f"{work}/s{scale}"
    common = ["--bin", f"{d}/bin.toml", "--extrinsics", f"{d}/extrinsics.toml",
              "--min-cluster-size", "100", "--json"]
    for name, source in (("PLY", ["--cloud", f"{d}/scan.ply"]),
                         ("bag", ["--bag", f"{d}/scan.mcap", "--topic", "/phoxi/pointcloud"])):
        times = {baseline: ([], []), current: ([], [])}
        outs = {}
        for _ in range(runs):
            for budge in (baseline, current):
                wall, cpu, out = run([budge, "plan", *source, *common])
                times[budge][0].append(wall)
                times[budge][1].append(cpu)
                outs[budge] = out
        if outs[baseline] != outs[current]:
            sys.exit(f"s{scale} {name}: the two builds print different clusters or pushes")
        (bw, bc), (cw, cc) = ([med(x) for x in times[b]] for b in (baseline, current))
        frame = "1032 x 772" if scale == 1 else "2064 x 1544"
        print(f"| {frame}, {name} | {bw*1e3:.1f} ms | {bc*1e3:.1f} ms | {cw*1e3:.1f} ms "
              f"| {cc*1e3:.1f} ms | {cc/bc:.3f} |")
EOF
echo "load after: $(uptime)"
