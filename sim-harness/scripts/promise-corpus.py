#!/usr/bin/env python3
"""Adds every broken promise of `budge-sim validate` run folders to the regression corpus.

usage: promise-corpus.py --status documented|fixed [--limit N] RUN_DIR... [--out DIR]
       promise-corpus.py --refresh "WHAT FIXED THEM"

For each push of each run's journal.jsonl that broke a promise, copies the heap file from
RUN_DIR/broken/ into DIR (default sim-harness/tests/promises) and writes one
PERCEPTION.SEED.POLICY.PROMISE.case.json per broken promise with the measurement, the push as
planned (its target, start and end: `push`, so a replay can tell the same push from another)
and the cause of its kind (see core/README.md, "What the clearance checker promises, and what
it cannot"); a scan case also records its `scan_cause` (the render's labels), which the test
checks on replay.
A heap file is never replaced: when the corpus has another heap file of the same seed (an older
settle), the run's is added as heap-SEED.DIGEST.heap.json (the first 8 hex digits of its
SHA-256) and its cases as PERCEPTION.SEED.DIGEST.POLICY.PROMISE.case.json, so the old cases
keep the heap they broke on. A case already in the corpus (the same heap file, policy,
perception and promise) is left as it is; if it recorded no push, the run's is added.
`cargo test -p budge-sim --test promises` replays them.

--refresh replays the corpus (that test, with BUDGE_PROMISES_FIXED_BY set) and moves every
documented case that now holds to `fixed`, its cause saying what fixed it and whether the
planner now plans the same push, another one or none (`fixed_as`); a fixed case that breaks
again still fails the test. Run it after a change meant to fix a cause.
"""
import argparse
import hashlib
import json
import os
import pathlib
import subprocess

CAUSES = {
    ("truth", "first_contact_target"):
        "a neighbour is met before the target's contact part (its points at or above the push "
        "height) although its whole footprint lay beyond it: in the cases examined the contact "
        "part is convex and the fingers enter a notch of a concave target where the neighbour "
        "lies (core/README.md, concave targets)",
    ("truth", "target_travel"):
        "the checker promises the pusher's travel past contact; a target that does not give "
        "way (held by friction, not by a chain of footprints into a wall) stalls the 5 N "
        "pusher, mostly with its bottom face sunk into the target and the force turned up "
        "(the detail's stall force; sim-harness/VALIDATE.md), or it turns in place "
        "(core/README.md, target travel)",
    ("truth", "lowered_clear"):
        "a resting object rocks into the fingers' margin (core/README.md, lowered pusher)",
    ("truth", "wall_margin"): "the pusher reaches within collision_margin of a wall",
}

# Scan cases, by the journal's `scan_cause` (the render's labels, `ScanCause::of`); a push
# that broke as on ground truth takes the truth arm's cause of its promise.
SCAN_CAUSES = {
    "no_object":
        "the pushed cluster shows no object: its points lie on the bin (core/README.md, scan "
        "perception)",
    "hidden_object":
        "the object touched has no point in any cluster: hidden from the camera (under "
        "another, or an overhang), or its cluster too small to keep; no footprint can have it "
        "(core/README.md, scan perception)",
    "merged_cluster":
        "the segmentation merged touching objects into the pushed cluster: its contact part "
        "is the hull of both, which bridges the gap between them, so the object met first is "
        "met where the footprints did not say (core/README.md, scan perception)",
    "part_lost":
        "the object touched (the target itself, or a neighbour seen in a cluster) was met where "
        "no footprint had it: a part lost from its cluster by the segmentation or a partial "
        "view (core/README.md, scan perception)",
}


def cause_of(perception, promise, push):
    if perception == "truth":
        return CAUSES[("truth", promise)], None
    scan_cause = push.get("scan_cause")
    if scan_cause is None:
        raise SystemExit("a scan journal without scan_cause: run validate with a binary that "
                         "records it (sim-harness/src/validate/run.rs)")
    if scan_cause == "as_on_truth":
        return "as on ground truth: " + CAUSES[("truth", promise)], scan_cause
    return SCAN_CAUSES[scan_cause], scan_cause


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dirs", nargs="*", type=pathlib.Path)
    ap.add_argument("--status", choices=["documented", "fixed"])
    ap.add_argument("--refresh", metavar="WHAT_FIXED_THEM",
                    help="move the documented cases that now hold to fixed, saying why")
    ap.add_argument("--limit", type=int, default=0, help="at most N cases per run (0: all)")
    ap.add_argument("--out", type=pathlib.Path,
                    default=pathlib.Path(__file__).resolve().parent.parent / "tests/promises")
    a = ap.parse_args()
    if a.refresh is not None:
        if a.dirs or not a.refresh.strip():
            ap.error("--refresh takes the reason and no run folders")
        env = dict(os.environ, BUDGE_PROMISES_FIXED_BY=a.refresh.strip())
        cmd = ["cargo", "test", "--release", "-p", "budge-sim", "--test", "promises", "--",
               "--nocapture"]
        raise SystemExit(subprocess.call(cmd, env=env))
    if not a.dirs or a.status is None:
        ap.error("give --status and at least one run folder (or --refresh)")
    a.out.mkdir(parents=True, exist_ok=True)
    for d in a.dirs:
        lines = (d / "journal.jsonl").read_text().splitlines()
        perception = json.loads(lines[0])["settings"]["perception"]
        recorded = f"{d.resolve().parent.name}/{d.resolve().name}"
        n = kept = filled = 0
        for text in lines[1:]:
            heap = json.loads(text)
            for push in heap["pushes"]:
                verdicts = push.get("verdicts") or {}
                for promise, v in verdicts.items():
                    if v["verdict"] != "broken" or (a.limit and n >= a.limit):
                        continue
                    seed = heap["seed"]
                    name, stem = heap_file(d / "broken" / f"heap-{seed}.heap.json", seed, a.out)
                    planned = {"target": push["target_id"], "start": push["start"],
                               "end": push["end"], "recorded": recorded}
                    path = a.out / f"{perception}.{stem}.{push['policy']}.{promise}.case.json"
                    if path.exists():
                        case = json.loads(path.read_text())
                        if "push" not in case:
                            case["push"] = planned
                            path.write_text(json.dumps(case, indent=2) + "\n")
                            filled += 1
                        kept += 1
                        continue
                    cause, scan_cause = cause_of(perception, promise, push)
                    case = {
                        "heap": name,
                        "policy": push["policy"],
                        "perception": perception,
                        "promise": promise,
                        "status": a.status,
                        "found": v["detail"],
                        "cause": cause,
                    }
                    if scan_cause is not None:
                        case["scan_cause"] = scan_cause
                    case["push"] = planned
                    path.write_text(json.dumps(case, indent=2) + "\n")
                    n += 1
        print(f"{d}: {n} cases added, {kept} already in the corpus ({filled} of them given "
              f"their push)")


def heap_file(src, seed, out):
    """The corpus' name for the heap file `src` (copied in if new) and its case files' stem."""
    data = src.read_bytes()
    plain = out / f"heap-{seed}.heap.json"
    if not plain.exists() or plain.read_bytes() == data:
        if not plain.exists():
            plain.write_bytes(data)
        return plain.name, str(seed)
    digest = hashlib.sha256(data).hexdigest()[:8]
    other = out / f"heap-{seed}.{digest}.heap.json"
    if not other.exists():
        other.write_bytes(data)
    return other.name, f"{seed}.{digest}"


if __name__ == "__main__":
    main()
