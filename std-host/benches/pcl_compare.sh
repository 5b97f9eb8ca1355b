#!/usr/bin/env bash
# Side by side in one run, alternating: PCL 1.13's EuclideanClusterExtraction (Debian
# pcl-tools' pcl_cluster_extraction; its own timer around the clustering alone) on the object
# points of a synthetic frame, against the `budge` process from the PLY file to printed pushes.
# Frames (the `synthetic_scan` example): ten boxes, 0.2 mm depth noise plus 0.3 mm isotropic
# noise, 1 % dropouts, at 1032 x 772 and 2064 x 1544.
# The same frame from its ROS 2 bag (`scan.mcap`, the example writes it: one uncompressed
# PointCloud2 as the Photoneo driver publishes it) through `budge plan --bag`, alternating too.
# For budge: median wall time, median user+sys CPU time (getrusage of the child, so load on
# the machine inflates wall but not CPU), and peak RSS against the file's size. For PCL: the
# clustering's wall time as PCL prints it, and the whole PCL process's user+sys CPU (load,
# clustering and writing the clusters). Prints `uptime` before and after: read wall figures
# with the load in mind; CPU times are the ones that compare.
# Usage: std-host/benches/pcl_compare.sh [RUNS]   (needs `apt-get install pcl-tools`)
# On a shared machine, run it in its own session with a raised autogroup priority:
#   setsid bash -c 'echo -10 > /proc/$$/autogroup; exec std-host/benches/pcl_compare.sh 5'
set -euo pipefail
cd "$(dirname "$0")/../.."
runs="${1:-5}"
command -v pcl_cluster_extraction >/dev/null || { echo "pcl_cluster_extraction not found (apt-get install pcl-tools)"; exit 1; }
cargo build --release -p budge-host --bin budge --example synthetic_scan >/dev/null
target_dir="${CARGO_TARGET_DIR:-$PWD/target}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
echo "load before: $(uptime)"
for scale in 1 2; do
  "$target_dir/release/examples/synthetic_scan" "$work/s$scale" "$scale" 0 0.0003 0.01 >/dev/null
done
python3 - "$target_dir/release/budge" "$work" "$runs" <<'EOF'
import os, re, resource, statistics, subprocess, sys, time, json

budge, work, runs = sys.argv[1], sys.argv[2], int(sys.argv[3])

def run(cmd):
    """Wall s, user+sys s and stdout of one child process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    out, _ = p.communicate()
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        sys.exit(f"{cmd[0]} failed ({p.returncode})")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, out.decode()

def peak_rss(cmd):
    """Peak RSS KiB of one run: ru_maxrss of RUSAGE_CHILDREN is the largest child so far, so
    each is measured from a fresh interpreter."""
    code = ("import resource,subprocess,sys;"
            "subprocess.run(sys.argv[1:],stdout=subprocess.DEVNULL,stderr=subprocess.DEVNULL,check=True);"
            "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
    return int(subprocess.run([sys.executable, "-c", code, *cmd], capture_output=True, text=True, check=True).stdout)

rows, bag_rows = [], []
for scale in (1, 2):
    d = f"{work}/s{scale}"
    ply = f"{d}/scan.ply"
    bag = f"{d}/scan.mcap"
    common = ["--bin", f"{d}/bin.toml", "--extrinsics", f"{d}/extrinsics.toml",
              "--min-cluster-size", "100", "--json"]
    plan = [budge, "plan", "--cloud", ply, *common]
    plan_bag = [budge, "plan", "--bag", bag, "--topic", "/phoxi/pointcloud", *common]
    pcl = ["pcl_cluster_extraction", f"{d}/objects.pcd", f"{d}/out.pcd",
           "-tolerance", "0.004", "-min", "100", "-max", "10000000"]
    b_wall, b_cpu, p_ms, p_cpu, g_wall, g_cpu = [], [], [], [], [], []
    for _ in range(runs):
        w, c, out = run(plan)
        b_wall.append(w); b_cpu.append(c)
        clusters = json.loads(out)["clusters"]
        w, c, out = run(plan_bag)
        g_wall.append(w); g_cpu.append(c)
        if json.loads(out)["clusters"] != clusters:
            sys.exit("the bag and the PLY gave different clusters")
        clusters = len(clusters)
        w, c, out = run(pcl)
        m = re.search(r"\[done, ([0-9.]+) ms : ([0-9]+) clusters\]", out)
        p_ms.append(float(m.group(1)) / 1e3); p_cpu.append(c)
        pcl_clusters = int(m.group(2))
        for f in os.listdir(d):
            if f.startswith("out"):
                os.remove(os.path.join(d, f))
    rss = peak_rss(plan)
    med = statistics.median
    rows.append((scale, med(b_wall), med(b_cpu), rss, os.path.getsize(ply), clusters,
                 med(p_ms), med(p_cpu), pcl_clusters))
    bag_rows.append((scale, med(g_wall), med(g_cpu), peak_rss(plan_bag), os.path.getsize(bag),
                     med(b_wall), med(b_cpu)))

print(f"medians of {runs} alternating runs")
print("| frame | budge wall | budge user+sys | budge peak RSS / PLY size | PCL clustering alone (wall) | PCL process user+sys | budge wall / PCL clustering | clusters budge, PCL |")
print("| --- | --- | --- | --- | --- | --- | --- | --- |")
for scale, bw, bc, rss, size, n, pw, pc, pn in rows:
    frame = "1032 x 772" if scale == 1 else "2064 x 1544"
    print(f"| {frame} | {bw*1e3:.0f} ms | {bc*1e3:.0f} ms | {rss/1024:.0f} MiB / {size/2**20:.1f} MiB = {rss*1024/size:.1f}x "
          f"| {pw*1e3:.0f} ms | {pc*1e3:.0f} ms | {bw/pw:.2f} | {n}, {pn} |")
print()
print("| frame, from the bag | budge wall | budge user+sys | budge peak RSS / bag size | wall, CPU against the PLY |")
print("| --- | --- | --- | --- | --- |")
for scale, gw, gc, rss, size, bw, bc in bag_rows:
    frame = "1032 x 772" if scale == 1 else "2064 x 1544"
    print(f"| {frame} | {gw*1e3:.0f} ms | {gc*1e3:.0f} ms | {rss/1024:.0f} MiB / {size/2**20:.1f} MiB = {rss*1024/size:.1f}x "
          f"| {gw/bw:.2f}, {gc/bc:.2f} |")
EOF
echo "load after: $(uptime)"
