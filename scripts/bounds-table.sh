#!/usr/bin/env bash
# Regenerates the embedded-bounds table in README.md between <!-- bounds:begin --> and
# <!-- bounds:end --> from a firmware run and its ELF: sizes, stack high-water mark and stack
# per public call, flash, the largest measured instruction count per policy, panic sites. With --check it changes nothing and
# fails if the README's table differs from the regenerated one.
# Needs: firmware/target/firmware.log from scripts/firmware-run.sh; llvm-size, llvm-objdump and
# llvm-addr2line on PATH (Debian package llvm); python3.
# usage: scripts/bounds-table.sh [--check]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
fw="$root/firmware"
log="$fw/target/firmware.log"
elf="$fw/target/thumbv7em-none-eabihf/release/budge-firmware"
if [[ ! -s "$log" || ! -s "$elf" ]]; then
  echo "no firmware run: run scripts/firmware-run.sh first" >&2
  exit 1
fi
# The same image without the planner, in its own target dir so the full ELF stays in place.
(cd "$fw" && CARGO_TARGET_DIR="$fw/target/baseline" cargo build --release --quiet --features baseline)
base="$fw/target/baseline/thumbv7em-none-eabihf/release/budge-firmware"
sites="$fw/target/panic-sites.txt"
python3 "$root/scripts/panic-sites.py" "$elf" --check "$fw/panic-allowlist.txt" >"$sites"
python3 - "$root/README.md" "$log" "$elf" "$base" "$sites" "${1:-}" <<'PY'
import re, subprocess, sys

readme, log, elf, base, sites, mode = sys.argv[1:7]

def sections(path):
    out = subprocess.run(["llvm-size", "-A", path], check=True, capture_output=True, text=True).stdout
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\.\S+)\s+(\d+)", out, re.M)}

full, bare = sections(elf), sections(base)
text = lambda s: s.get(".text", 0) + s.get(".rodata", 0)
statics = full.get(".data", 0) + full.get(".bss", 0) + full.get(".uninit", 0)
lines = open(log).read().splitlines()
def field(prefix):
    for l in lines:
        if l.startswith(prefix):
            return l.split()
    sys.exit(f"firmware log lacks a '{prefix}' line")
corpus = field("corpus ")
size = field("size ")
stack = field("stack ")
kv = lambda words: {words[i]: words[i + 1] for i in range(1, len(words) - 1, 2)}
size, stack = kv(size), kv(stack)
call_words = field("stack_call ")
calls = {call_words[i]: call_words[i + 1] for i in range(1, len(call_words) - 1, 2)}
k, p = corpus[4], corpus[6]
scenes = sum(1 for l in lines if l.startswith("scene "))
kinds = {l.split()[1]: l.split()[2] for l in lines if l.startswith("scene ")}
plans = sum(1 for l in lines if l.startswith("plan "))
ok = sum(1 for l in lines if l.startswith("plan ") and " ok " in l)
site_count = open(sites).read().strip().splitlines()[-1].split()[-1]
n = lambda v: f"{int(v):,}".replace(",", " ")

rows = [
    ("Firmware capacities `K`, `P`", f"{k} clusters, {p} points", "`budge_corpus::{K, P}`"),
    (f"`size_of::<Scene<{k}, {p}>>()`", f"{n(size['scene'])} B", "the caller's planner state (thumbv7em)"),
    ("`size_of::<Planner>()`", f"{n(size['planner'])} B", "checked `Config`"),
    ("Static RAM (`.data` + `.bss`) of the whole image", f"{n(statics)} B",
     "the core has none; these are the firmware's SysTick counter and peripheral flag"),
    ("Stack high-water mark, whole run", f"{n(stack['hwm'])} B",
     f"stack painting; {n(stack['at_call'])} B of it is the firmware's frames at the call "
     "(scene, point buffer, record line)"),
    ("Stack per call: scene build (`Scene::new`, `Scene::add_cluster`)", f"{n(calls['build'])} B",
     "largest over the corpus, measured below the call site: the core's entry points are "
     "`#[inline(never)]` and a 16 KiB window under the caller is repainted before each call"),
] + [
    (f"Stack per call: `Planner::plan`, `{name}`", f"{n(v)} B", "same measurement")
    for name, v in calls.items() if name != "build"
] + [
    ("Flash of the planner (`.text` + `.rodata`)", f"{n(text(full) - text(bare))} B",
     "full image minus the same image built with `--features baseline` (no planning)"),
    ("Flash of the whole image, code only", f"{n(full.get('.vector_table', 0) + full.get('.text', 0))} B",
     f"`.vector_table` + `.text`; `.rodata` adds {n(full.get('.rodata', 0))} B, mostly the corpus"),
]
# Analytic bounds: the loop bounds of `Planner::plan`'s doc comment at full capacity (n = K
# clusters, default config) times the largest measured unit costs of the unit-cost image.
import os
units_log = os.path.join(os.path.dirname(log), "units.log")
if not os.path.exists(units_log):
    sys.exit(f"no {units_log}: run scripts/firmware-run.sh first")
ulines = open(units_log).read().splitlines()
unit = next((kv(l.split()) for l in ulines if l.startswith("unit ")), None)
build = next((kv(l.split()) for l in ulines if l.startswith("unit_build ")), None)
cfg = next((kv(l.split()) for l in ulines if l.startswith("config ")), None)
if unit is None or build is None or cfg is None:
    sys.exit(f"{units_log} lacks its 'unit', 'unit_build' or 'config' line")
gap, sweep, fan, check1, search1, pusher = (int(unit[x]) for x in ("gap", "sweep", "fan", "check", "search", "pusher"))
nk = int(k)
new, cluster, refusal, records = (int(build[x]) for x in ("new", "cluster", "refusal", "records"))
# At most `records` cluster records a scene, at most K of them accepted; a refusal costs less
# than an accepted cluster, so the other records cost a refusal each.
if refusal > cluster:
    sys.exit(f"{units_log}: a refusal ({refusal}) costs more than a cluster ({cluster}): the build bound's form is wrong")
G, R = int(cfg["grid"]), int(cfg["refinements"])
C, S, A = int(cfg["clearance_directions"]), int(cfg["search_directions"]), int(cfg["attempts"])
F = G * G + 25 * R + 1                          # free-space evaluations per search
fans = -(-C // 32)                              # max clearance: fans of at most 32 directions
pairs = nk * (nk - 1) // 2                      # closest pair / cluster gaps
check = check1 + (nk - 1) * pusher             # a check: the exact pusher tests per other cluster
search = search1 + F * (nk - 1) * gap           # a search: n - 1 gaps per evaluation
analytic = {
    "build": new + nk * cluster + (records - nk) * refusal,
    "quasi_random": A * check,
    "boundary_shear": pairs * gap + 2 * search + 4 * check,
    "free_space": pairs * gap + 2 * search + 2 * S * check,
    "max_clearance": nk * fans * (nk - 1) * fan + nk * C * check,
    "cluster_diffusion": pairs * gap + nk * search + nk * check,
}
formula = {
    "build": f"new + n records + {records - nk} refused records",
    "quasi_random": "A checks",
    "boundary_shear": "n(n-1)/2 gaps + 2 searches + 4 checks",
    "free_space": "n(n-1)/2 gaps + 2 searches + 2S checks",
    "max_clearance": "n ⌈C/32⌉ (n-1) pair fans + n C checks",
    "cluster_diffusion": "n(n-1)/2 gaps + n searches + n checks",
}
insn_rows = []
for l in lines:
    w = l.split()
    if l.startswith("worst "):
        what = "scene build (`Scene::new` + every `add_cluster`)" if w[1] == "build" else f"`{w[1]}`"
        bound = n(analytic[w[1]]) if w[1] in analytic else "not derived"
        how = formula.get(w[1], "")
        insn_rows.append((what, n(w[2]), f"scene {w[4]} ({kinds.get(w[4], '?')})", n(w[6]), bound, how))
rows += [
    ("Panic sites left on the planning path", site_count,
     "listed with reasons in `firmware/panic-allowlist.txt`" if site_count != "0" else
     "none: `scripts/panic-sites.py` finds no call that can reach the panic handler"),
    ("Corpus", f"{scenes} scenes, {plans} plans ({ok} pushes)",
     "`firmware/corpus/scenes.bin`; every bit equal to the host build"),
]
table = ["Embedded bounds, regenerated by `scripts/bounds-table.sh` from the Cortex-M4F firmware "
         "under `qemu-system-arm -M mps2-an386 -icount shift=0` (instruction counts are exact to "
         "40 instructions: one SysTick tick):", "",
         "| Bound | Value | How |", "| --- | --- | --- |"]
table += [f"| {a} | {b} | {c} |" for a, b, c in rows]
table += ["", "Instructions per call on the Cortex-M4F. *Largest measured*: the maximum over the whole "
          "corpus (not a bound), with the scene where it happened and the mean. *Analytic bound*: the "
          f"loop bounds of `Planner::plan` at full capacity (n = {k} clusters, default config: "
          f"G = {G}, R = {R}, so F = G² + 25 R + 1 = {F} evaluations per free-space search; C = {C}, "
          f"S = {S}, A = {A}) times unit costs measured by the unit-cost image "
          "(`--features unit-costs`), each the largest over its cases: one exact gap between two "
          f"32-vertex footprints (their Minkowski difference and a pass over its edges) {n(gap)}, one pair of the maximum-clearance "
          f"fan (their Minkowski difference walked by the C directions both ways) {n(fan)}, "
          f"one clearance check in a one-cluster scene {n(check1)}, the check's exact pusher tests "
          f"against one 32-vertex footprint (within the margin at the start, travel to meet it) "
          f"{n(pusher)} (so a check in an n-cluster scene is at most "
          f"{n(check1)} + (n-1) pusher = {n(check)}), one free-space search in a one-cluster "
          f"scene {n(search1)} (so a search is at most {n(search1)} + F (n-1) gap = {n(search)}). "
          "It omits the policies' own bookkeeping between these steps (candidate construction, "
          "cluster diffusion's label merges, the chain's exact sweeps of `TargetAtWall::StopChain`, "
          f"one {n(sweep)}). The scene build's bound counts what the corpus run measures: "
          f"`Scene::new` {n(new)}, then at most {records} cluster records, each decoded and "
          f"passed to `add_cluster`, at most n accepted: one record of P = {p} points decoded "
          f"and accepted {n(cluster)}, whose loops are the decode, the acceptance pass, the "
          "survey pass, the far-point test, the octagon filter (one pass, stopping at its 65th "
          "candidate), the gift wrap (at most `HULL_CAPACITY + 1` = 33 passes over the "
          "filter's at most 64 candidates, or over all P points when the filter gives up), the "
          "support polygon when the wrap fails (33 lines per point) and the contact part "
          "(reused, or its own survey, filter, wrap of at most 17 passes and 16 extremes per "
          "point): the largest over eight clusters taking these loops' longest paths (discs "
          "whose filter gives up, at their last point or early, whose wrap fails after 33 "
          "passes over every point, with all, every other, an inner ring of or all but one "
          "point at the push height, counter-clockwise and clockwise; random points; a grid); "
          f"and one record decoded and refused {n(refusal)} (the largest over {p} + 1 points, "
          "a point outside the bin or not finite, all points at one spot, a full scene). "
          "Every unit is a fixed number of passes over at most 64 vertices, "
          "the build's over at most P + 1 points (no iteration to convergence), but the bound is a product of measured unit costs, "
          "not a proof.", "",
          "| Call | Largest measured | Where | Mean over the corpus | Analytic bound | Counted as |",
          "| --- | --- | --- | --- | --- | --- |"]
table += [f"| {a} | {b} | {c} | {d} | {e} | {f} |" for a, b, c, d, e, f in insn_rows]
block = "\n".join(table)
text_md = open(readme).read()
begin, end = "<!-- bounds:begin -->", "<!-- bounds:end -->"
if begin not in text_md or end not in text_md:
    sys.exit(f"{readme} lacks the {begin} / {end} markers")
head, rest = text_md.split(begin, 1)
_, tail = rest.split(end, 1)
new = f"{head}{begin}\n{block}\n{end}{tail}"
if mode == "--check":
    if new != text_md:
        sys.exit("README.md bounds table is stale: run scripts/firmware-run.sh && scripts/bounds-table.sh")
    print("README.md bounds table is up to date")
else:
    open(readme, "w").write(new)
    print(block)
PY
